// The tiny nuScenes-schema fixture: a few boxes around a car driving along +x, with LiDAR points on
// the box faces that face the sensor and on the ground, written as the 13 v1.0 tables.

#include "frustum3d/datasets/fixture.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "frustum3d/core/box3d.hpp"
#include "frustum3d/core/random.hpp"
#include "frustum3d/core/transform.hpp"
#include "frustum3d/datasets/nuscenes.hpp"
#include "frustum3d/datasets/nuscenes_schema.hpp"
#include "frustum3d/io/errors.hpp"
#include "frustum3d/io/files.hpp"
#include "frustum3d/io/point_cloud.hpp"

namespace frustum3d {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;
constexpr double kPi = std::numbers::pi;

using Rng = SeededRng;

std::string Token(const std::string& name) { return NuScenesToken(name); }
Json Wxyz(const Eigen::Quaterniond& q) { return Json(NuScenesWxyz(q)); }
Json Xyz(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

// ---------------------------------------------------------------------------------------------
// The rig (nuScenes-like values; cameras: x right, y down, z forward).

using CameraRig = NuScenesCameraRig;
const std::array<CameraRig, 6>& Cameras() { return NuScenesCameraRigs(); }

const Eigen::Vector3d kLidarTranslation = NuScenesLidarTranslation();
constexpr int kImageWidth = kNuScenesImageWidth;
constexpr int kImageHeight = kNuScenesImageHeight;
constexpr double kEgoSpeed = 5.0;  // [m/s] along global +x

Eigen::Quaterniond LidarRotation() { return NuScenesLidarRotation(); }
Eigen::Quaterniond CameraRotation(double yaw_deg) { return NuScenesCameraRotation(yaw_deg); }

// ---------------------------------------------------------------------------------------------
// The objects.

struct Object {
    std::string category;
    std::string attribute;
    Eigen::Vector3d start;     ///< box centre at the first sample (global)
    Eigen::Vector3d velocity;  ///< [m/s]
    double w, l, h, yaw;
};

std::vector<Object> SceneObjects(const Eigen::Vector3d& origin, Rng* rng) {
    auto car = [&](double x, double y, double yaw, double speed, const char* attribute) {
        const double w = rng->Uniform(1.8, 2.0), l = rng->Uniform(4.3, 4.8);
        const double h = rng->Uniform(1.45, 1.65);
        const Eigen::Vector3d velocity(speed * std::cos(yaw), speed * std::sin(yaw), 0.0);
        return Object{"vehicle.car",
                      attribute,
                      origin + Eigen::Vector3d(x + rng->Uniform(-1, 1), y, 0.5 * h),
                      velocity,
                      w,
                      l,
                      h,
                      yaw + rng->Uniform(-0.05, 0.05)};
    };
    auto pedestrian = [&](double x, double y, double speed, const char* attribute) {
        const double h = rng->Uniform(1.6, 1.85), yaw = rng->Uniform(-kPi, kPi);
        const Eigen::Vector3d velocity = speed * Eigen::Vector3d(1.0, 0.0, 0.0);
        return Object{"human.pedestrian.adult",
                      attribute,
                      origin + Eigen::Vector3d(x + rng->Uniform(-0.5, 0.5), y, 0.5 * h),
                      velocity,
                      rng->Uniform(0.6, 0.75),
                      rng->Uniform(0.6, 0.8),
                      h,
                      speed > 0 ? 0.0 : yaw};
    };
    std::vector<Object> objects;
    objects.push_back(car(12.0, -4.0, 0.0, 0.0, "vehicle.parked"));
    objects.push_back(car(21.0, 4.2, kPi, 0.0, "vehicle.parked"));
    objects.push_back(car(15.0, 0.2, 0.0, 7.0, "vehicle.moving"));
    objects.push_back(car(-11.0, -3.8, 0.0, 0.0, "vehicle.parked"));
    const double truck_h = rng->Uniform(2.9, 3.3);
    objects.push_back(
        Object{"vehicle.truck", "vehicle.stopped",
               origin + Eigen::Vector3d(31.0 + rng->Uniform(-1, 1), -4.5, 0.5 * truck_h),
               Eigen::Vector3d::Zero(), rng->Uniform(2.4, 2.6), rng->Uniform(7.5, 8.5), truck_h,
               rng->Uniform(-0.05, 0.05)});
    objects.push_back(pedestrian(7.0, 6.5, 1.2, "pedestrian.moving"));
    objects.push_back(pedestrian(14.0, -7.0, 0.0, "pedestrian.standing"));
    objects.push_back(pedestrian(3.0, 8.0, 0.0, "pedestrian.standing"));
    return objects;
}

double RoundMm(double v) { return std::round(v * 1000.0) / 1000.0; }

/// The box at time `t`, rounded to 1 mm as the released annotations are.
Box3D BoxAt(const Object& object, double t) {
    const Eigen::Vector3d center = object.start + t * object.velocity;
    Box3D box;
    box.center = {RoundMm(center.x()), RoundMm(center.y()), RoundMm(center.z())};
    box.w = RoundMm(object.w);
    box.l = RoundMm(object.l);
    box.h = RoundMm(object.h);
    box.yaw = WrapAngle(object.yaw);
    return box;
}

/// Points on the faces of `box` (global) that face `eye`, 2 cm inside so they count as inside.
void AddFacePoints(const Box3D& box, const Eigen::Vector3d& eye, Rng* rng,
                   std::vector<Eigen::Vector3d>* points) {
    const Eigen::Vector3d heading(std::cos(box.yaw), std::sin(box.yaw), 0.0);
    const Eigen::Vector3d left(-heading.y(), heading.x(), 0.0);
    const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
    struct Face {
        Eigen::Vector3d normal, u, v;
        double half_n, half_u, half_v;
    };
    const double hl = 0.5 * box.l, hw = 0.5 * box.w, hh = 0.5 * box.h;
    const std::array<Face, 5> faces = {{
        {heading, left, up, hl, hw, hh},
        {-heading, left, up, hl, hw, hh},
        {left, heading, up, hw, hl, hh},
        {-left, heading, up, hw, hl, hh},
        {up, heading, left, hh, hl, hw},
    }};
    constexpr double kInset = 0.02;
    for (const Face& face : faces) {
        const Eigen::Vector3d centre = box.center + face.half_n * face.normal;
        if (face.normal.dot(eye - centre) <= 0.0) continue;
        // Spacing grows with range like a spinning LiDAR's beam pattern.
        const double spacing = std::clamp(0.012 * (centre - eye).norm(), 0.05, 0.4);
        const int nu = std::max(1, int(2.0 * (face.half_u - kInset) / spacing));
        const int nv = std::max(1, int(2.0 * (face.half_v - kInset) / spacing));
        for (int i = 0; i < nu; ++i) {
            for (int j = 0; j < nv; ++j) {
                const double a = -face.half_u + kInset +
                                 (i + rng->Uniform(0.2, 0.8)) * 2.0 * (face.half_u - kInset) / nu;
                const double b = -face.half_v + kInset +
                                 (j + rng->Uniform(0.2, 0.8)) * 2.0 * (face.half_v - kInset) / nv;
                points->push_back(box.center + (face.half_n - kInset) * face.normal + a * face.u +
                                  b * face.v);
            }
        }
    }
}

/// Ground returns on rings around the LiDAR, left out under the boxes (they would be occluded).
void AddGroundPoints(const Eigen::Vector3d& lidar, const std::vector<Box3D>& boxes, Rng* rng,
                     std::vector<Eigen::Vector3d>* points) {
    for (double r = 2.5; r < 45.0; r *= 1.08) {
        for (int k = 0; k < 360; ++k) {
            const double azimuth = (k + rng->Uniform(0.0, 1.0)) * kPi / 180.0;
            const Eigen::Vector3d p(lidar.x() + r * std::cos(azimuth),
                                    lidar.y() + r * std::sin(azimuth), rng->Uniform(-0.02, 0.02));
            bool covered = false;
            for (const Box3D& box : boxes) {
                Box3D column = box;
                column.center.z() = 0.0;
                column.h = 1.0;
                if (BoxContains(column, p, 0.15)) {
                    covered = true;
                    break;
                }
            }
            if (!covered) points->push_back(p);
        }
    }
}

void Validate(const TinyFixtureOptions& options) {
    if (options.num_scenes < 1 || options.num_scenes > 99) {
        throw std::invalid_argument("TinyFixtureOptions.num_scenes must be in 1..99");
    }
    if (options.samples_per_scene < 1 || options.samples_per_scene > 1000) {
        throw std::invalid_argument("TinyFixtureOptions.samples_per_scene must be in 1..1000");
    }
    if (options.version.empty() || options.version.find('/') != std::string::npos) {
        throw std::invalid_argument("TinyFixtureOptions.version must be a folder name");
    }
}

/// One record per line, as the shared nuScenes folders are written.
std::string TableText(const std::vector<Json>& records) {
    std::vector<std::string> lines;
    for (const Json& record : records) lines.push_back(record.dump());
    return NuScenesTableText(lines);
}

}  // namespace

void WriteTinyNuScenesFixture(const std::string& dataroot, const TinyFixtureOptions& options) {
    Validate(options);
    const fs::path root(dataroot);
    const fs::path version_dir = root / options.version;
    Rng rng(options.seed);

    std::vector<Json> sensor, calibrated_sensor, log, scene, sample, sample_data, ego_pose,
        sample_annotation, instance;
    std::vector<std::string> channels = {"LIDAR_TOP"};
    for (const auto& camera : Cameras()) channels.emplace_back(camera.channel);
    for (const auto& channel : channels) {
        sensor.push_back(Json{{"token", Token("sensor/" + channel)},
                              {"channel", channel},
                              {"modality", channel == "LIDAR_TOP" ? "lidar" : "camera"}});
    }

    std::vector<std::string> scene_names, log_tokens;
    for (int s = 0; s < options.num_scenes; ++s) {
        char name_buffer[32];
        std::snprintf(name_buffer, sizeof(name_buffer), "scene-tiny-%02d", s + 1);
        const std::string scene_name = name_buffer;
        scene_names.push_back(scene_name);
        const std::string logfile = "tiny-2018-08-01-12-00-0" + std::to_string(s % 10) + "+0800";
        const std::string log_token = Token("log/" + logfile);
        log_tokens.push_back(log_token);
        log.push_back(Json{{"token", log_token},
                           {"logfile", logfile},
                           {"vehicle", "tiny"},
                           {"date_captured", "2018-08-01"},
                           {"location", s % 2 == 0 ? "singapore-onenorth" : "boston-seaport"}});

        // One calibration per log, as in nuScenes.
        std::vector<std::string> calib_tokens;
        std::vector<Transform> T_ego_sensor;
        for (size_t c = 0; c < channels.size(); ++c) {
            const std::string token = Token("calibrated_sensor/" + logfile + "/" + channels[c]);
            calib_tokens.push_back(token);
            Json record{{"token", token}, {"sensor_token", Token("sensor/" + channels[c])}};
            if (c == 0) {
                record["translation"] = Xyz(kLidarTranslation);
                record["rotation"] = Wxyz(LidarRotation());
                record["camera_intrinsic"] = Json::array();
                T_ego_sensor.push_back(MakeTransform(kLidarTranslation, LidarRotation()));
            } else {
                const CameraRig& rig = Cameras()[c - 1];
                record["translation"] = Xyz(rig.translation);
                record["rotation"] = Wxyz(CameraRotation(rig.yaw_deg));
                record["camera_intrinsic"] =
                    Json::array({Json::array({rig.f, 0.0, rig.cx}),
                                 Json::array({0.0, rig.f, rig.cy}), Json::array({0.0, 0.0, 1.0})});
                T_ego_sensor.push_back(MakeTransform(rig.translation, CameraRotation(rig.yaw_deg)));
            }
            calibrated_sensor.push_back(std::move(record));
        }

        const Eigen::Vector3d origin(600.0 + 700.0 * s, 1600.0 - 500.0 * s, 0.0);
        const int64_t t0 = 1533110400000000 + int64_t(s) * 600000000;  // 10 min apart
        const std::vector<Object> objects = SceneObjects(origin, &rng);
        const std::string scene_token = Token("scene/" + scene_name);
        auto sample_token = [&](int k) {
            return k < 0 || k >= options.samples_per_scene
                       ? std::string()
                       : Token("sample/" + scene_name + "/" + std::to_string(k));
        };
        auto data_token = [&](size_t c, int k) {
            return k < 0 || k >= options.samples_per_scene
                       ? std::string()
                       : Token("sample_data/" + scene_name + "/" + channels[c] + "/" +
                               std::to_string(k));
        };
        auto annotation_token = [&](size_t o, int k) {
            return k < 0 || k >= options.samples_per_scene
                       ? std::string()
                       : Token("sample_annotation/" + scene_name + "/" + std::to_string(o) + "/" +
                               std::to_string(k));
        };
        auto ego_at = [&](int64_t timestamp) -> Eigen::Vector3d {
            const double t = double(timestamp - t0) * 1e-6;
            return origin + Eigen::Vector3d(kEgoSpeed * t, 0.0, 0.0);
        };

        for (int k = 0; k < options.samples_per_scene; ++k) {
            const int64_t timestamp = t0 + int64_t(k) * 500000;
            const double t = double(timestamp - t0) * 1e-6;
            sample.push_back(Json{{"token", sample_token(k)},
                                  {"timestamp", timestamp},
                                  {"prev", sample_token(k - 1)},
                                  {"next", sample_token(k + 1)},
                                  {"scene_token", scene_token}});

            // Sensor data: each sensor has its own timestamp and its own ego pose.
            Transform T_global_lidar = Transform::Identity();
            std::string lidar_filename;
            for (size_t c = 0; c < channels.size(); ++c) {
                const int64_t sensor_time =
                    c == 0 ? timestamp : timestamp + Cameras()[c - 1].offset_us;
                const Eigen::Vector3d ego_translation = ego_at(sensor_time);
                const std::string token = data_token(c, k);
                ego_pose.push_back(Json{{"token", token},
                                        {"timestamp", sensor_time},
                                        {"rotation", Json::array({1.0, 0.0, 0.0, 0.0})},
                                        {"translation", Xyz(ego_translation)}});
                const bool lidar = c == 0;
                const std::string filename = "samples/" + channels[c] + "/" + logfile + "__" +
                                             channels[c] + "__" + std::to_string(sensor_time) +
                                             (lidar ? ".pcd.bin" : ".jpg");
                sample_data.push_back(Json{{"token", token},
                                           {"sample_token", sample_token(k)},
                                           {"ego_pose_token", token},
                                           {"calibrated_sensor_token", calib_tokens[c]},
                                           {"timestamp", sensor_time},
                                           {"fileformat", lidar ? "pcd" : "jpg"},
                                           {"is_key_frame", true},
                                           {"height", lidar ? 0 : kImageHeight},
                                           {"width", lidar ? 0 : kImageWidth},
                                           {"filename", filename},
                                           {"prev", data_token(c, k - 1)},
                                           {"next", data_token(c, k + 1)}});
                if (lidar) {
                    lidar_filename = filename;
                    T_global_lidar =
                        MakeTransform(ego_translation, Eigen::Quaterniond::Identity()) *
                        T_ego_sensor[0];
                }
            }

            // The LiDAR sweep, built in the global frame and stored in the sensor frame.
            std::vector<Box3D> boxes;
            for (const Object& object : objects) boxes.push_back(BoxAt(object, t));
            const Eigen::Vector3d eye = T_global_lidar.translation();
            std::vector<Eigen::Vector3d> global_points;
            for (const Box3D& box : boxes) AddFacePoints(box, eye, &rng, &global_points);
            const size_t object_points = global_points.size();
            AddGroundPoints(eye, boxes, &rng, &global_points);
            const Transform T_lidar_global = T_global_lidar.inverse(Eigen::Isometry);
            Points points(3, Eigen::Index(global_points.size()));
            std::vector<float> intensity(global_points.size());
            for (size_t i = 0; i < global_points.size(); ++i) {
                points.col(Eigen::Index(i)) = (T_lidar_global * global_points[i]).cast<float>();
                intensity[i] = float(i < object_points ? rng.Uniform(20, 80) : rng.Uniform(2, 12));
            }
            WriteFloatPointFile((root / lidar_filename).string(), 5, points, intensity);

            for (size_t o = 0; o < objects.size(); ++o) {
                // num_lidar_pts as the loader will see it: the box moved into the LiDAR frame.
                Box3D box_lidar = boxes[o];
                box_lidar.center = T_lidar_global * boxes[o].center;
                box_lidar.yaw = TransformYaw(T_lidar_global.linear(), boxes[o].yaw);
                sample_annotation.push_back(Json{
                    {"token", annotation_token(o, k)},
                    {"sample_token", sample_token(k)},
                    {"instance_token", Token("instance/" + scene_name + "/" + std::to_string(o))},
                    {"visibility_token", "4"},
                    {"attribute_tokens",
                     Json::array({NuScenesAttributeToken(objects[o].attribute)})},
                    {"translation", Xyz(boxes[o].center)},
                    {"size", Json::array({boxes[o].w, boxes[o].l, boxes[o].h})},
                    {"rotation", Wxyz(QuaternionFromYaw(boxes[o].yaw))},
                    {"prev", annotation_token(o, k - 1)},
                    {"next", annotation_token(o, k + 1)},
                    {"num_lidar_pts", CountPointsInBox(points, box_lidar)},
                    {"num_radar_pts", 0}});
            }
        }
        for (size_t o = 0; o < objects.size(); ++o) {
            instance.push_back(Json{
                {"token", Token("instance/" + scene_name + "/" + std::to_string(o))},
                {"category_token", NuScenesCategoryToken(objects[o].category)},
                {"nbr_annotations", options.samples_per_scene},
                {"first_annotation_token", annotation_token(o, 0)},
                {"last_annotation_token", annotation_token(o, options.samples_per_scene - 1)}});
        }
        scene.push_back(Json{{"token", scene_token},
                             {"log_token", log_token},
                             {"nbr_samples", options.samples_per_scene},
                             {"first_sample_token", sample_token(0)},
                             {"last_sample_token", sample_token(options.samples_per_scene - 1)},
                             {"name", scene_name},
                             {"description",
                              "Tiny fixture: parked cars, a truck, pedestrians, "
                              "ego driving straight along +x"}});
    }

    const std::vector<Json> map = {Json{{"token", Token("map/semantic_prior")},
                                        {"log_tokens", log_tokens},
                                        {"category", "semantic_prior"},
                                        {"filename", ""}}};
    const std::vector<std::pair<const char*, std::vector<Json>>> tables = {
        {"calibrated_sensor", calibrated_sensor},
        {"ego_pose", ego_pose},
        {"instance", instance},
        {"log", log},
        {"map", map},
        {"sample", sample},
        {"sample_annotation", sample_annotation},
        {"sample_data", sample_data},
        {"scene", scene},
        {"sensor", sensor},
    };
    for (const auto& [name, records] : tables) {
        WriteFileAtomic((version_dir / (std::string(name) + ".json")).string(), TableText(records));
    }
    for (const char* name : {"attribute", "category", "visibility"}) {
        WriteFileAtomic((version_dir / (std::string(name) + ".json")).string(),
                        NuScenesFixedTable(name));
    }
    Json splits = Json::object();
    splits["tiny_train"] = Json::array({scene_names.front()});
    splits["tiny_val"] = Json::array();
    for (size_t s = 1; s < scene_names.size(); ++s) splits["tiny_val"].push_back(scene_names[s]);
    WriteFileAtomic((version_dir / "splits.json").string(), splits.dump() + "\n");
}

}  // namespace frustum3d
