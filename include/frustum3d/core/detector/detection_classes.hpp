#pragma once
// The ten detection classes of the nuScenes detection challenge and the category mapping.

#include <array>
#include <string>
#include <string_view>

namespace frustum3d {

inline constexpr std::array<std::string_view, 10> kDetectionClasses = {
    "car",        "truck",      "bus",     "trailer",      "construction_vehicle",
    "pedestrian", "motorcycle", "bicycle", "traffic_cone", "barrier"};

/// nuScenes category name -> detection class, as the detection challenge maps it; empty when the
/// category is not evaluated (animals, debris, ...).
std::string NuScenesDetectionClass(std::string_view category);

/// KITTI type -> detection class: Car -> car, Truck -> truck, Pedestrian -> pedestrian,
/// Cyclist -> bicycle; empty for Van, Tram, Person_sitting, Misc and DontCare (which the KITTI
/// evaluation treats as neighbours or ignores).
std::string KittiDetectionClass(std::string_view type);

/// The KITTI type written for a detection class (the inverse of KittiDetectionClass); empty for
/// a class KITTI has no type for.
std::string KittiTypeOf(std::string_view detection_class);

/// Whether `name` is one of the ten detection classes.
bool IsDetectionClass(std::string_view name);

}  // namespace frustum3d
