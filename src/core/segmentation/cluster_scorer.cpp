#include "frustum3d/core/segmentation/cluster_scorer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace frustum3d {
namespace {

constexpr double kMinDepth = 0.1;     // [m] a cluster's depth along the ray, at least
constexpr double kTruthMargin = 0.1;  // [m] around the true box when counting its points

// The image box of a candidate's projection (only points in front of the camera count).
Box2D ProjectedExtent(const ClusterCandidate& c, const CueContext& context) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    Box2D extent{kInf, kInf, -kInf, -kInf};
    auto add = [&](double u, double v) {
        extent.x1 = std::min(extent.x1, u);
        extent.y1 = std::min(extent.y1, v);
        extent.x2 = std::max(extent.x2, u);
        extent.y2 = std::max(extent.y2, v);
    };
    const ProjectedPoints* projected = context.projected;
    if (projected != nullptr) {
        // The index's own single-precision projection, so the extent agrees with the crop.
        for (Eigen::Index i = 0; i < c.points.cols(); ++i) {
            float u, v, depth;
            projected->Project(c.points.col(i).data(), &u, &v, &depth);
            if (depth > kMinDepth) add(u, v);
        }
    } else {
        for (Eigen::Index i = 0; i < c.points.cols(); ++i) {
            const Eigen::Vector3d p_cam =
                context.camera->T_cam_lidar * c.points.col(i).cast<double>();
            if (p_cam.z() <= kMinDepth) continue;
            const Eigen::Vector2d uv = ProjectCameraPoint(context.camera->K, p_cam);
            add(uv.x(), uv.y());
        }
    }
    if (!(extent.x2 >= extent.x1)) return Box2D{};
    return extent;
}

}  // namespace

const std::vector<std::string>& ClusterCueNames() {
    static const std::vector<std::string> names = {
        "log_points",   "share_of_largest",   "ray_offset",
        "log_depth",    "implied_height_m",   "implied_width_m",
        "image_iou",    "top_above_ground_m", "bottom_above_ground_m",
        "bev_extent_m", "depth_rank",         "depth_extent_m"};
    return names;
}

void CollectCandidates(const PointsView& points, const std::vector<int>& indices,
                       const std::vector<int>& labels, int clusters,
                       const ClusterScorerConfig& config,
                       std::vector<ClusterCandidate>* candidates) {
    if (labels.size() != indices.size()) {
        throw std::invalid_argument("CollectCandidates: labels and indices differ in size");
    }
    candidates->clear();
    if (clusters <= 0) return;
    std::vector<int> counts(static_cast<size_t>(clusters), 0);
    for (const int label : labels) {
        if (label >= clusters) throw std::invalid_argument("CollectCandidates: label out of range");
        if (label >= 0) ++counts[size_t(label)];
    }
    std::vector<int> order(static_cast<size_t>(clusters));
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return counts[size_t(a)] > counts[size_t(b)]; });
    const double min_count = config.min_candidate_share * counts[size_t(order[0])];
    for (const int label : order) {
        const int count = counts[size_t(label)];
        if (int(candidates->size()) >= std::max(1, config.max_candidates) || count == 0 ||
            double(count) < min_count) {
            break;
        }
        ClusterCandidate c;
        c.label = label;
        c.indices.reserve(size_t(count));
        for (size_t i = 0; i < labels.size(); ++i) {
            if (labels[i] == label) c.indices.push_back(indices[i]);
        }
        c.points.resize(3, count);
        for (int i = 0; i < count; ++i) c.points.col(i) = points.col(c.indices[size_t(i)]);
        c.centroid = c.points.cast<double>().rowwise().mean();
        candidates->push_back(std::move(c));
    }
}

void ComputeClusterCues(const CueContext& context, std::vector<ClusterCandidate>* candidates) {
    if (context.camera == nullptr) throw std::invalid_argument("ComputeClusterCues: no camera");
    const FrustumAxis& axis = context.axis;
    const double fx = context.camera->K(0, 0), fy = context.camera->K(1, 1);
    double largest = 0.0;
    std::vector<double> depths;
    for (const ClusterCandidate& c : *candidates) {
        largest = std::max(largest, double(c.points.cols()));
        depths.push_back(std::max(kMinDepth, (c.centroid - axis.origin).dot(axis.direction)));
    }
    for (size_t k = 0; k < candidates->size(); ++k) {
        ClusterCandidate& c = (*candidates)[k];
        const double n = double(c.points.cols());
        const double depth = depths[k];
        const Eigen::Vector3d w = c.centroid - axis.origin;
        const double offset = (w - w.dot(axis.direction) * axis.direction).norm() / depth;
        double top = -std::numeric_limits<double>::infinity();
        double bottom = std::numeric_limits<double>::infinity();
        double near = std::numeric_limits<double>::infinity(), far = -near;
        Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
        Eigen::Vector2d hi = -lo;
        for (Eigen::Index i = 0; i < c.points.cols(); ++i) {
            const Eigen::Vector3d p = c.points.col(i).cast<double>();
            // Without a ground plane, heights count from the sensor.
            const double height = context.plane.valid ? context.plane.SignedDistance(p) : p.z();
            top = std::max(top, height);
            bottom = std::min(bottom, height);
            const double d = (p - axis.origin).dot(axis.direction);
            near = std::min(near, d);
            far = std::max(far, d);
            lo = lo.cwiseMin(p.head<2>());
            hi = hi.cwiseMax(p.head<2>());
        }
        int nearer = 0;
        for (size_t j = 0; j < candidates->size(); ++j) nearer += depths[j] < depth;
        Eigen::VectorXd& cues = c.cues;
        cues.resize(kNumClusterCues);
        cues << std::log1p(n), largest > 0.0 ? n / largest : 0.0, offset, std::log(depth),
            depth * context.box.Height() / fy, depth * context.box.Width() / fx,
            Iou2D(ProjectedExtent(c, context), context.box), top, bottom, (hi - lo).norm(),
            candidates->size() > 1 ? double(nearer) / double(candidates->size() - 1) : 0.0,
            far - near;
        // A degenerate cluster (no point) must not poison the scorer with infinities.
        for (Eigen::Index i = 0; i < cues.size(); ++i) {
            if (!std::isfinite(cues[i])) cues[i] = 0.0;
        }
    }
}

