// The tiny nuScenes-schema fixture: a few boxes around a car driving along +x, with LiDAR points on
// the box faces that face the sensor and on the ground, written as the 13 v1.0 tables.

#include "frustum3d/datasets/fixture.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "frustum3d/core/base/random.hpp"
#include "frustum3d/core/geometry/box3d.hpp"
#include "frustum3d/core/geometry/transform.hpp"
#include "frustum3d/datasets/nuscenes.hpp"
#include "frustum3d/datasets/nuscenes_schema.hpp"
#include "frustum3d/datasets/nuscenes_writer.hpp"
#include "frustum3d/io/errors.hpp"
#include "frustum3d/io/files.hpp"
#include "frustum3d/io/point_cloud.hpp"
#include "frustum3d/io/staged_output.hpp"

namespace frustum3d {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;

using Rng = SeededRng;

std::string Token(const std::string& name) { return NuScenesToken(name); }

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

/// The sensors of the rig: LIDAR_TOP, then the cameras.
std::vector<std::string> Channels() {
    std::vector<std::string> channels = {"LIDAR_TOP"};
    for (const auto& camera : Cameras()) channels.emplace_back(camera.channel);
    return channels;
}

/// One scene of the fixture: its names, where and when it is, and its objects.
struct TinyScene {
    std::string name, logfile;
    Eigen::Vector3d origin;
    int64_t t0 = 0;  ///< first keyframe [us]
    int samples = 0;
    std::vector<Object> objects;

