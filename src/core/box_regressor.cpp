#include "frustum3d/core/box_regressor.hpp"

#include <cmath>
#include <stdexcept>

#include "frustum3d/core/parallel.hpp"
#include "frustum3d/core/transform.hpp"

namespace frustum3d {
namespace {

constexpr double kMinSize = 0.01;  // [m] a regressed size is never zero or negative

}  // namespace

BoxRegressorConfig BoxRegressorConfig::Paper() {
    BoxRegressorConfig config;
    config.centre = Centre::kAbsolute;
    config.yaw = Yaw::kRaw;
    return config;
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
    return names;
}

Eigen::VectorXd EncodeBoxTargets(const Box3D& box, const Eigen::Vector3d& centroid,
                                 const BoxRegressorConfig& config) {
    const bool sincos = config.yaw == BoxRegressorConfig::Yaw::kSinCos;
    Eigen::VectorXd t(sincos ? 8 : 7);
    const Eigen::Vector3d centre =
        config.centre == BoxRegressorConfig::Centre::kAbsolute ? box.center : box.center - centroid;
    t.head<3>() = centre;
    t[3] = box.w;
    t[4] = box.l;
    t[5] = box.h;
    if (sincos) {
        t[6] = std::sin(box.yaw);
        t[7] = std::cos(box.yaw);
    } else {
        t[6] = box.yaw;
    }
    return t;
}

Box3D DecodeBoxTargets(const Eigen::Ref<const Eigen::VectorXd>& t, const Eigen::Vector3d& centroid,
                       const BoxRegressorConfig& config) {
    Box3D box;
    box.center = t.head<3>();
    if (config.centre == BoxRegressorConfig::Centre::kClusterOffset) box.center += centroid;
    box.w = std::max(kMinSize, t[3]);
    box.l = std::max(kMinSize, t[4]);
    box.h = std::max(kMinSize, t[5]);
    box.yaw =
        config.yaw == BoxRegressorConfig::Yaw::kSinCos ? std::atan2(t[6], t[7]) : WrapAngle(t[6]);
    return box;
}

BoxRegressor::BoxRegressor(BoxRegressorConfig config, std::vector<Svr> models)
    : config_(std::move(config)), models_(std::move(models)) {
    if (int(models_.size()) != int(RegressionTargetNames(config_).size())) {
        throw std::invalid_argument(
            "box regressor: " + std::to_string(models_.size()) + " models for " +
            std::to_string(RegressionTargetNames(config_).size()) + " targets");
    }
    for (const Svr& model : models_) {
        if (model.NumFeatures() != models_.front().NumFeatures()) {
            throw std::invalid_argument("box regressor: models disagree on the feature count");
        }
    }
    chosen_.assign(models_.size(), config_.svr);
}

void BoxRegressor::Fit(const Eigen::MatrixXd& features, const std::vector<Box3D>& boxes,
                       const std::vector<Eigen::Vector3d>& centroids,
                       const BoxRegressorConfig& config) {
    const size_t n = boxes.size();
    if (n == 0) throw std::invalid_argument("box regressor: no training objects");
    if (size_t(features.rows()) != n || centroids.size() != n) {
        throw std::invalid_argument("box regressor: features, boxes and centroids differ in count");
    }
    config_ = config;
    const size_t targets = RegressionTargetNames(config).size();
    Eigen::MatrixXd Y(n, targets);
    for (size_t i = 0; i < n; ++i) {
        Y.row(Eigen::Index(i)) = EncodeBoxTargets(boxes[i], centroids[i], config).transpose();
    }
    models_.assign(targets, Svr());
    chosen_.assign(targets, config.svr);
    // Targets are independent problems; with grid search, parallelism moves inside each search.
    const int outer_threads = config.grid_search ? 1 : config.threads;
    ParallelFor(targets, outer_threads, [&](size_t t) {
        const Eigen::VectorXd y = Y.col(Eigen::Index(t));
        if (config.grid_search) {
            chosen_[t] = GridSearchSvr(features, y, config.svr, config.grid, config.threads).best;
        }
        models_[t] = Svr::Fit(features, y, chosen_[t]);
    });
}

Box3D BoxRegressor::Predict(const Eigen::Ref<const Eigen::VectorXd>& features,
                            const Eigen::Vector3d& centroid, Eigen::VectorXd* targets) const {
    if (targets->size() != NumTargets()) targets->resize(NumTargets());
    for (int t = 0; t < NumTargets(); ++t) (*targets)[t] = models_[t].Predict(features);
    return DecodeBoxTargets(*targets, centroid, config_);
}

}  // namespace frustum3d
