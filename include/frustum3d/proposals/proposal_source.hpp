#pragma once
// Where the 2D boxes come from: one interface for ground truth, detection files and a 2D detector,
// the step every detector-made proposal goes through (class map, frustum crop, ground-truth
// match), and the 2D detections themselves.

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "frustum3d/datasets/dataset.hpp"
#include "frustum3d/proposals/class_map.hpp"
#include "frustum3d/proposals/proposal.hpp"

namespace frustum3d {

/// One 2D detection in one image, as a detector or a detection file gives it.
struct Detection2D {
    Box2D box;           ///< [px] of the full-resolution image
    double score = 1.0;  ///< confidence in [0, 1]
    std::string label;   ///< the detector's class name ("car", "Car", "motorbike", ...)
};

/// A source of proposals for frames. Implementations say whether Propose may be called from
/// several threads at once (all of this project's sources may).
class ProposalSource {
  public:
    virtual ~ProposalSource() = default;
    /// "gt", "file" or "dnn".
    virtual std::string Name() const = 0;
    /// The proposals of one frame. Throws DatasetError for a missing or damaged input file.
    virtual std::vector<Proposal> Propose(const Frame& frame) const = 0;
    /// Checks the source against the dataset it will be used with before a run (a detection file
    /// whose images are not in the dataset is an error). The default checks nothing.
    virtual void CheckDataset(const Dataset& dataset) const { (void)dataset; }
    /// One line on where the source's own time went (a 2D detector's stages), or empty.
    virtual std::string TimesSummary() const { return {}; }
    /// One line per input file of which records were skipped by design (invalid detections of a
    /// detection file), counted and named, for the CLI to print; empty when none were.
    virtual std::vector<std::string> SkippedSummary() const { return {}; }
};

/// Ground-truth matching of detector proposals.
struct GtMatchConfig {
    double min_iou = 0.5;     ///< 2D IoU a detection needs with a ground-truth box [1]
    bool same_class = false;  ///< true: only a ground truth of the proposal's class matches
    FrustumConfig frustum;    ///< near plane of the projected ground-truth boxes
};

/// Fills annotation_index / annotation_token / gt_box / num_lidar_pts / visibility of detector
/// proposals from the frame's annotations: per camera, proposals in decreasing score take the
/// unmatched ground truth of highest 2D IoU (at least `min_iou`), against the projected
/// ground-truth boxes of every camera (GenerateGtProposals with all_cameras). Unmatched proposals
/// keep annotation_index -1 (false positives). Annotations without a 3D box (DontCare) never match.
/// Returns the number of matched proposals.
int MatchProposalsToGroundTruth(const Frame& frame, std::vector<Proposal>* proposals,
                                const GtMatchConfig& config = {});

/// What happens to the detections of a frame on their way to proposals.
struct DetectionProposalConfig {
    double min_score = 0.0;          ///< detections below this score are dropped [0, 1]
    bool crop_frustums = true;       ///< fill frustum_indices (when the frame's points are loaded)
    FrustumConfig frustum;           ///< frustum crop
    bool match_ground_truth = true;  ///< match to the annotations (MatchProposalsToGroundTruth)
    GtMatchConfig match;             ///< ground-truth matching
};

/// Proposals from the detections of each camera of a frame (`per_camera[c]` for camera c):
/// classes mapped with `classes` (unmapped ones dropped), boxes clipped to the image (empty ones
/// dropped), then cropped and matched as configured. Throws std::invalid_argument when
/// `per_camera` does not have one entry per camera.
std::vector<Proposal> ProposalsFromDetections(
    const Frame& frame, const std::vector<std::vector<Detection2D>>& per_camera,
    const ClassMap& classes, const DetectionProposalConfig& config = {});

/// Ground-truth proposals (GenerateGtProposals) as a ProposalSource.
class GtProposalSource : public ProposalSource {
  public:
    explicit GtProposalSource(GtProposalConfig config = {}) : config_(config) {}
    std::string Name() const override { return "gt"; }
    std::vector<Proposal> Propose(const Frame& frame) const override {
        return GenerateGtProposals(frame, config_);
    }

  private:
    GtProposalConfig config_;
};

/// Class-wise non-maximum suppression: indices of the kept detections in decreasing score. A
/// detection is suppressed by a kept one of the same label with 2D IoU above `iou_threshold`.
std::vector<int> ClassWiseNms(const std::vector<Detection2D>& detections, double iou_threshold);

}  // namespace frustum3d
