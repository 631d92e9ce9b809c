#include "frustum3d/core/detector/axis_choice.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "frustum3d/core/geometry/transform.hpp"

namespace frustum3d {
namespace {

constexpr double kPi = std::numbers::pi;

}  // namespace

LearnerConfig AxisChoiceConfig::DefaultLearner() {
    LearnerConfig learner;
    learner.kind = "gbdt";
    learner.gbdt.max_depth = 4;
    learner.gbdt.learning_rate = 0.1;
    learner.gbdt.max_rounds = 300;
    learner.gbdt.max_bin = 64;
    return learner;
}

void CheckAxisChoiceConfig(const AxisChoiceConfig& config) {
    if (config.min_points < 0 || config.min_objects < 1 || config.folds < 2 ||
        config.lshape.angle_steps < 1 || config.lshape.max_points < 2 ||
        !(config.lshape.min_distance > 0.0) || !(config.lshape.edge_band > 0.0) ||
        !std::isfinite(config.lshape.min_distance) || !std::isfinite(config.lshape.edge_band)) {
        throw std::invalid_argument(
            "detector: axis_choice needs min_points >= 0, min_objects >= 1, folds >= 2, and an "
            "L-shape with angle_steps >= 1, max_points >= 2, finite min_distance and edge_band "
            "> 0");
    }
}

const char* HeadingSourceName(HeadingSource source) {
    switch (source) {
        case HeadingSource::kPrior:
            return "prior";
        case HeadingSource::kLearned:
            return "learned";
        case HeadingSource::kShapeLong:
            return "shape-long";
        case HeadingSource::kShapeShort:
            return "shape-short";
        case HeadingSource::kMotion:
            return "motion";
    }
    return "learned";
}

double HeadingOnAxis(double axis, double yaw) {
    const double forward = WrapAngle(axis);
    const double backward = WrapAngle(axis + kPi);
    return HeadingDifference(forward, yaw) <= HeadingDifference(backward, yaw) ? forward : backward;
}

std::array<double, kNumAxisHypotheses> AxisHypotheses(double learned_yaw,
                                                      const BevRectangle& rect) {
    return {AxisAngle(learned_yaw), AxisAngle(rect.heading), AxisAngle(rect.heading + 0.5 * kPi)};
}

void AxisCues(const ClusterOutline& outline, const BevRectangle& rect, const Box3D& learned,
              Eigen::Matrix<double, kNumAxisHypotheses, kNumAxisCues>* cues) {
    if (!rect.valid) throw std::invalid_argument("axis cues: the rectangle is invalid");
    const auto axes = AxisHypotheses(learned.yaw, rect);
    const auto& p = outline.points;
    const double range = std::max(0.1, learned.center.head<2>().norm());
    // The 2D box's width at the object's range, and its width over its height: 0 with the
    // has-box cue 0 when the outline has none (the boosted trees take no NaN to train on).
    const auto& a = outline.box_angles;
    const double image_width = std::tan(a[2]) - std::tan(a[0]);
    const double image_height = std::tan(a[3]) - std::tan(a[1]);
    const bool has_box = std::isfinite(image_width) && std::isfinite(image_height) &&
                         image_width > 0.0 && image_height > 0.0;
    const double implied_width = has_box ? range * image_width : 0.0;
    const double image_aspect = has_box ? image_width / image_height : 0.0;
    const double n = std::max(1, rect.points);
    for (int h = 0; h < kNumAxisHypotheses; ++h) {
        const double phi = axes[size_t(h)];
        const double c = std::cos(phi), s = std::sin(phi);
        double u_min = std::numeric_limits<double>::infinity(), u_max = -u_min, v_min = u_min,
               v_max = -u_min;
        for (Eigen::Index i = 0; i < p.cols(); ++i) {
            const double u = c * p(0, i) + s * p(1, i), v = -s * p(0, i) + c * p(1, i);
            u_min = std::min(u_min, u);
            u_max = std::max(u_max, u);
            v_min = std::min(v_min, v);
            v_max = std::max(v_max, v);
        }
        if (p.cols() == 0) u_min = u_max = v_min = v_max = 0.0;
        // The rectangle's face nearer in direction to this axis runs along it.
        const int along = HeadingDifferenceModPi(phi, rect.heading) <= 0.25 * kPi ? 0 : 1;
        // How wide a box of the learned size on this axis is across the ray (x).
        const double lateral =
            learned.l * std::abs(std::sin(phi)) + learned.w * std::abs(std::cos(phi));
        cues->row(h) << std::log1p(double(outline.cluster_points)), rect.contrast,
            rect.edge_distance, rect.edge_share, double(h), u_max - u_min, v_max - v_min,
            rect.face_extent[along], rect.face_extent[1 - along], rect.face_points[along] / n,
            std::sin(2.0 * phi), std::cos(2.0 * phi), lateral, implied_width,
            has_box ? lateral - implied_width : 0.0, image_aspect,
            lateral / std::max(0.1, learned.h), range, outline.truncated ? 1.0 : 0.0,
            has_box ? 1.0 : 0.0;
    }
}

AxisChooser::AxisChooser(std::shared_ptr<const Learner> learner) : learner_(std::move(learner)) {
    if (learner_ == nullptr) throw std::invalid_argument("axis chooser: no learner");
    if (learner_->NumFeatures() != kNumAxisCues) {
        throw std::invalid_argument("axis chooser: the axis check takes " +
                                    std::to_string(kNumAxisCues) + " cues, this one " +
                                    std::to_string(learner_->NumFeatures()) + " (retrain)");
    }
}

void AxisChooser::Fit(const Eigen::MatrixXd& cues, const Eigen::VectorXd& errors,
                      const LearnerConfig& learner_config) {
    if (cues.rows() == 0 || cues.rows() != errors.size() || cues.cols() != kNumAxisCues) {
        throw std::invalid_argument("axis chooser: " + std::to_string(cues.rows()) + " rows of " +
                                    std::to_string(cues.cols()) + " cues for " +
                                    std::to_string(errors.size()) + " errors");
    }
    std::unique_ptr<Learner> learner = MakeLearner(learner_config);
    learner->Fit(cues, errors);
    learner_ = std::move(learner);
}

AxisChoice AxisChooser::Choose(const Box3D& learned, const ClusterOutline& outline,
                               const AxisChoiceConfig& config) const {
    AxisChoice choice{learned.yaw, HeadingSource::kLearned};
    if (!fitted() || config.min_points <= 0 || outline.cluster_points < config.min_points ||
        outline.points.cols() < 2) {
        return choice;
    }
    const BevRectangle rect = FitLShapeXY(outline.points.topRows<2>(), config.lshape);
    if (!rect.valid) return choice;
    Eigen::Matrix<double, kNumAxisHypotheses, kNumAxisCues> cues;
    AxisCues(outline, rect, learned, &cues);
    int best = 0;
    double best_error = std::numeric_limits<double>::infinity();
    for (int h = 0; h < kNumAxisHypotheses; ++h) {
        const Eigen::Matrix<double, kNumAxisCues, 1> row = cues.row(h).transpose();
        const double error = learner_->Predict(row);
        if (error < best_error) {
            best_error = error;
            best = h;
        }
    }
    if (best == 0) return choice;
    const auto axes = AxisHypotheses(learned.yaw, rect);
    choice.heading = HeadingOnAxis(axes[size_t(best)], learned.yaw);
    choice.source = best == 1 ? HeadingSource::kShapeLong : HeadingSource::kShapeShort;
    return choice;
}

}  // namespace frustum3d
