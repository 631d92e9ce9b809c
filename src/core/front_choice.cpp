#include "frustum3d/core/front_choice.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "frustum3d/core/transform.hpp"

namespace frustum3d {

void OutlineOf(const Points& cluster, double ego_bearing, ClusterOutline* outline) {
    const Eigen::Index n = cluster.cols();
    const Eigen::Index kept = std::min<Eigen::Index>(n, kMaxOutlinePoints);
    outline->points.resize(3, kept);
    // Evenly spread over the cluster: LiDAR points come ring by ring.
    for (Eigen::Index k = 0; k < kept; ++k) outline->points.col(k) = cluster.col(k * n / kept);
    outline->cluster_points = int(n);
    outline->ego_bearing = ego_bearing;
}

LearnerConfig FrontChoiceConfig::DefaultLearner() {
    LearnerConfig learner;
    learner.kind = "gbdt";
    learner.gbdt.max_depth = 4;
    learner.gbdt.learning_rate = 0.2;
    learner.gbdt.max_rounds = 200;
    learner.gbdt.max_bin = 64;
    return learner;
}

std::array<double, kNumFrontHypotheses> FrontHypotheses(double learned) {
    return {WrapAngle(learned), WrapAngle(learned + std::numbers::pi)};
}

namespace {

// What one reading's frame shows of the outline (+along = the front).
struct FrameCues {
    double extent_along = 0.0, extent_across = 0.0;
    double closeness = 0.0;  ///< mean distance to the nearest edge of the bounding rectangle [m]
    double top_offset = 0.0, mean_offset = 0.0, weighted_offset = 0.0;  ///< along, / extent
    double front_minus_back = 0.0;  ///< highest point of the front third - of the back third [m]
    double mean_front_minus_back = 0.0;  ///< mean height of the front third - the back third [m]
    /// How much farther the body's tall part (the cabin) stays from the front end than from the
    /// back end [m]: a bonnet is longer than a boot.
    double gap_front_minus_back = 0.0;
};

FrameCues CuesInFrame(const ClusterOutline& outline, const Eigen::Vector2d& centre, double heading,
                      double z_min, double z_max) {
    const auto& p = outline.points;
    const Eigen::Index n = p.cols();
    const double c = std::cos(heading), s = std::sin(heading);
    double u_min = std::numeric_limits<double>::infinity(), u_max = -u_min, v_min = u_min,
           v_max = -u_min;
    for (Eigen::Index i = 0; i < n; ++i) {
        const double dx = p(0, i) - centre.x(), dy = p(1, i) - centre.y();
        const double u = c * dx + s * dy, v = -s * dx + c * dy;
        u_min = std::min(u_min, u);
        u_max = std::max(u_max, u);
        v_min = std::min(v_min, v);
        v_max = std::max(v_max, v);
    }
    FrameCues f;
    f.extent_along = u_max - u_min;
    f.extent_across = v_max - v_min;
    const double mid = 0.5 * (u_min + u_max);
    const double third = f.extent_along / 6.0;
    const double tall = z_min + 0.6 * (z_max - z_min);
    double u_sum = 0.0, top_sum = 0.0, weight_sum = 0.0, weighted_sum = 0.0;
    double front_top = z_min, back_top = z_min;
    double front_sum = 0.0, back_sum = 0.0;
    double tall_min = std::numeric_limits<double>::infinity(), tall_max = -tall_min;
    int top = 0, front = 0, back = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
        const double dx = p(0, i) - centre.x(), dy = p(1, i) - centre.y();
        const double u = c * dx + s * dy, v = -s * dx + c * dy, z = p(2, i);
        f.closeness += std::min(std::min(u - u_min, u_max - u), std::min(v - v_min, v_max - v));
        u_sum += u;
        if (z >= tall) {
            top_sum += u;
            ++top;
            tall_min = std::min(tall_min, u);
            tall_max = std::max(tall_max, u);
        }
        weighted_sum += (z - z_min) * u;
        weight_sum += z - z_min;
        if (u > mid + third) {
            front_top = std::max(front_top, z);
            front_sum += z;
            ++front;
        }
        if (u < mid - third) {
            back_top = std::max(back_top, z);
            back_sum += z;
            ++back;
        }
    }
    const double scale = 1.0 / std::max(f.extent_along, 0.5);
    const double mean = u_sum / double(n);
    f.closeness /= double(n);
    f.mean_offset = (mean - mid) * scale;
    f.top_offset = top > 0 ? (top_sum / top - mid) * scale : 0.0;
    f.weighted_offset = weight_sum > 0.0 ? (weighted_sum / weight_sum - mean) * scale : 0.0;
    f.front_minus_back = front_top - back_top;
    f.mean_front_minus_back =
        (front > 0 ? front_sum / front : z_min) - (back > 0 ? back_sum / back : z_min);
    if (top > 0) f.gap_front_minus_back = (u_max - tall_max) - (tall_min - u_min);
    return f;
}

}  // namespace

