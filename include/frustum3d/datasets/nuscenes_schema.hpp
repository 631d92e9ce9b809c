#pragma once
// What every nuScenes-schema writer shares: deterministic tokens, the nuScenes-like sensor rig and
// the fixed tables (category, attribute, visibility) with their official names.

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "frustum3d/core/base/types.hpp"

namespace frustum3d {

/// A 32-hex token derived from a name (nuScenes tokens look the same); the same name gives the
/// same token everywhere.
std::string NuScenesToken(std::string_view name);

/// One camera of the nuScenes rig (cameras: x right, y down, z forward).
struct NuScenesCameraRig {
    const char* channel;
    double yaw_deg;               ///< optical axis in ego, from +x (forward) towards +y (left)
    Eigen::Vector3d translation;  ///< in ego [m]
    double f, cx, cy;             ///< intrinsics [px] of the 1600 x 900 image
    int64_t offset_us;            ///< camera time - LiDAR time [us]
};

inline constexpr int kNuScenesImageWidth = 1600;
inline constexpr int kNuScenesImageHeight = 900;

/// The six cameras in the order of kNuScenesCameras, with nuScenes-like values.
const std::array<NuScenesCameraRig, 6>& NuScenesCameraRigs();

/// LIDAR_TOP in ego: 1.84 m up, x right and y forward as in nuScenes.
Eigen::Vector3d NuScenesLidarTranslation();
Eigen::Quaterniond NuScenesLidarRotation();

/// Rotation ego <- camera of a level camera whose optical axis has this yaw in ego.
Eigen::Quaterniond NuScenesCameraRotation(double yaw_deg);

/// (w, x, y, z) with w >= 0 as nuScenes writes them (and no "-0.0").
std::array<double, 4> NuScenesWxyz(Eigen::Quaterniond q);

/// The 32 v1.0 category names, in lidarseg index order.
const std::vector<std::string>& NuScenesCategoryNames();

/// Token of a category of NuScenesCategoryNames (derived from its name).
std::string NuScenesCategoryToken(std::string_view name);

/// The official token of a nuScenes attribute ("vehicle.moving", ...). Throws
/// std::invalid_argument for an unknown name.
std::string NuScenesAttributeToken(std::string_view name);

/// The text of category.json, attribute.json or visibility.json ("category", "attribute",
/// "visibility"); visibility tokens are "1".."4" as in nuScenes. Throws std::invalid_argument for
/// another name.
std::string NuScenesFixedTable(std::string_view table);

/// A table file from records already serialised as JSON objects: one record per line.
std::string NuScenesTableText(const std::vector<std::string>& records);

}  // namespace frustum3d
