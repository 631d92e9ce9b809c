// The shared pieces of the nuScenes-schema writers (the fixture and the simulator).

#include "frustum3d/datasets/nuscenes_schema.hpp"

#include <nlohmann/json.hpp>
#include <numbers>
#include <stdexcept>

#include "frustum3d/core/base/random.hpp"
#include "frustum3d/core/geometry/transform.hpp"

namespace frustum3d {
namespace {

using Json = nlohmann::ordered_json;

/// The official attribute tokens, so that attribute tokens mean the same as in nuScenes.
const std::vector<std::pair<std::string, std::string>>& Attributes() {
    static const std::vector<std::pair<std::string, std::string>> attributes = {
        {"cb5118da1ab342aa947717dc53544259", "vehicle.moving"},
        {"c3246a1e22a14fcb878aa61e69ae3329", "vehicle.stopped"},
        {"58aa28b1c2a54dc88e169808c07331e3", "vehicle.parked"},
        {"a14936d865eb4216b396adae8cb3939c", "cycle.with_rider"},
        {"5a655f9751944309a277276b8f473452", "cycle.without_rider"},
        {"03aa62109bf043afafdea7d875dd4f43", "pedestrian.sitting_lying_down"},
        {"4d8821270b4a47e3a8a300cbec48188e", "pedestrian.standing"},
        {"ab83627ff28b465b85c427162dec722f", "pedestrian.moving"},
    };
    return attributes;
}

std::vector<std::string> Dumped(const std::vector<Json>& records) {
    std::vector<std::string> out;
    for (const Json& record : records) out.push_back(record.dump());
    return out;
}

}  // namespace

std::string NuScenesToken(std::string_view name) {
    uint64_t h = 0xCBF29CE484222325ull;  // FNV-1a
    for (const char c : name) h = (h ^ uint8_t(c)) * 0x100000001B3ull;
    const uint64_t halves[2] = {SplitMix64Hash(h), SplitMix64Hash(h ^ 0x5555555555555555ull)};
    static constexpr char kDigits[] = "0123456789abcdef";
    std::string token;
    for (const uint64_t half : halves) {
        for (int shift = 60; shift >= 0; shift -= 4) token += kDigits[(half >> shift) & 0xF];
    }
    return token;
}

const std::array<NuScenesCameraRig, 6>& NuScenesCameraRigs() {
    static const std::array<NuScenesCameraRig, 6> rig = {{
        {"CAM_FRONT", 0.0, {1.700, 0.016, 1.511}, 1266.4, 816.3, 491.5, -35491},
        {"CAM_FRONT_RIGHT", -55.0, {1.551, -0.493, 1.496}, 1260.8, 808.0, 495.3, -27612},
        {"CAM_BACK_RIGHT", -110.0, {1.015, -0.481, 1.562}, 1259.5, 807.3, 501.2, -20058},
        {"CAM_BACK", 180.0, {0.028, 0.003, 1.579}, 809.2, 829.2, 481.8, -10426},
        {"CAM_BACK_LEFT", 110.0, {1.036, 0.485, 1.591}, 1256.7, 792.1, 492.8, -528},
        {"CAM_FRONT_LEFT", 55.0, {1.524, 0.495, 1.509}, 1272.6, 826.6, 479.8, -43107},
    }};
    return rig;
}

Eigen::Vector3d NuScenesLidarTranslation() { return {0.943713, 0.0, 1.84023}; }

Eigen::Quaterniond NuScenesLidarRotation() { return QuaternionFromYaw(-0.5 * std::numbers::pi); }

Eigen::Quaterniond NuScenesCameraRotation(double yaw_deg) {
    // Columns: the camera's x (right), y (down), z (forward) axes in ego for a forward camera.
    Eigen::Matrix3d base;
    base << 0, 0, 1, -1, 0, 0, 0, -1, 0;
    return Eigen::Quaterniond(
        QuaternionFromYaw(yaw_deg * std::numbers::pi / 180.0).toRotationMatrix() * base);
}

std::array<double, 4> NuScenesWxyz(Eigen::Quaterniond q) {
    if (q.w() < 0.0) q.coeffs() = -q.coeffs();
    return {q.w() + 0.0, q.x() + 0.0, q.y() + 0.0, q.z() + 0.0};
}

const std::vector<std::string>& NuScenesCategoryNames() {
    static const std::vector<std::string> names = {
        "noise",
        "animal",
        "human.pedestrian.adult",
        "human.pedestrian.child",
        "human.pedestrian.construction_worker",
        "human.pedestrian.personal_mobility",
        "human.pedestrian.police_officer",
        "human.pedestrian.stroller",
        "human.pedestrian.wheelchair",
        "movable_object.barrier",
        "movable_object.debris",
        "movable_object.pushable_pullable",
        "movable_object.trafficcone",
        "static_object.bicycle_rack",
        "vehicle.bicycle",
        "vehicle.bus.bendy",
        "vehicle.bus.rigid",
        "vehicle.car",
        "vehicle.construction",
        "vehicle.emergency.ambulance",
        "vehicle.emergency.police",
        "vehicle.motorcycle",
        "vehicle.trailer",
        "vehicle.truck",
        "flat.driveable_surface",
        "flat.other",
        "flat.sidewalk",
        "flat.terrain",
        "static.manmade",
        "static.other",
        "static.vegetation",
        "vehicle.ego",
    };
    return names;
}

std::string NuScenesCategoryToken(std::string_view name) {
    return NuScenesToken(std::string("category/") + std::string(name));
}

std::string NuScenesAttributeToken(std::string_view name) {
    for (const auto& [token, attribute] : Attributes()) {
        if (attribute == name) return token;
    }
    throw std::invalid_argument("unknown nuScenes attribute '" + std::string(name) + "'");
}

std::string NuScenesFixedTable(std::string_view table) {
    std::vector<Json> records;
    if (table == "category") {
        int index = 0;
        for (const std::string& name : NuScenesCategoryNames()) {
            records.push_back(Json{{"token", NuScenesCategoryToken(name)},
                                   {"name", name},
                                   {"description", "nuScenes category " + name + "."},
                                   {"index", index++}});
        }
    } else if (table == "attribute") {
        for (const auto& [token, name] : Attributes()) {
            records.push_back(Json{
                {"token", token}, {"name", name}, {"description", "nuScenes attribute " + name}});
        }
    } else if (table == "visibility") {
        static const char* const kLevels[][2] = {{"v0-40", "0 and 40"},
                                                 {"v40-60", "40 and 60"},
                                                 {"v60-80", "60 and 80"},
                                                 {"v80-100", "80 and 100"}};
        for (int i = 0; i < 4; ++i) {
            records.push_back(
                Json{{"description",
                      std::string("visibility of whole object is between ") + kLevels[i][1] + "%"},
                     {"token", std::to_string(i + 1)},
                     {"level", kLevels[i][0]}});
        }
    } else {
        throw std::invalid_argument("no fixed nuScenes table '" + std::string(table) + "'");
    }
    return NuScenesTableText(Dumped(records));
}

std::string NuScenesTableText(const std::vector<std::string>& records) {
    std::string text = "[\n";
    for (size_t i = 0; i < records.size(); ++i) {
        text += records[i];
        text += i + 1 < records.size() ? ",\n" : "\n";
    }
    return text + "]\n";
}

}  // namespace frustum3d
