#include "frustum3d/proposals/proposal_source.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace frustum3d {
namespace {

// Indices of `count` items in decreasing score; ties keep their order.
template <typename ScoreFn>
std::vector<int> ByDecreasingScore(size_t count, ScoreFn&& score) {
    std::vector<int> order(count);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return score(size_t(a)) > score(size_t(b)); });
    return order;
}

}  // namespace

int MatchProposalsToGroundTruth(const Frame& frame, std::vector<Proposal>* proposals,
                                const GtMatchConfig& config) {
    GtProposalConfig gt_config;
    gt_config.frustum = config.frustum;
    gt_config.all_cameras = true;
    gt_config.crop_frustums = false;
    const std::vector<Proposal> truth = GenerateGtProposals(frame, gt_config);
    std::vector<char> taken(truth.size(), 0);
    const std::vector<int> order =
        ByDecreasingScore(proposals->size(), [&](size_t i) { return (*proposals)[i].score; });
    int matched = 0;
    for (int index : order) {
        Proposal& proposal = (*proposals)[size_t(index)];
        proposal.annotation_index = -1;
        proposal.annotation_token.clear();
        proposal.gt_box.reset();
        proposal.num_lidar_pts = -1;
        proposal.visibility = 0;
        int best = -1;
        double best_iou = config.min_iou;
        for (size_t t = 0; t < truth.size(); ++t) {
            if (taken[t] || truth[t].camera_index != proposal.camera_index) continue;
            if (config.same_class && truth[t].detection_class != proposal.detection_class) continue;
            const double iou = Iou2D(proposal.box2d, truth[t].box2d);
            if (iou >= best_iou && (best < 0 || iou > best_iou)) {
                best = int(t);
                best_iou = iou;
            }
        }
        if (best < 0) continue;
        const Proposal& gt = truth[size_t(best)];
        taken[size_t(best)] = 1;
        proposal.annotation_index = gt.annotation_index;
        proposal.annotation_token = gt.annotation_token;
        proposal.gt_box = gt.gt_box;
        proposal.num_lidar_pts = gt.num_lidar_pts;
        proposal.visibility = gt.visibility;
        ++matched;
    }
    return matched;
}

std::vector<Proposal> ProposalsFromDetections(
    const Frame& frame, const std::vector<std::vector<Detection2D>>& per_camera,
    const ClassMap& classes, const DetectionProposalConfig& config) {
    if (per_camera.size() != frame.cameras.size()) {
        throw std::invalid_argument("frame " + frame.token + ": detections for " +
                                    std::to_string(per_camera.size()) + " cameras, the frame has " +
                                    std::to_string(frame.cameras.size()));
    }
    std::vector<Proposal> proposals;
    for (size_t c = 0; c < frame.cameras.size(); ++c) {
        const CameraView& view = frame.cameras[c];
        const size_t first = proposals.size();
        for (const Detection2D& detection : per_camera[c]) {
            if (!(detection.score >= config.min_score)) continue;  // also drops a NaN score
            std::string detection_class = classes.Map(detection.label);
            if (detection_class.empty()) continue;
            const Box2D box = Intersect(detection.box, view.camera.ImageBox());
            if (box.Empty()) continue;
            Proposal proposal;
            proposal.sample_token = frame.token;
            proposal.camera_index = int(c);
            proposal.camera_name = view.name;
            proposal.detection_class = std::move(detection_class);
            proposal.box2d = box;
            proposal.score = detection.score;
            proposals.push_back(std::move(proposal));
        }
        if (config.crop_frustums && frame.points.cols() > 0 && proposals.size() > first) {
            CropFrustums(frame, int(c), config.frustum, &proposals);
        }
    }
    if (config.match_ground_truth && !frame.annotations.empty()) {
        MatchProposalsToGroundTruth(frame, &proposals, config.match);
    }
    return proposals;
}

std::vector<int> ClassWiseNms(const std::vector<Detection2D>& detections, double iou_threshold) {
    const std::vector<int> order =
        ByDecreasingScore(detections.size(), [&](size_t i) { return detections[i].score; });
    std::vector<int> kept;
    for (int candidate : order) {
        const Detection2D& d = detections[size_t(candidate)];
        bool suppressed = false;
        for (int k : kept) {
            const Detection2D& other = detections[size_t(k)];
            if (other.label == d.label && Iou2D(other.box, d.box) > iou_threshold) {
                suppressed = true;
                break;
            }
        }
        if (!suppressed) kept.push_back(candidate);
    }
    return kept;
}

}  // namespace frustum3d