    std::string SceneToken() const { return NuScenesToken("scene/" + name); }
    std::string SampleToken(int k) const {
        return k < 0 || k >= samples ? std::string()
                                     : NuScenesToken("sample/" + name + "/" + std::to_string(k));
    }
    std::string DataToken(const std::string& channel, int k) const {
        return k < 0 || k >= samples
                   ? std::string()
                   : NuScenesToken("sample_data/" + name + "/" + channel + "/" + std::to_string(k));
    }
    std::string InstanceToken(size_t o) const {
        return NuScenesToken("instance/" + name + "/" + std::to_string(o));
    }
    std::string AnnotationToken(size_t o, int k) const {
        return k < 0 || k >= samples ? std::string()
                                     : NuScenesToken("sample_annotation/" + name + "/" +
                                                     std::to_string(o) + "/" + std::to_string(k));
    }
    std::string CalibrationToken(const std::string& channel) const {
        return NuScenesToken("calibrated_sensor/" + logfile + "/" + channel);
    }
    /// The ego drives along +x at kEgoSpeed, level.
    Eigen::Vector3d EgoAt(int64_t timestamp) const {
        const double t = double(timestamp - t0) * 1e-6;
        return origin + Eigen::Vector3d(kEgoSpeed * t, 0.0, 0.0);
    }
};

TinyScene MakeTinyScene(int s, const TinyFixtureOptions& options) {
    TinyScene scene;
    char name_buffer[32];
    std::snprintf(name_buffer, sizeof(name_buffer), "scene-tiny-%02d", s + 1);
    scene.name = name_buffer;
    scene.logfile = "tiny-2018-08-01-12-00-0" + std::to_string(s % 10) + "+0800";
    scene.origin = Eigen::Vector3d(600.0 + 700.0 * s, 1600.0 - 500.0 * s, 0.0);
    scene.t0 = 1533110400000000 + int64_t(s) * 600000000;  // 10 min apart
    scene.samples = options.samples_per_scene;
    return scene;
}

void AddSensors(const std::vector<std::string>& channels, NuScenesTables* tables) {
    for (const auto& channel : channels) {
        tables->sensor.push_back(
            {Token("sensor/" + channel), channel, channel == "LIDAR_TOP" ? "lidar" : "camera"});
    }
}

/// The scene's log and its calibration (one per log, as in nuScenes); returns ego <- sensor per
/// channel.
std::vector<Transform> AddLogAndCalibration(const TinyScene& scene, int s,
                                            const std::vector<std::string>& channels,
                                            NuScenesTables* tables) {
    tables->log.push_back({Token("log/" + scene.logfile), scene.logfile, "tiny", "2018-08-01",
                           s % 2 == 0 ? "singapore-onenorth" : "boston-seaport"});
    std::vector<Transform> T_ego_sensor;
    for (size_t c = 0; c < channels.size(); ++c) {
        NuScenesCalibratedSensorRecord record;
        record.token = scene.CalibrationToken(channels[c]);
        record.sensor_token = Token("sensor/" + channels[c]);
        if (c == 0) {
            record.translation = kLidarTranslation;
            record.rotation = NuScenesWxyz(LidarRotation());
            T_ego_sensor.push_back(MakeTransform(kLidarTranslation, LidarRotation()));
        } else {
            const CameraRig& rig = Cameras()[c - 1];
            record.translation = rig.translation;
            record.rotation = NuScenesWxyz(CameraRotation(rig.yaw_deg));
            Eigen::Matrix3d K;
            K << rig.f, 0.0, rig.cx, 0.0, rig.f, rig.cy, 0.0, 0.0, 1.0;
            record.camera_intrinsic = K;
            T_ego_sensor.push_back(MakeTransform(rig.translation, CameraRotation(rig.yaw_deg)));
        }
        tables->calibrated_sensor.push_back(std::move(record));
    }
    return T_ego_sensor;
}

/// Sample data and ego poses of sample k: each sensor has its own timestamp and its own ego
/// pose. Returns the LiDAR file name and sets `T_global_lidar` at the LiDAR's time.
std::string AddSensorData(const TinyScene& scene, int k, int64_t timestamp,
                          const std::vector<std::string>& channels, const Transform& T_ego_lidar,
                          NuScenesTables* tables, Transform* T_global_lidar) {
    std::string lidar_filename;
    for (size_t c = 0; c < channels.size(); ++c) {
        const bool lidar = c == 0;
        const int64_t sensor_time = lidar ? timestamp : timestamp + Cameras()[c - 1].offset_us;
        const Eigen::Vector3d ego_translation = scene.EgoAt(sensor_time);
        const std::string token = scene.DataToken(channels[c], k);
        tables->ego_pose.push_back({token, sensor_time, {1.0, 0.0, 0.0, 0.0}, ego_translation});
        const std::string filename = "samples/" + channels[c] + "/" + scene.logfile + "__" +
                                     channels[c] + "__" + std::to_string(sensor_time) +
                                     (lidar ? ".pcd.bin" : ".jpg");
        tables->sample_data.push_back(
            {.token = token,
             .sample_token = scene.SampleToken(k),
             .ego_pose_token = token,
             .calibrated_sensor_token = scene.CalibrationToken(channels[c]),
             .timestamp = sensor_time,
             .fileformat = lidar ? "pcd" : "jpg",
             .is_key_frame = true,
             .height = lidar ? 0 : kImageHeight,
             .width = lidar ? 0 : kImageWidth,
             .filename = filename,
             .prev = scene.DataToken(channels[c], k - 1),
             .next = scene.DataToken(channels[c], k + 1)});
        if (lidar) {
            lidar_filename = filename;
            *T_global_lidar =
                MakeTransform(ego_translation, Eigen::Quaterniond::Identity()) * T_ego_lidar;
        }
    }
    return lidar_filename;
}

/// The LiDAR sweep, built in the global frame and written in the sensor frame; returns its points
/// in the sensor frame.
Points WriteSweep(const std::vector<Box3D>& boxes, const Transform& T_global_lidar,
                  const std::string& path, Rng* rng) {
    const Eigen::Vector3d eye = T_global_lidar.translation();
    std::vector<Eigen::Vector3d> global_points;
    for (const Box3D& box : boxes) AddFacePoints(box, eye, rng, &global_points);
    const size_t object_points = global_points.size();
    AddGroundPoints(eye, boxes, rng, &global_points);
    const Transform T_lidar_global = T_global_lidar.inverse(Eigen::Isometry);
    Points points(3, Eigen::Index(global_points.size()));
    std::vector<float> intensity(global_points.size());
    for (size_t i = 0; i < global_points.size(); ++i) {
        points.col(Eigen::Index(i)) = (T_lidar_global * global_points[i]).cast<float>();
        intensity[i] = float(i < object_points ? rng->Uniform(20, 80) : rng->Uniform(2, 12));
    }
    WriteFloatPointFile(path, 5, points, intensity);
    return points;
}

void AddAnnotations(const TinyScene& scene, int k, const std::vector<Box3D>& boxes,
                    const Points& points, const Transform& T_global_lidar, NuScenesTables* tables) {
    const Transform T_lidar_global = T_global_lidar.inverse(Eigen::Isometry);
    for (size_t o = 0; o < boxes.size(); ++o) {
        // num_lidar_pts as the loader will see it: the box moved into the LiDAR frame.
        Box3D box_lidar = boxes[o];
        box_lidar.center = T_lidar_global * boxes[o].center;
        box_lidar.yaw = TransformYaw(T_lidar_global.linear(), boxes[o].yaw);
        NuScenesAnnotationRecord record;
        record.token = scene.AnnotationToken(o, k);
        record.sample_token = scene.SampleToken(k);
        record.instance_token = scene.InstanceToken(o);
        record.visibility_token = "4";
        record.attribute_tokens = {NuScenesAttributeToken(scene.objects[o].attribute)};
        record.translation = boxes[o].center;
        record.size = {boxes[o].w, boxes[o].l, boxes[o].h};
        record.rotation = NuScenesWxyz(QuaternionFromYaw(boxes[o].yaw));
        record.prev = scene.AnnotationToken(o, k - 1);
        record.next = scene.AnnotationToken(o, k + 1);
        record.num_lidar_pts = CountPointsInBox(points, box_lidar);
        tables->sample_annotation.push_back(std::move(record));
    }
}

void AddSample(const TinyScene& scene, int k, const std::vector<std::string>& channels,
               const Transform& T_ego_lidar, const fs::path& root, Rng* rng,
               NuScenesTables* tables) {
    const int64_t timestamp = scene.t0 + int64_t(k) * 500000;
    const double t = double(timestamp - scene.t0) * 1e-6;
    tables->sample.push_back({scene.SampleToken(k), timestamp, scene.SampleToken(k - 1),
                              scene.SampleToken(k + 1), scene.SceneToken()});
    Transform T_global_lidar = Transform::Identity();
    const std::string lidar_filename =
        AddSensorData(scene, k, timestamp, channels, T_ego_lidar, tables, &T_global_lidar);
    std::vector<Box3D> boxes;
    for (const Object& object : scene.objects) boxes.push_back(BoxAt(object, t));
    const Points points = WriteSweep(boxes, T_global_lidar, (root / lidar_filename).string(), rng);
    AddAnnotations(scene, k, boxes, points, T_global_lidar, tables);
}

void AddInstancesAndScene(const TinyScene& scene, NuScenesTables* tables) {
    for (size_t o = 0; o < scene.objects.size(); ++o) {
        tables->instance.push_back({scene.InstanceToken(o),
                                    NuScenesCategoryToken(scene.objects[o].category), scene.samples,
                                    scene.AnnotationToken(o, 0),
                                    scene.AnnotationToken(o, scene.samples - 1)});
    }
    tables->scene.push_back({scene.SceneToken(), Token("log/" + scene.logfile), scene.samples,
                             scene.SampleToken(0), scene.SampleToken(scene.samples - 1), scene.name,
                             "Tiny fixture: parked cars, a truck, pedestrians, "
                             "ego driving straight along +x"});
}

}  // namespace