int RightCandidate(const std::vector<ClusterCandidate>& candidates, const Box3D& truth) {
    int best = -1, best_count = 0;
    for (size_t k = 0; k < candidates.size(); ++k) {
        int count = 0;
        const Points& points = candidates[k].points;
        for (Eigen::Index i = 0; i < points.cols(); ++i) {
            count += BoxContains(truth, points.col(i).cast<double>(), kTruthMargin);
        }
        if (count > best_count) {
            best = int(k);
            best_count = count;
        }
    }
    return best;
}

LearnerConfig ClusterScorerConfig::DefaultLearner() {
    LearnerConfig learner;
    // Boosted trees: they pick the right cluster more often than the RBF SVR on the PandaSet
    // validation split (docs/ACCURACY.md).
    learner.kind = "gbdt";
    learner.svr.C = 1.0;  // for --scorer-learner svr
    learner.svr.epsilon = 0.1;
    // Twice the shrinkage in half the rounds: the same validation IoU in less time.
    learner.gbdt.learning_rate = 0.2;
    learner.gbdt.max_rounds = 200;
    return learner;
}

ClusterScorer ClusterScorer::FromParameters(const Parameters& scaler,
                                            std::shared_ptr<const Learner> learner) {
    ClusterScorer scorer;
    scorer.scaler_ = StandardScaler::FromParameters(scaler.Vector("mean"), scaler.Vector("scale"));
    if (learner == nullptr || learner->NumFeatures() != kNumClusterCues ||
        scorer.scaler_.features() != kNumClusterCues) {
        throw std::invalid_argument("cluster scorer: expected " + std::to_string(kNumClusterCues) +
                                    " cues");
    }
    scorer.learner_ = std::move(learner);
    return scorer;
}

void ClusterScorer::Fit(const Eigen::MatrixXd& cues, const Eigen::VectorXd& labels,
                        const LearnerConfig& learner_config) {
    if (cues.rows() == 0 || cues.rows() != labels.size() || cues.cols() != kNumClusterCues) {
        throw std::invalid_argument("cluster scorer: " + std::to_string(cues.rows()) +
                                    " candidates of " + std::to_string(cues.cols()) + " cues for " +
                                    std::to_string(labels.size()) + " labels");
    }
    if (labels.minCoeff() == labels.maxCoeff()) {
        throw std::invalid_argument("cluster scorer: the labels are all " +
                                    std::to_string(labels[0]));
    }
    StandardScaler scaler;
    scaler.Fit(cues);
    std::unique_ptr<Learner> learner = MakeLearner(learner_config);
    learner->Fit(scaler.Transform(cues), labels);
    scaler_ = std::move(scaler);
    learner_ = std::move(learner);
}

double ClusterScorer::Score(const Eigen::VectorXd& cues) const {
    if (!fitted()) throw std::logic_error("cluster scorer: not fitted");
    thread_local Eigen::VectorXd scaled;
    scaled.resize(cues.size());
    scaler_.Transform(cues, scaled);
    return learner_->Predict(scaled);
}

namespace {

// The index of the highest score(k) for k < count (the first on ties; -1 when count is 0).
template <typename ScoreOf>
int ArgMaxScore(size_t count, ScoreOf score_of) {
    int best = -1;
    double best_score = -std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < count; ++k) {
        const double score = score_of(k);
        if (best < 0 || score > best_score) {
            best = int(k);
            best_score = score;
        }
    }
    return best;
}

}  // namespace

int ClusterScorer::Choose(const std::vector<ClusterCandidate>& candidates) const {
    if (!fitted()) throw std::logic_error("cluster scorer: not fitted");
    return ArgMaxScore(candidates.size(), [&](size_t k) { return Score(candidates[k].cues); });
}

int ClusterScorer::ChooseFromCues(const Eigen::MatrixXd& cues) const {
    if (!fitted()) throw std::logic_error("cluster scorer: not fitted");
    return ArgMaxScore(size_t(cues.rows()),
                       [&](size_t k) { return Score(cues.row(Eigen::Index(k)).transpose()); });
}

Parameters ClusterScorer::SaveScaler() const {
    Parameters p;
    p.vectors["mean"] = scaler_.mean();
    p.vectors["scale"] = scaler_.scale();
    return p;
}

}  // namespace frustum3d
