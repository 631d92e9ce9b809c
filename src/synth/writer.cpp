// Writes simulated scenes as a nuScenes-schema dataset.

#include "frustum3d/synth/writer.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numbers>
#include <stdexcept>
#include <thread>
#include <vector>

#include "frustum3d/core/random.hpp"
#include "frustum3d/core/transform.hpp"
#include "frustum3d/datasets/nuscenes.hpp"
#include "frustum3d/datasets/nuscenes_schema.hpp"
#include "frustum3d/io/files.hpp"
#include "frustum3d/synth/render.hpp"

namespace frustum3d::synth {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;
constexpr double kPi = std::numbers::pi;
constexpr int64_t kSampleInterval = 500000;  // [us], nuScenes keyframes

double Seconds(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
}
double RoundMm(double v) { return std::round(v * 1000.0) / 1000.0 + 0.0; }
Json Xyz(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }
Json Wxyz(const Eigen::Quaterniond& q) { return Json(NuScenesWxyz(q)); }

void Validate(const SynthOptions& o) {
    if (o.num_scenes < 1 || o.num_scenes > 9999) {
        throw std::invalid_argument("SynthOptions.num_scenes must be in 1..9999");
    }
    if (o.samples_per_scene < 1 || o.samples_per_scene > 10000) {
        throw std::invalid_argument("SynthOptions.samples_per_scene must be in 1..10000");
    }
    if (o.train_scenes > o.num_scenes) {
        throw std::invalid_argument("SynthOptions.train_scenes exceeds num_scenes");
    }
    if (o.version.empty() || o.version.find('/') != std::string::npos) {
        throw std::invalid_argument("SynthOptions.version must be a folder name");
    }
    if (o.threads < 1) throw std::invalid_argument("SynthOptions.threads must be >= 1");
    if (o.lidar.beams < 1 || o.lidar.azimuth_steps < 1 || !(o.lidar.max_range > 0.0)) {
        throw std::invalid_argument(
            "SynthOptions.lidar: beams, azimuth steps and range must be > 0");
    }
}

/// One scene in the dataset: the world, where it is and what it is called.
struct SceneSlot {
    Scene scene;
    std::string name, logfile;
    Transform T_global_road = Transform::Identity();
    double yaw = 0.0;  ///< of the road frame in the global frame
    int64_t t0 = 0;    ///< first keyframe [us]
};

struct Rig {
    std::vector<std::string> channels;  ///< LIDAR_TOP, then the cameras
    std::vector<Transform> T_ego_sensor;
    std::vector<Eigen::Matrix3d> K;  ///< cameras only (index c - 1)
};

Rig MakeRig() {
    Rig rig;
    rig.channels.push_back("LIDAR_TOP");
    rig.T_ego_sensor.push_back(MakeTransform(NuScenesLidarTranslation(), NuScenesLidarRotation()));
    for (const NuScenesCameraRig& camera : NuScenesCameraRigs()) {
        rig.channels.push_back(camera.channel);
        rig.T_ego_sensor.push_back(
            MakeTransform(camera.translation, NuScenesCameraRotation(camera.yaw_deg)));
        Eigen::Matrix3d K;
        K << camera.f, 0.0, camera.cx, 0.0, camera.f, camera.cy, 0.0, 0.0, 1.0;
        rig.K.push_back(K);
    }
    return rig;
}

std::string SampleToken(const std::string& scene, int k, int n) {
    return k < 0 || k >= n ? std::string()
                           : NuScenesToken("sample/" + scene + "/" + std::to_string(k));
}
std::string DataToken(const std::string& scene, const std::string& channel, int k, int n) {
    return k < 0 || k >= n
               ? std::string()
               : NuScenesToken("sample_data/" + scene + "/" + channel + "/" + std::to_string(k));
}
std::string InstanceToken(const std::string& scene, size_t object) {
    return NuScenesToken("instance/" + scene + "/" + std::to_string(object));
}
std::string AnnotationToken(const std::string& scene, size_t object, int k) {
    return NuScenesToken("sample_annotation/" + scene + "/" + std::to_string(object) + "/" +
                         std::to_string(k));
}

/// The float32 x y z intensity ring layout of nuScenes .pcd.bin files.
std::string PointFileBytes(const LidarSweep& sweep) {
    const size_t n = size_t(sweep.points.cols());
    std::string bytes(n * 5 * sizeof(float), '\0');
    for (size_t i = 0; i < n; ++i) {
        const float record[5] = {sweep.points(0, Eigen::Index(i)), sweep.points(1, Eigen::Index(i)),
                                 sweep.points(2, Eigen::Index(i)), sweep.intensity[i],
                                 float(sweep.ring[i])};
        std::memcpy(bytes.data() + i * sizeof(record), record, sizeof(record));
    }
    return bytes;
}

int VisibilityLevel(const ObjectPixels& p) {
    if (p.total <= 0) return 1;
    const double f = double(p.visible) / double(p.total);
    return f < 0.4 ? 1 : f < 0.6 ? 2 : f < 0.8 ? 3 : 4;
}

struct AnnotationOut {
    size_t object = 0;
    Box3D box;  ///< global
    int points = 0;
    int visibility = 1;
};

struct SampleOut {
    std::vector<Json> sample_data, ego_pose;
    std::vector<AnnotationOut> annotations;
    int64_t points = 0, bytes = 0;
    double lidar_s = 0.0, render_s = 0.0, encode_s = 0.0, write_s = 0.0;
};

SampleOut MakeSample(const SceneSlot& slot, const Rig& rig, int k, const fs::path& root,
                     const SynthOptions& options, Renderer* renderer) {
    SampleOut out;
    const Scene& scene = slot.scene;
    const int n = options.samples_per_scene;
    const int64_t timestamp = slot.t0 + int64_t(k) * kSampleInterval;
    const std::string sample_token = SampleToken(slot.name, k, n);
    std::vector<ObjectPixels> pixels(scene.objects.size());
    LidarSweep sweep;
    for (size_t c = 0; c < rig.channels.size(); ++c) {
        const bool lidar = c == 0;
        const int64_t sensor_time =
            lidar ? timestamp : timestamp + NuScenesCameraRigs()[c - 1].offset_us;
        const double t = double(sensor_time - slot.t0) * 1e-6;
        const Transform T_road_ego = scene.EgoPose(t);
        const Transform T_global_ego = slot.T_global_road * T_road_ego;
        const Transform T_road_sensor = T_road_ego * rig.T_ego_sensor[c];
        const std::string token = DataToken(slot.name, rig.channels[c], k, n);
        out.ego_pose.push_back(Json{{"token", token},
                                    {"timestamp", sensor_time},
                                    {"rotation", Wxyz(Eigen::Quaterniond(T_global_ego.linear()))},
                                    {"translation", Xyz(T_global_ego.translation())}});
        const std::string filename = "samples/" + rig.channels[c] + "/" + slot.logfile + "__" +
                                     rig.channels[c] + "__" + std::to_string(sensor_time) +
                                     (lidar ? ".pcd.bin" : ".png");
        out.sample_data.push_back(
            Json{{"token", token},
                 {"sample_token", sample_token},
                 {"ego_pose_token", token},
                 {"calibrated_sensor_token",
                  NuScenesToken("calibrated_sensor/" + slot.logfile + "/" + rig.channels[c])},
                 {"timestamp", sensor_time},
                 {"fileformat", lidar ? "pcd" : "png"},
                 {"is_key_frame", true},
                 {"height", lidar ? 0 : kNuScenesImageHeight},
                 {"width", lidar ? 0 : kNuScenesImageWidth},
                 {"filename", filename},
                 {"prev", DataToken(slot.name, rig.channels[c], k - 1, n)},
                 {"next", DataToken(slot.name, rig.channels[c], k + 1, n)}});
        const Snapshot snapshot = SceneAt(scene, t);
        std::string bytes;
        if (lidar) {
            const auto start = Clock::now();
            const uint64_t seed = SeededRng::Derive(options.seed, uint64_t(slot.t0), uint64_t(k));
            sweep = CastLidar(scene, snapshot, T_road_sensor, options.lidar, seed);
            bytes = PointFileBytes(sweep);
            out.lidar_s += Seconds(start, Clock::now());
            out.points += sweep.points.cols();
        } else {
            auto start = Clock::now();
            CameraModel camera;
            camera.K = rig.K[c - 1];
            camera.T_road_cam = T_road_sensor;
            renderer->Render(scene, snapshot, camera, &pixels);
            const auto rendered = Clock::now();
            out.render_s += Seconds(start, rendered);
            if (!options.write_images) continue;
            bytes = EncodePalettePng(renderer->Image(), renderer->Width(), renderer->Height(),
                                     Palette());
            out.encode_s += Seconds(rendered, Clock::now());
        }
        const auto start = Clock::now();
        WriteFileAtomic((root / filename).string(), bytes);
        out.write_s += Seconds(start, Clock::now());
        out.bytes += int64_t(bytes.size());
    }

    // Annotations: every object within range of the LiDAR, its returns and its visible share.
    std::vector<int> returns(scene.objects.size(), 0);
    for (const int32_t owner : sweep.owner) {
        if (owner >= 0) ++returns[size_t(owner)];
    }
    const double t = double(timestamp - slot.t0) * 1e-6;
    const Eigen::Vector3d lidar = (scene.EgoPose(t) * rig.T_ego_sensor[0]).translation();
    for (size_t i = 0; i < scene.objects.size(); ++i) {
        const Box3D box = scene.ObjectBox(i, t);
        if ((box.center - lidar).head<2>().norm() > options.annotation_range) continue;
        AnnotationOut a;
        a.object = i;
        a.box = box;
        a.box.center = slot.T_global_road * box.center;
        a.box.yaw = WrapAngle(box.yaw + slot.yaw);
        a.points = returns[i];
        a.visibility = VisibilityLevel(pixels[i]);
        out.annotations.push_back(a);
    }
    return out;
}

}  // namespace

