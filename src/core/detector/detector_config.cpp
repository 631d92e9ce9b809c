#include "frustum3d/core/detector/detector_config.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace frustum3d {

DetectorConfig DetectorConfig::Paper() {
    DetectorConfig config;
    config.cluster.rule = ClusterChoiceConfig::Rule::kLargest;
    config.ground.method = GroundConfig::Method::kRansac;  // one plane per frame
    config.dbscan.reference_depth = 0.0;                   // one min_samples for every frustum
    config.dbscan.reference_scan_points = 0;               // and every sensor
    config.split.eps_ratio = 0.0;                          // DBSCAN's clusters as they are
    config.features.blocks = {"esf", "statistics"};
    config.features.esf.samples = 20000;  // the original ESF's
    config.regression = BoxRegressorConfig::Paper();
    config.frame = ObjectFrame::kLidar;
    config.front_choice.min_points = 0;
    config.axis_choice.min_points = 0;
    config.projection_fit.max_points = 0;
    config.box_fit.min_share = 0.0;
    return config;
}

DetectorConfig DetectorConfig::InLidarFrame() const {
    DetectorConfig config = *this;
    config.frame = ObjectFrame::kLidar;
    config.front_choice.min_points = 0;
    config.axis_choice.min_points = 0;
    return config;
}

bool KeepsOutlines(const DetectorConfig& config) {
    return config.front_choice.min_points > 0 || config.axis_choice.min_points > 0;
}

void CheckDetectorConfig(const DetectorConfig& config) {
    CheckGroundConfig(config.ground);
    CheckClusterSplitConfig(config.split);
    if (!(config.anchor_length > 0.0 && config.anchor_width > 0.0 &&
          std::isfinite(config.anchor_length) && std::isfinite(config.anchor_width))) {
        throw std::invalid_argument(
            "detector: anchor_length and anchor_width (the typical object size) must be finite "
            "and > 0");
    }
    const FrontChoiceConfig& check = config.front_choice;
    if (check.jitter_copies < 0 || check.jitter_copies > kMaxJitterCopies ||
        !(check.jitter_along >= 0.0) || !std::isfinite(check.jitter_along) ||
        !(check.jitter_yaw >= 0.0) || !std::isfinite(check.jitter_yaw)) {
        throw std::invalid_argument("detector: front_choice jitter_copies must be in [0, " +
                                    std::to_string(kMaxJitterCopies) +
                                    "], jitter_along and jitter_yaw finite and >= 0");
    }
    CheckScanGrowthConfig(check.scan_growth);
    CheckAxisChoiceConfig(config.axis_choice);
    CheckProjectionFitConfig(config.projection_fit);
    // The checks' cues read heights above the ground and the heading against the frustum's ray.
    if (config.frame != ObjectFrame::kObject &&
        (config.front_choice.min_points > 0 || config.axis_choice.min_points > 0)) {
        throw std::invalid_argument(
            "detector: the front check (front_choice/min_points) and the axis check "
            "(axis_choice/min_points) need the object frame (frame \"object\"); in the LiDAR "
            "frame set both to 0 (DetectorConfig::InLidarFrame)");
    }
    const std::vector<std::string>& classes = config.classes;
    for (size_t k = 0; k < classes.size(); ++k) {
        const auto before = classes.begin() + long(k);
        if (classes[k].empty() || std::find(classes.begin(), before, classes[k]) != before) {
            throw std::invalid_argument("detector: class list has an empty or repeated class '" +
                                        classes[k] + "'");
        }
    }
}

}  // namespace frustum3d