void WriteTinyNuScenesFixture(const std::string& dataroot, const TinyFixtureOptions& options) {
    Validate(options);
    StagedFolder staged(dataroot);  // the dataset appears whole or not at all
    const fs::path root(staged.path());
    Rng rng(options.seed);
    const std::vector<std::string> channels = Channels();
    NuScenesTables tables;
    AddSensors(channels, &tables);
    std::vector<std::string> scene_names, log_tokens;
    for (int s = 0; s < options.num_scenes; ++s) {
        TinyScene scene = MakeTinyScene(s, options);
        scene_names.push_back(scene.name);
        log_tokens.push_back(Token("log/" + scene.logfile));
        const std::vector<Transform> T_ego_sensor =
            AddLogAndCalibration(scene, s, channels, &tables);
        scene.objects = SceneObjects(scene.origin, &rng);
        for (int k = 0; k < scene.samples; ++k) {
            AddSample(scene, k, channels, T_ego_sensor[0], root, &rng, &tables);
        }
        AddInstancesAndScene(scene, &tables);
    }
    tables.map.push_back({Token("map/semantic_prior"), log_tokens, "semantic_prior", ""});
    tables.splits = {
        {"tiny_train", {scene_names.front()}},
        {"tiny_val", std::vector<std::string>(scene_names.begin() + 1, scene_names.end())}};
    WriteNuScenesTables(staged.path(), options.version, tables);
    staged.Commit();
}

std::vector<OptionSpec> FixtureOptionTable() {
    return {
        Required(TextOption("out", "Dataset root to write (replaced as a whole once complete)")),
        UnsignedOption("seed", "Random seed", std::to_string(TinyFixtureOptions{}.seed)),
    };
}

TinyFixtureOptions FixtureOptionsOf(const OptionValues& values) {
    TinyFixtureOptions options;
    options.seed = UnsignedOf(values, "seed", options.seed);
    return options;
}

}  // namespace frustum3d
