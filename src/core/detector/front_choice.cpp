#include "frustum3d/core/detector/front_choice.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "frustum3d/core/geometry/transform.hpp"

namespace frustum3d {

void OutlineOf(const Points& cluster, double ego_bearing, ClusterOutline* outline,
               const OutlinePoints* grown) {
    const Eigen::Index n = cluster.cols();
    const Eigen::Index kept = std::min<Eigen::Index>(n, kMaxOutlinePoints);
    outline->points.resize(3, kept);
    // Evenly spread over the cluster: LiDAR points come ring by ring.
    for (Eigen::Index k = 0; k < kept; ++k) outline->points.col(k) = cluster.col(k * n / kept);
    if (grown != nullptr) {
        outline->grown = *grown;
    } else {
        outline->grown.resize(3, 0);
    }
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

CabinSetbacks CabinSetbacksOf(const ClusterOutline& outline, const Box3D& box) {
    // The lower half of the height range is the body; the top quarter the cabin (glass and roof).
    constexpr double kBodyTop = 0.5, kCabinBottom = 0.75;
    const double c = std::cos(box.yaw), s = std::sin(box.yaw);
    const double half_l = 0.5 * box.l + kCabinCropMargin, half_w = 0.5 * box.w + kCabinCropMargin;
    const Eigen::Index from_cluster = outline.points.cols();
    const Eigen::Index count = from_cluster + outline.grown.cols();
    // The cluster's points, then the grown ones.
    const auto point = [&](Eigen::Index i) {
        return i < from_cluster ? outline.points.col(i) : outline.grown.col(i - from_cluster);
    };
    const auto in_footprint = [&](Eigen::Index i, double* u) {
        const auto q = point(i);
        const double dx = q(0) - box.center.x(), dy = q(1) - box.center.y();
        *u = c * dx + s * dy;
        return std::abs(*u) <= half_l && std::abs(-s * dx + c * dy) <= half_w;
    };
    double z_min = std::numeric_limits<double>::infinity(), z_max = -z_min, u = 0.0;
    for (Eigen::Index i = 0; i < count; ++i) {
        if (!in_footprint(i, &u)) continue;
        z_min = std::min(z_min, double(point(i)(2)));
        z_max = std::max(z_max, double(point(i)(2)));
    }
    CabinSetbacks setbacks;
    setbacks.front_gap = setbacks.back_gap = box.l;
    if (!(z_max > z_min)) return setbacks;
    const double body_top = z_min + kBodyTop * (z_max - z_min);
    const double cabin_bottom = z_min + kCabinBottom * (z_max - z_min);
    constexpr double kInf = std::numeric_limits<double>::infinity();
    double body_min = kInf, body_max = -kInf, cabin_min = kInf, cabin_max = -kInf;
    int body = 0, cabin = 0;
    for (Eigen::Index i = 0; i < count; ++i) {
        if (!in_footprint(i, &u)) continue;
        const double z = point(i)(2);
        if (z <= body_top) {
            body_min = std::min(body_min, u);
            body_max = std::max(body_max, u);
            ++body;
        } else if (z >= cabin_bottom) {
            cabin_min = std::min(cabin_min, u);
            cabin_max = std::max(cabin_max, u);
            ++cabin;
        }
    }
    if (body < 2 || cabin < 2) return setbacks;
    setbacks.front = body_max - cabin_max;
    setbacks.back = cabin_min - body_min;
    setbacks.front_gap = 0.5 * box.l - body_max;
    setbacks.back_gap = body_min + 0.5 * box.l;
    setbacks.read = true;
    return setbacks;
}

void FrontCues(const ClusterOutline& outline, const Box3D& learned_box,
               Eigen::Matrix<double, kNumFrontHypotheses, kNumFrontCues>* cues) {
    const double learned = learned_box.yaw;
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
    const CabinSetbacks setbacks = CabinSetbacksOf(outline, learned_box);
    for (int h = 0; h < kNumFrontHypotheses; ++h) {
        const double heading = hypotheses[size_t(h)];
        const double sign = h == 0 ? 1.0 : -1.0;
        // The reverse reading's front is the learned one's back.
        const double front_setback = h == 0 ? setbacks.front : setbacks.back;
        const double back_setback = h == 0 ? setbacks.back : setbacks.front;
        const double front_gap = h == 0 ? setbacks.front_gap : setbacks.back_gap;
        const double back_gap = h == 0 ? setbacks.back_gap : setbacks.front_gap;
        (*cues).row(h) << f.extent_along, f.extent_across, f.closeness, sign * f.top_offset,
            sign * f.mean_offset, sign * f.front_minus_back, sign * f.weighted_offset,
            sign * f.mean_front_minus_back, sign * f.gap_front_minus_back, std::cos(heading),
            std::sin(heading), std::cos(heading + b), std::sin(heading + b), ego_x, ego_y,
            std::log1p(double(outline.cluster_points)), z_max - z_min, z_max, front_setback,
            back_setback, front_gap, back_gap;
    }
}

FrontChooser::FrontChooser(std::shared_ptr<const Learner> learner) : learner_(std::move(learner)) {
    if (learner_ == nullptr) throw std::invalid_argument("front chooser: no learner");
    if (learner_->NumFeatures() != kNumFrontCues) {
        // 18 cues: a check trained before the cabin's setbacks were cues.
        throw std::invalid_argument("front chooser: the front check takes " +
                                    std::to_string(kNumFrontCues) + " cues, this one " +
                                    std::to_string(learner_->NumFeatures()) +
                                    " (an older build's front check: retrain)");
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

FrontChoice FrontChooser::Choose(const Box3D& learned_box, const ClusterOutline& outline,
                                 int min_points) const {
    const double learned = learned_box.yaw;
    if (!fitted() || min_points <= 0 || outline.cluster_points < min_points ||
        outline.points.cols() == 0) {
        return {learned, 0.0};
    }
    const auto hypotheses = FrontHypotheses(learned);
    Eigen::Matrix<double, kNumFrontHypotheses, kNumFrontCues> cues;
    FrontCues(outline, learned_box, &cues);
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
