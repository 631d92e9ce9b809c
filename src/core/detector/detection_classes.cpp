#include "frustum3d/core/detector/detection_classes.hpp"

#include <algorithm>
#include <utility>

namespace frustum3d {

std::string NuScenesDetectionClass(std::string_view category) {
    // The detection challenge's mapping (nuScenes detection/README): general categories that are
    // not listed (animals, debris, static objects, ego) are not evaluated.
    static const std::pair<std::string_view, std::string_view> kMap[] = {
        {"movable_object.barrier", "barrier"},
        {"vehicle.bicycle", "bicycle"},
        {"vehicle.bus.bendy", "bus"},
        {"vehicle.bus.rigid", "bus"},
        {"vehicle.car", "car"},
        {"vehicle.construction", "construction_vehicle"},
        {"vehicle.motorcycle", "motorcycle"},
        {"human.pedestrian.adult", "pedestrian"},
        {"human.pedestrian.child", "pedestrian"},
        {"human.pedestrian.construction_worker", "pedestrian"},
        {"human.pedestrian.police_officer", "pedestrian"},
        {"movable_object.trafficcone", "traffic_cone"},
        {"vehicle.trailer", "trailer"},
        {"vehicle.truck", "truck"},
    };
    for (const auto& [name, detection] : kMap) {
        if (name == category) return std::string(detection);
    }
    return {};
}

std::string KittiDetectionClass(std::string_view type) {
    if (type == "Car") return "car";
    if (type == "Truck") return "truck";
    if (type == "Pedestrian") return "pedestrian";
    if (type == "Cyclist") return "bicycle";
    return {};
}

std::string KittiTypeOf(std::string_view detection_class) {
    if (detection_class == "car") return "Car";
    if (detection_class == "truck") return "Truck";
    if (detection_class == "pedestrian") return "Pedestrian";
    if (detection_class == "bicycle") return "Cyclist";
    return {};
}

bool IsDetectionClass(std::string_view name) {
    return std::find(kDetectionClasses.begin(), kDetectionClasses.end(), name) !=
           kDetectionClasses.end();
}

}  // namespace frustum3d