void FrontCues(const ClusterOutline& outline, double learned,
               Eigen::Matrix<double, kNumFrontHypotheses, kNumFrontCues>* cues) {
    const auto& p = outline.points;
    if (p.cols() == 0) throw std::invalid_argument("front cues: the outline has no point");
    const Eigen::Vector2d centre = p.topRows<2>().cast<double>().rowwise().mean();
    const double z_min = p.row(2).minCoeff(), z_max = p.row(2).maxCoeff();
    const double b = outline.ego_bearing;
    // The centroid in the vehicle's frame (up to the sensor's mounting offset): which side of the
    // road, how far ahead.
    const double ego_x = std::cos(b) * centre.x() - std::sin(b) * centre.y();
    const double ego_y = std::sin(b) * centre.x() + std::cos(b) * centre.y();
    const auto hypotheses = FrontHypotheses(learned);
    // One pass over the points: the reverse reading sees the same outline mirrored along it.
    const FrameCues f = CuesInFrame(outline, centre, hypotheses[0], z_min, z_max);
    for (int h = 0; h < kNumFrontHypotheses; ++h) {
        const double heading = hypotheses[size_t(h)];
        const double sign = h == 0 ? 1.0 : -1.0;
        (*cues).row(h) << f.extent_along, f.extent_across, f.closeness, sign * f.top_offset,
            sign * f.mean_offset, sign * f.front_minus_back, sign * f.weighted_offset,
            sign * f.mean_front_minus_back, sign * f.gap_front_minus_back, std::cos(heading),
            std::sin(heading), std::cos(heading + b), std::sin(heading + b), ego_x, ego_y,
            std::log1p(double(outline.cluster_points)), z_max - z_min, z_max;
    }
}

FrontChooser::FrontChooser(std::shared_ptr<const Learner> learner) : learner_(std::move(learner)) {
    if (learner_ == nullptr || learner_->NumFeatures() != kNumFrontCues) {
        throw std::invalid_argument("front chooser: expected a learner of " +
                                    std::to_string(kNumFrontCues) + " cues");
    }
}

void FrontChooser::Fit(const Eigen::MatrixXd& cues, const Eigen::VectorXd& errors,
                       const LearnerConfig& learner_config) {
    if (cues.rows() == 0 || cues.rows() != errors.size() || cues.cols() != kNumFrontCues) {
        throw std::invalid_argument("front chooser: " + std::to_string(cues.rows()) + " rows of " +
                                    std::to_string(cues.cols()) + " cues for " +
                                    std::to_string(errors.size()) + " errors");
    }
    std::unique_ptr<Learner> learner = MakeLearner(learner_config);
    learner->Fit(cues, errors);
    learner_ = std::move(learner);
}

FrontChoice FrontChooser::Choose(double learned, const ClusterOutline& outline,
                                 int min_points) const {
    if (!fitted() || min_points <= 0 || outline.cluster_points < min_points ||
        outline.points.cols() == 0) {
        return {learned, 0.0};
    }
    const auto hypotheses = FrontHypotheses(learned);
    Eigen::Matrix<double, kNumFrontHypotheses, kNumFrontCues> cues;
    FrontCues(outline, learned, &cues);
    std::array<double, kNumFrontHypotheses> errors{};
    int best = 0;
    for (int h = 0; h < kNumFrontHypotheses; ++h) {
        const Eigen::Matrix<double, kNumFrontCues, 1> row = cues.row(h).transpose();
        errors[size_t(h)] = learner_->Predict(row);
        if (errors[size_t(h)] < errors[size_t(best)]) best = h;
    }
    return {hypotheses[size_t(best)], errors[size_t(1 - best)] - errors[size_t(best)]};
}

}  // namespace frustum3d