std::string SynthSceneName(int index) {
    char name[32];
    std::snprintf(name, sizeof(name), "synth-%04d", index);
    return name;
}

SynthSummary WriteSyntheticNuScenes(const std::string& dataroot, const SynthOptions& options) {
    Validate(options);
    const fs::path root(dataroot);
    const fs::path version_dir = root / options.version;
    const Rig rig = MakeRig();
    SynthSummary summary;

    // Scenes first (cheap), then every sample of every scene, in parallel when asked.
    const auto scene_start = Clock::now();
    std::vector<SceneSlot> slots(size_t(options.num_scenes));
    SceneConfig scene_config = options.scene;
    scene_config.duration = 0.5 * (options.samples_per_scene - 1) + 0.1;
    for (int s = 0; s < options.num_scenes; ++s) {
        SceneSlot& slot = slots[size_t(s)];
        SeededRng rng(SeededRng::Derive(options.seed, 0x5CE7E, uint64_t(s)));
        slot.scene = GenerateScene(rng.Next(), scene_config);
        slot.name = SynthSceneName(s);
        slot.logfile = "synth-" + std::to_string(options.seed) + "-" + slot.name.substr(6);
        slot.yaw = rng.Uniform(-kPi, kPi);
        slot.T_global_road = MakeTransform(
            Eigen::Vector3d(rng.Uniform(300.0, 2500.0), rng.Uniform(300.0, 2500.0), 0.0),
            QuaternionFromYaw(slot.yaw));
        slot.t0 = 1533110400000000 + int64_t(s) * 600000000;  // 10 min apart
    }
    summary.scene_s = Seconds(scene_start, Clock::now());

    const int total = options.num_scenes * options.samples_per_scene;
    std::vector<SampleOut> samples(static_cast<size_t>(total));
    std::atomic<int> next{0};
    std::exception_ptr failure;
    std::mutex failure_mutex;
    auto work = [&] {
        Renderer renderer(kNuScenesImageWidth, kNuScenesImageHeight);
        for (int i = next++; i < total; i = next++) {
            try {
                samples[size_t(i)] =
                    MakeSample(slots[size_t(i / options.samples_per_scene)], rig,
                               i % options.samples_per_scene, root, options, &renderer);
            } catch (...) {
                const std::lock_guard<std::mutex> lock(failure_mutex);
                if (!failure) failure = std::current_exception();
                next = total;
            }
        }
    };
    if (options.threads == 1) {
        work();
    } else {
        std::vector<std::thread> workers;
        for (int i = 0; i < std::min(options.threads, total); ++i) workers.emplace_back(work);
        for (std::thread& worker : workers) worker.join();
    }
    if (failure) std::rethrow_exception(failure);

    // The tables, in scene and sample order.
    std::vector<Json> sensor, calibrated_sensor, log, scene_table, sample, sample_data, ego_pose,
        sample_annotation, instance;
    for (const std::string& channel : rig.channels) {
        sensor.push_back(Json{{"token", NuScenesToken("sensor/" + channel)},
                              {"channel", channel},
                              {"modality", channel == "LIDAR_TOP" ? "lidar" : "camera"}});
    }
    std::vector<std::string> log_tokens, scene_names;
    const int n = options.samples_per_scene;
    for (int s = 0; s < options.num_scenes; ++s) {
        const SceneSlot& slot = slots[size_t(s)];
        scene_names.push_back(slot.name);
        const std::string log_token = NuScenesToken("log/" + slot.logfile);
        log_tokens.push_back(log_token);
        log.push_back(Json{{"token", log_token},
                           {"logfile", slot.logfile},
                           {"vehicle", "synth"},
                           {"date_captured", "2018-08-01"},
                           {"location", "synth-city"}});
        for (size_t c = 0; c < rig.channels.size(); ++c) {
            const Transform& T = rig.T_ego_sensor[c];
            Json record{{"token", NuScenesToken("calibrated_sensor/" + slot.logfile + "/" +
                                                rig.channels[c])},
                        {"sensor_token", NuScenesToken("sensor/" + rig.channels[c])},
                        {"translation", Xyz(T.translation())},
                        {"rotation", Wxyz(Eigen::Quaterniond(T.linear()))},
                        {"camera_intrinsic", Json::array()}};
            if (c > 0) {
                const Eigen::Matrix3d& K = rig.K[c - 1];
                record["camera_intrinsic"] =
                    Json::array({Json::array({K(0, 0), K(0, 1), K(0, 2)}),
                                 Json::array({K(1, 0), K(1, 1), K(1, 2)}),
                                 Json::array({K(2, 0), K(2, 1), K(2, 2)})});
            }
            calibrated_sensor.push_back(std::move(record));
        }
        // Which samples annotate each object, for the prev/next chains and the instances.
        std::vector<std::vector<int>> seen(slot.scene.objects.size());
        for (int k = 0; k < n; ++k) {
            for (const AnnotationOut& a : samples[size_t(s * n + k)].annotations) {
                seen[a.object].push_back(k);
            }
        }
        for (int k = 0; k < n; ++k) {
            SampleOut& out = samples[size_t(s * n + k)];
            sample.push_back(Json{{"token", SampleToken(slot.name, k, n)},
                                  {"timestamp", slot.t0 + int64_t(k) * kSampleInterval},
                                  {"prev", SampleToken(slot.name, k - 1, n)},
                                  {"next", SampleToken(slot.name, k + 1, n)},
                                  {"scene_token", NuScenesToken("scene/" + slot.name)}});
            for (Json& record : out.sample_data) sample_data.push_back(std::move(record));
            for (Json& record : out.ego_pose) ego_pose.push_back(std::move(record));
            for (const AnnotationOut& a : out.annotations) {
                const SceneObject& object = slot.scene.objects[a.object];
                const std::vector<int>& chain = seen[a.object];
                const size_t at = size_t(std::find(chain.begin(), chain.end(), k) - chain.begin());
                const std::string prev =
                    at > 0 ? AnnotationToken(slot.name, a.object, chain[at - 1]) : std::string();
                const std::string next = at + 1 < chain.size()
                                             ? AnnotationToken(slot.name, a.object, chain[at + 1])
                                             : std::string();
                const Eigen::Vector3d c(RoundMm(a.box.center.x()), RoundMm(a.box.center.y()),
                                        RoundMm(a.box.center.z()));
                sample_annotation.push_back(Json{
                    {"token", AnnotationToken(slot.name, a.object, k)},
                    {"sample_token", SampleToken(slot.name, k, n)},
                    {"instance_token", InstanceToken(slot.name, a.object)},
                    {"visibility_token", std::to_string(a.visibility)},
                    {"attribute_tokens", Json::array({NuScenesAttributeToken(object.attribute)})},
                    {"translation", Xyz(c)},
                    {"size", Json::array({RoundMm(a.box.w), RoundMm(a.box.l), RoundMm(a.box.h)})},
                    {"rotation", Wxyz(QuaternionFromYaw(a.box.yaw))},
                    {"prev", prev},
                    {"next", next},
                    {"num_lidar_pts", a.points},
                    {"num_radar_pts", 0}});
            }
            summary.points += out.points;
            summary.bytes += out.bytes;
            summary.lidar_s += out.lidar_s;
            summary.render_s += out.render_s;
            summary.encode_s += out.encode_s;
            summary.write_s += out.write_s;
            summary.annotations += int(out.annotations.size());
        }
        for (size_t o = 0; o < seen.size(); ++o) {
            if (seen[o].empty()) continue;
            instance.push_back(
                Json{{"token", InstanceToken(slot.name, o)},
                     {"category_token", NuScenesCategoryToken(slot.scene.objects[o].category)},
                     {"nbr_annotations", int(seen[o].size())},
                     {"first_annotation_token", AnnotationToken(slot.name, o, seen[o].front())},
                     {"last_annotation_token", AnnotationToken(slot.name, o, seen[o].back())}});
        }
        scene_table.push_back(Json{{"token", NuScenesToken("scene/" + slot.name)},
                                   {"log_token", log_token},
                                   {"nbr_samples", n},
                                   {"first_sample_token", SampleToken(slot.name, 0, n)},
                                   {"last_sample_token", SampleToken(slot.name, n - 1, n)},
                                   {"name", slot.name},
                                   {"description", "Simulated: " + slot.scene.description}});
    }
    summary.scenes = options.num_scenes;
    summary.samples = total;
    summary.instances = int(instance.size());

    const auto start = Clock::now();
    const std::vector<Json> map = {Json{{"token", NuScenesToken("map/synth")},
                                        {"log_tokens", log_tokens},
                                        {"category", "semantic_prior"},
                                        {"filename", ""}}};
    const std::vector<std::pair<const char*, std::vector<Json>*>> tables = {
        {"calibrated_sensor", &calibrated_sensor},
        {"ego_pose", &ego_pose},
        {"instance", &instance},
        {"log", &log},
        {"sample", &sample},
        {"sample_annotation", &sample_annotation},
        {"sample_data", &sample_data},
        {"scene", &scene_table},
        {"sensor", &sensor}};
    auto write_table = [&](const std::string& name, const std::vector<Json>& records) {
        std::vector<std::string> lines;
        lines.reserve(records.size());
        for (const Json& record : records) lines.push_back(record.dump());
        WriteFileAtomic((version_dir / (name + ".json")).string(), NuScenesTableText(lines));
    };
    for (const auto& [name, records] : tables) write_table(name, *records);
    write_table("map", map);
    for (const char* name : {"attribute", "category", "visibility"}) {
        WriteFileAtomic((version_dir / (std::string(name) + ".json")).string(),
                        NuScenesFixedTable(name));
    }
    int train = options.train_scenes;
    if (train < 0) {
        train = options.num_scenes < 2 ? options.num_scenes
                                       : std::clamp(int(std::lround(0.7 * options.num_scenes)), 1,
                                                    options.num_scenes - 1);
    }
    Json splits = Json::object();
    splits["train"] = Json::array();
    splits["val"] = Json::array();
    for (int s = 0; s < options.num_scenes; ++s) {
        splits[s < train ? "train" : "val"].push_back(scene_names[size_t(s)]);
    }
    WriteFileAtomic((version_dir / "splits.json").string(), splits.dump() + "\n");
    summary.write_s += Seconds(start, Clock::now());
    return summary;
}

}  // namespace frustum3d::synth
