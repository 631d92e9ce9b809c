#include "frustum3d/core/learners/box_regressor.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "frustum3d/core/base/parallel.hpp"
#include "frustum3d/core/geometry/transform.hpp"
#include "frustum3d/core/learners/svr.hpp"

namespace frustum3d {
namespace {

constexpr double kMinSize = 0.01;  // [m] a regressed size is never zero or negative

}  // namespace

BoxRegressorConfig BoxRegressorConfig::Paper() {
    BoxRegressorConfig config;
    config.centre = Centre::kAbsolute;
    config.yaw = Yaw::kRaw;
    config.learner.svr.epsilon = 0.01;
    return config;
}

LearnerConfig BoxRegressorConfig::DefaultLearner() {
    LearnerConfig learner;
    learner.svr.epsilon = 0.02;
    return learner;
}

std::vector<std::string> RegressionTargetNames(const BoxRegressorConfig& config) {
    std::vector<std::string> names;
    if (config.centre == BoxRegressorConfig::Centre::kAbsolute) {
        names = {"x", "y", "z"};
    } else {
        names = {"dx", "dy", "dz"};
    }
    names.insert(names.end(), {"w", "l", "h"});
    if (config.yaw == BoxRegressorConfig::Yaw::kRaw) {
        names.push_back("yaw");
    } else {
        names.insert(names.end(), {"yaw_sin", "yaw_cos"});
    }
    if (config.yaw == BoxRegressorConfig::Yaw::kAxis) {
        names.insert(names.end(), {"axis_sin", "axis_cos"});
    }
    return names;
}

Eigen::VectorXd EncodeBoxTargets(const Box3D& box, const Eigen::Vector3d& centroid,
                                 const BoxRegressorConfig& config) {
    using Yaw = BoxRegressorConfig::Yaw;
    Eigen::VectorXd t(config.yaw == Yaw::kRaw ? 7 : config.yaw == Yaw::kSinCos ? 8 : 10);
    const Eigen::Vector3d centre =
        config.centre == BoxRegressorConfig::Centre::kAbsolute ? box.center : box.center - centroid;
    t.head<3>() = centre;
    t[3] = box.w;
    t[4] = box.l;
    t[5] = box.h;
    if (config.yaw == Yaw::kRaw) {
        t[6] = box.yaw;
    } else {
        t[6] = std::sin(box.yaw);
        t[7] = std::cos(box.yaw);
    }
    if (config.yaw == Yaw::kAxis) {
        t[8] = std::sin(2.0 * box.yaw);
        t[9] = std::cos(2.0 * box.yaw);
    }
    return t;
}

Box3D DecodeBoxTargets(const Eigen::Ref<const Eigen::VectorXd>& t, const Eigen::Vector3d& centroid,
                       const BoxRegressorConfig& config) {
    Box3D box;
    box.center = t.head<3>();
    if (config.centre != BoxRegressorConfig::Centre::kAbsolute) box.center += centroid;
    box.w = std::max(kMinSize, t[3]);
    box.l = std::max(kMinSize, t[4]);
    box.h = std::max(kMinSize, t[5]);
    switch (config.yaw) {
        case BoxRegressorConfig::Yaw::kRaw:
            box.yaw = WrapAngle(t[6]);
            break;
        case BoxRegressorConfig::Yaw::kSinCos:
            box.yaw = std::atan2(t[6], t[7]);
            break;
        case BoxRegressorConfig::Yaw::kAxis: {
            // Of the axis' two directions, the one nearer the (sin, cos) reading.
            const double axis = 0.5 * std::atan2(t[8], t[9]);
            const bool forward = std::cos(axis) * t[7] + std::sin(axis) * t[6] >= 0.0;
            box.yaw = WrapAngle(forward ? axis : axis + std::numbers::pi);
            break;
        }
    }
    return box;
}

BoxRegressor::BoxRegressor(BoxRegressorConfig config,
                           std::vector<std::shared_ptr<const Learner>> learners)
    : config_(std::move(config)), learners_(std::move(learners)) {
    const size_t targets = RegressionTargetNames(config_).size();
    if (learners_.size() != targets) {
        throw std::invalid_argument("box regressor: " + std::to_string(learners_.size()) +
                                    " learners for " + std::to_string(targets) + " targets");
    }
    for (const auto& learner : learners_) {
        if (learner == nullptr || learner->NumFeatures() != learners_.front()->NumFeatures()) {
            throw std::invalid_argument("box regressor: learners disagree on the feature count");
        }
    }
    ShareKernel();
}

void BoxRegressor::ShareKernel() {
    std::vector<const Svr*> models;
    for (const auto& learner : learners_) models.push_back(learner->RbfExpansion());
    shared_kernel_ = SharedRbfKernel::Of(models);
}

void BoxRegressor::Fit(const Eigen::MatrixXd& features, const std::vector<Box3D>& boxes,
                       const std::vector<Eigen::Vector3d>& centroids,
                       const BoxRegressorConfig& config) {
    const size_t n = boxes.size();
    if (n == 0) throw std::invalid_argument("box regressor: no training objects");
    if (size_t(features.rows()) != n || centroids.size() != n) {
        throw std::invalid_argument("box regressor: features, boxes and centroids differ in count");
    }
    const size_t targets = RegressionTargetNames(config).size();
    Eigen::MatrixXd Y(n, targets);
    for (size_t i = 0; i < n; ++i) {
        Y.row(Eigen::Index(i)) = EncodeBoxTargets(boxes[i], centroids[i], config).transpose();
    }
    // Targets are independent problems; with grid search, parallelism moves inside each search.
    LearnerConfig learner_config = config.learner;
    const int outer_threads = learner_config.grid_search ? 1 : config.threads;
    learner_config.threads = learner_config.grid_search ? config.threads : 1;
    std::vector<std::shared_ptr<const Learner>> learners(targets);
    // The targets share the feature rows: whatever the learner can compute once for them.
    const std::shared_ptr<const SharedFit> shared =
        MakeLearner(learner_config)->PrepareSharedFit(features);
    ParallelFor(targets, outer_threads, [&](size_t t) {
        std::unique_ptr<Learner> learner = MakeLearner(learner_config);
        learner->Fit(features, Y.col(Eigen::Index(t)), shared.get());
        learners[t] = std::move(learner);
    });
    // Replaced only once every target fitted: a failure leaves the regressor as it was.
    config_ = config;
    learners_ = std::move(learners);
    ShareKernel();
}

Box3D BoxRegressor::Predict(const Eigen::Ref<const Eigen::VectorXd>& features,
                            const Eigen::Vector3d& centroid, Eigen::VectorXd* targets) const {
    if (targets->size() != NumTargets()) targets->resize(NumTargets());
    if (shared_kernel_ != nullptr) {
        thread_local Eigen::VectorXd kernel;  // sized once per thread
        shared_kernel_->Predict(features, &kernel, *targets);
    } else {
        for (int t = 0; t < NumTargets(); ++t) (*targets)[t] = learners_[t]->Predict(features);
    }
    return DecodeBoxTargets(*targets, centroid, config_);
}

}  // namespace frustum3d
