// Writes simulated scenes as a nuScenes-schema dataset.

#include "frustum3d/synth/writer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <mutex>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <vector>

#include "frustum3d/core/base/parallel.hpp"
#include "frustum3d/core/base/random.hpp"
#include "frustum3d/core/base/timer.hpp"
#include "frustum3d/core/geometry/transform.hpp"
#include "frustum3d/datasets/nuscenes.hpp"
#include "frustum3d/datasets/nuscenes_schema.hpp"
#include "frustum3d/datasets/nuscenes_writer.hpp"
#include "frustum3d/io/files.hpp"
#include "frustum3d/io/staged_output.hpp"
#include "frustum3d/synth/render.hpp"

namespace frustum3d::synth {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;
constexpr int64_t kSampleInterval = 500000;  // [us], nuScenes keyframes
constexpr int64_t kSweepInterval = 50000;    // [us], nuScenes' LiDAR at 20 Hz

// "+ 0.0" turns -0.0 into 0.0, which nuScenes never writes.
double RoundMm(double v) { return std::round(v * 1000.0) / 1000.0 + 0.0; }
Eigen::Vector3d RoundMm(const Eigen::Vector3d& v) {
    return {RoundMm(v.x()), RoundMm(v.y()), RoundMm(v.z())};
}
NuScenesRotation Wxyz(const Eigen::Matrix3d& R) { return NuScenesWxyz(Eigen::Quaterniond(R)); }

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
    if (o.sweeps_per_sample < 0 || o.sweeps_per_sample > 9) {
        throw std::invalid_argument(
            "SynthOptions.sweeps_per_sample must be in 0..9 (20 Hz between 2 Hz keyframes)");
    }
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
    /// Scene time of the first keyframe [s]: the sweeps before it happen in the scene too.
    double lead = 0.0;
    /// The scene time of a timestamp [s].
    double SceneTime(int64_t timestamp) const { return lead + double(timestamp - t0) * 1e-6; }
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
/// The LIDAR_TOP sample_data of sample k: its keyframe (before = 0) or the sweep `before` scans
/// earlier; empty outside the scene.
std::string LidarToken(const std::string& scene, int k, int before, int n) {
    if (before == 0 || k < 0 || k >= n) return DataToken(scene, "LIDAR_TOP", k, n);
    return NuScenesToken("sample_data/" + scene + "/LIDAR_TOP/" + std::to_string(k) + "/sweep/" +
                         std::to_string(before));
}
/// The LIDAR_TOP chain with `sweeps` sweeps before each keyframe: (k, before) -> its prev / next.
std::string LidarPrev(const std::string& scene, int k, int before, int sweeps, int n) {
    return before < sweeps ? LidarToken(scene, k, before + 1, n) : LidarToken(scene, k - 1, 0, n);
}
std::string LidarNext(const std::string& scene, int k, int before, int sweeps, int n) {
    return before > 0 ? LidarToken(scene, k, before - 1, n) : LidarToken(scene, k + 1, sweeps, n);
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

/// Everything one sample contributes: its records, its annotations and its statistics.
struct SampleOut {
    std::vector<NuScenesSampleDataRecord> sample_data;
    std::vector<NuScenesEgoPoseRecord> ego_pose;
    std::vector<AnnotationOut> annotations;
    int64_t points = 0, bytes = 0;
    double lidar_s = 0.0, render_s = 0.0, encode_s = 0.0, write_s = 0.0;
};

/// One sensor of one sample: when it captured, and where it was.
struct SensorCapture {
    size_t channel = 0;      ///< index into Rig::channels; 0 is the LiDAR
    int64_t timestamp = 0;   ///< [us]
    double t = 0.0;          ///< scene time [s]
    Transform T_global_ego;  ///< ego pose at the sensor's time
    Transform T_road_sensor;
};

SensorCapture CaptureAt(const SceneSlot& slot, const Rig& rig, size_t c, int64_t timestamp) {
    SensorCapture capture;
    capture.channel = c;
    capture.timestamp = c == 0 ? timestamp : timestamp + NuScenesCameraRigs()[c - 1].offset_us;
    capture.t = slot.SceneTime(capture.timestamp);
    const Transform T_road_ego = slot.scene.EgoPose(capture.t);
    capture.T_global_ego = slot.T_global_road * T_road_ego;
    capture.T_road_sensor = T_road_ego * rig.T_ego_sensor[c];
    return capture;
}

/// The ego pose and sample_data records of one capture of sample k (a LiDAR sweep `before` scans
/// before its keyframe when before > 0); returns the file name it points at.
std::string AddCaptureRecords(const SceneSlot& slot, const Rig& rig, const SensorCapture& capture,
                              int k, int before, const SynthOptions& options, SampleOut* out) {
    const int n = options.samples_per_scene, sweeps = options.sweeps_per_sample;
    const std::string& channel = rig.channels[capture.channel];
    const bool lidar = capture.channel == 0;
    const std::string token =
        lidar ? LidarToken(slot.name, k, before, n) : DataToken(slot.name, channel, k, n);
    out->ego_pose.push_back({.token = token,
                             .timestamp = capture.timestamp,
                             .rotation = Wxyz(capture.T_global_ego.linear()),
                             .translation = capture.T_global_ego.translation()});
    const std::string filename = std::string(before > 0 ? "sweeps/" : "samples/") + channel + "/" +
                                 slot.logfile + "__" + channel + "__" +
                                 std::to_string(capture.timestamp) + (lidar ? ".pcd.bin" : ".png");
    out->sample_data.push_back({.token = token,
                                .sample_token = SampleToken(slot.name, k, n),
                                .ego_pose_token = token,
                                .calibrated_sensor_token = NuScenesToken(
                                    "calibrated_sensor/" + slot.logfile + "/" + channel),
                                .timestamp = capture.timestamp,
                                .fileformat = lidar ? "pcd" : "png",
                                .is_key_frame = before == 0,
                                .height = lidar ? 0 : kNuScenesImageHeight,
                                .width = lidar ? 0 : kNuScenesImageWidth,
                                .filename = filename,
                                .prev = lidar ? LidarPrev(slot.name, k, before, sweeps, n)
                                              : DataToken(slot.name, channel, k - 1, n),
                                .next = lidar ? LidarNext(slot.name, k, before, sweeps, n)
                                              : DataToken(slot.name, channel, k + 1, n)});
    return filename;
}

/// The LiDAR sweep of sample k (`before` sweeps before its keyframe; 0: the keyframe's own) as
/// .pcd.bin bytes; `sweep` keeps which object each return hit.
std::string CastSweep(const SceneSlot& slot, const SensorCapture& capture, const Snapshot& snapshot,
                      int k, int before, const SynthOptions& options, LidarSweep* sweep,
                      SampleOut* out) {
    const Stopwatch watch;
    // The keyframes draw the random streams they draw without sweeps (what they see shifts with
    // the scene's earlier start).
    const uint64_t seed =
        before == 0
            ? SeededRng::Derive(options.seed, uint64_t(slot.t0), uint64_t(k))
            : SeededRng::Derive(SeededRng::Derive(options.seed, uint64_t(slot.t0), uint64_t(k)),
                                0x5EEB, uint64_t(before));
    *sweep = CastLidar(slot.scene, snapshot, capture.T_road_sensor, options.lidar, seed);
    std::string bytes = PointFileBytes(*sweep);
    out->lidar_s += watch.Seconds();
    out->points += sweep->points.cols();
    return bytes;
}

/// Renders one camera (adding to each object's pixel counts) and returns the PNG bytes, or
/// nothing when images are not written.
std::optional<std::string> RenderCamera(const SceneSlot& slot, const Rig& rig,
                                        const SensorCapture& capture, const Snapshot& snapshot,
                                        const SynthOptions& options, Renderer* renderer,
                                        std::vector<ObjectPixels>* pixels, SampleOut* out) {
    const Stopwatch render_watch;
    CameraModel camera;
    camera.K = rig.K[capture.channel - 1];
    camera.T_road_cam = capture.T_road_sensor;
    renderer->Render(slot.scene, snapshot, camera, pixels);
    out->render_s += render_watch.Seconds();
    if (!options.write_images) return std::nullopt;
    const Stopwatch encode_watch;
    std::string bytes =
        EncodePalettePng(renderer->image(), renderer->width(), renderer->height(), Palette());
    out->encode_s += encode_watch.Seconds();
    return bytes;
}

void WriteSampleFile(const fs::path& path, const std::string& bytes, SampleOut* out) {
    const Stopwatch watch;
    WriteFileAtomic(path.string(), bytes);
    out->write_s += watch.Seconds();
    out->bytes += int64_t(bytes.size());
}

/// Every object within range of the LiDAR at the sample's time, its returns and its visible share.
std::vector<AnnotationOut> Annotate(const SceneSlot& slot, const Rig& rig, int64_t timestamp,
                                    const LidarSweep& sweep,
                                    const std::vector<ObjectPixels>& pixels,
                                    const SynthOptions& options) {
    const Scene& scene = slot.scene;
    std::vector<int> returns(scene.objects.size(), 0);
    for (const int32_t owner : sweep.owner) {
        if (owner >= 0) ++returns[size_t(owner)];
    }
    const double t = slot.SceneTime(timestamp);
    const Eigen::Vector3d lidar = (scene.EgoPose(t) * rig.T_ego_sensor[0]).translation();
    std::vector<AnnotationOut> annotations;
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
        annotations.push_back(a);
    }
    return annotations;
}

/// Sample k of a scene: the LiDAR and the six cameras at their own times, their files and
/// records, and the annotations at the LiDAR time.
SampleOut MakeSample(const SceneSlot& slot, const Rig& rig, int k, const fs::path& root,
                     const SynthOptions& options, Renderer* renderer) {
    SampleOut out;
    const int64_t timestamp = slot.t0 + int64_t(k) * kSampleInterval;
    std::vector<ObjectPixels> pixels(slot.scene.objects.size());
    LidarSweep sweep;
    for (size_t c = 0; c < rig.channels.size(); ++c) {
        const SensorCapture capture = CaptureAt(slot, rig, c, timestamp);
        const std::string filename = AddCaptureRecords(slot, rig, capture, k, 0, options, &out);
        const Snapshot snapshot = SceneAt(slot.scene, capture.t);
        std::optional<std::string> bytes;
        if (c == 0) {
            bytes = CastSweep(slot, capture, snapshot, k, 0, options, &sweep, &out);
        } else {
            bytes = RenderCamera(slot, rig, capture, snapshot, options, renderer, &pixels, &out);
        }
        if (bytes) WriteSampleFile(root / filename, *bytes, &out);
    }
    out.annotations = Annotate(slot, rig, timestamp, sweep, pixels, options);
    // The LiDAR's sweeps before the keyframe, oldest first (nuScenes annotates none of them).
    for (int before = options.sweeps_per_sample; before >= 1; --before) {
        const SensorCapture capture =
            CaptureAt(slot, rig, 0, timestamp - int64_t(before) * kSweepInterval);
        const std::string filename =
            AddCaptureRecords(slot, rig, capture, k, before, options, &out);
        LidarSweep earlier;
        const std::string bytes = CastSweep(slot, capture, SceneAt(slot.scene, capture.t), k,
                                            before, options, &earlier, &out);
        WriteSampleFile(root / filename, bytes, &out);
    }
    return out;
}

/// Renderers for the workers: one image buffer set each, reused across samples (a render's
/// output does not depend on what the renderer drew before).
class RendererPool {
  public:
    std::unique_ptr<Renderer> Take() {
        const std::lock_guard<std::mutex> lock(mutex_);
        if (free_.empty()) {
            return std::make_unique<Renderer>(kNuScenesImageWidth, kNuScenesImageHeight);
        }
        std::unique_ptr<Renderer> renderer = std::move(free_.back());
        free_.pop_back();
        return renderer;
    }
    void Give(std::unique_ptr<Renderer> renderer) {
        const std::lock_guard<std::mutex> lock(mutex_);
        free_.push_back(std::move(renderer));
    }

  private:
    std::mutex mutex_;
    std::vector<std::unique_ptr<Renderer>> free_;
};

/// The scenes (cheap to generate), each from its own random stream.
std::vector<SceneSlot> MakeSceneSlots(const SynthOptions& options) {
    std::vector<SceneSlot> slots(size_t(options.num_scenes));
    SceneConfig scene_config = options.scene;
    const double lead = 1e-6 * double(options.sweeps_per_sample * kSweepInterval);
    scene_config.duration = 0.5 * (options.samples_per_scene - 1) + 0.1 + lead;
    for (int s = 0; s < options.num_scenes; ++s) {
        SceneSlot& slot = slots[size_t(s)];
        SeededRng rng(SeededRng::Derive(options.seed, 0x5CE7E, uint64_t(s)));
        slot.scene = GenerateScene(rng.Next(), scene_config);
        slot.name = SynthSceneName(s);
        slot.logfile = "synth-" + std::to_string(options.seed) + "-" + slot.name.substr(6);
        slot.yaw = rng.Uniform(-kPi, kPi);
        // One draw per statement (argument order is unspecified); GCC's order of old.
        const double y = rng.Uniform(300.0, 2500.0), x = rng.Uniform(300.0, 2500.0);
        slot.T_global_road = MakeTransform(Eigen::Vector3d(x, y, 0.0), QuaternionFromYaw(slot.yaw));
        slot.t0 = 1533110400000000 + int64_t(s) * 600000000;  // 10 min apart
        slot.lead = lead;
    }
    return slots;
}

/// Every sample of every scene (index s * samples_per_scene + k), on options.threads workers.
/// Each sample has its own random stream, so the result does not depend on the thread count.
std::vector<SampleOut> MakeSamples(const std::vector<SceneSlot>& slots, const Rig& rig,
                                   const fs::path& root, const SynthOptions& options) {
    const int n = options.samples_per_scene;
    std::vector<SampleOut> samples(slots.size() * size_t(n));
    RendererPool renderers;
    ParallelFor(samples.size(), options.threads, [&](size_t i) {
        std::unique_ptr<Renderer> renderer = renderers.Take();
        samples[i] = MakeSample(slots[i / size_t(n)], rig, int(i % size_t(n)), root, options,
                                renderer.get());
        renderers.Give(std::move(renderer));
    });
    return samples;
}

void AddSensors(const Rig& rig, NuScenesTables* tables) {
    for (const std::string& channel : rig.channels) {
        tables->sensor.push_back({NuScenesToken("sensor/" + channel), channel,
                                  channel == "LIDAR_TOP" ? "lidar" : "camera"});
    }
}

/// The scene's log and its calibration (one per log, as in nuScenes).
void AddLogAndCalibration(const SceneSlot& slot, const Rig& rig, NuScenesTables* tables) {
    tables->log.push_back(
        {NuScenesToken("log/" + slot.logfile), slot.logfile, "synth", "2018-08-01", "synth-city"});
    for (size_t c = 0; c < rig.channels.size(); ++c) {
        const Transform& T = rig.T_ego_sensor[c];
        NuScenesCalibratedSensorRecord record;
        record.token = NuScenesToken("calibrated_sensor/" + slot.logfile + "/" + rig.channels[c]);
        record.sensor_token = NuScenesToken("sensor/" + rig.channels[c]);
        record.translation = T.translation();
        record.rotation = Wxyz(T.linear());
        if (c > 0) record.camera_intrinsic = rig.K[c - 1];
        tables->calibrated_sensor.push_back(std::move(record));
    }
}

/// Per object of the scene, the samples that annotate it, for the prev/next chains and the
/// instances.
std::vector<std::vector<int>> AnnotatedSamples(const SceneSlot& slot,
                                               const SampleOut* scene_samples, int n) {
    std::vector<std::vector<int>> seen(slot.scene.objects.size());
    for (int k = 0; k < n; ++k) {
        for (const AnnotationOut& a : scene_samples[k].annotations) seen[a.object].push_back(k);
    }
    return seen;
}

NuScenesAnnotationRecord AnnotationRecord(const SceneSlot& slot, const AnnotationOut& a, int k,
                                          int n, const std::vector<int>& chain) {
    const size_t at = size_t(std::find(chain.begin(), chain.end(), k) - chain.begin());
    NuScenesAnnotationRecord record;
    record.token = AnnotationToken(slot.name, a.object, k);
    record.sample_token = SampleToken(slot.name, k, n);
    record.instance_token = InstanceToken(slot.name, a.object);
    record.visibility_token = std::to_string(a.visibility);
    const std::string& attribute = slot.scene.objects[a.object].attribute;
    if (!attribute.empty()) record.attribute_tokens = {NuScenesAttributeToken(attribute)};
    record.translation = RoundMm(a.box.center);
    record.size = {RoundMm(a.box.w), RoundMm(a.box.l), RoundMm(a.box.h)};
    record.rotation = NuScenesWxyz(QuaternionFromYaw(a.box.yaw));
    if (at > 0) record.prev = AnnotationToken(slot.name, a.object, chain[at - 1]);
    if (at + 1 < chain.size()) record.next = AnnotationToken(slot.name, a.object, chain[at + 1]);
    record.num_lidar_pts = a.points;
    record.num_radar_pts = 0;
    return record;
}

void AddToSummary(const SampleOut& out, SynthSummary* summary) {
    summary->points += out.points;
    summary->bytes += out.bytes;
    summary->lidar_s += out.lidar_s;
    summary->render_s += out.render_s;
    summary->encode_s += out.encode_s;
    summary->write_s += out.write_s;
    summary->annotations += int(out.annotations.size());
}

/// Sample k's records: the sample, its sensor data and ego poses, its annotations.
void AddSampleRecords(const SceneSlot& slot, int k, int n, SampleOut* out,
                      const std::vector<std::vector<int>>& seen, NuScenesTables* tables) {
    tables->sample.push_back({SampleToken(slot.name, k, n), slot.t0 + int64_t(k) * kSampleInterval,
                              SampleToken(slot.name, k - 1, n), SampleToken(slot.name, k + 1, n),
                              NuScenesToken("scene/" + slot.name)});
    for (NuScenesSampleDataRecord& record : out->sample_data) {
        tables->sample_data.push_back(std::move(record));
    }
    for (NuScenesEgoPoseRecord& record : out->ego_pose) {
        tables->ego_pose.push_back(std::move(record));
    }
    for (const AnnotationOut& a : out->annotations) {
        tables->sample_annotation.push_back(AnnotationRecord(slot, a, k, n, seen[a.object]));
    }
}

void AddInstances(const SceneSlot& slot, const std::vector<std::vector<int>>& seen,
                  NuScenesTables* tables) {
    for (size_t o = 0; o < seen.size(); ++o) {
        if (seen[o].empty()) continue;
        tables->instance.push_back(
            {InstanceToken(slot.name, o), NuScenesCategoryToken(slot.scene.objects[o].category),
             int(seen[o].size()), AnnotationToken(slot.name, o, seen[o].front()),
             AnnotationToken(slot.name, o, seen[o].back())});
    }
}

void AddScene(const SceneSlot& slot, int n, NuScenesTables* tables) {
    tables->scene.push_back({NuScenesToken("scene/" + slot.name),
                             NuScenesToken("log/" + slot.logfile), n, SampleToken(slot.name, 0, n),
                             SampleToken(slot.name, n - 1, n), slot.name,
                             "Simulated: " + slot.scene.description});
}

/// splits.json: the first train_scenes scenes are "train" (-1: 70 %, at least one on each side
/// when there are two or more), the rest "val".
std::vector<std::pair<std::string, std::vector<std::string>>> Splits(
    const std::vector<SceneSlot>& slots, const SynthOptions& options) {
    int train = options.train_scenes;
    if (train < 0) {
        train = options.num_scenes < 2 ? options.num_scenes
                                       : std::clamp(int(std::lround(0.7 * options.num_scenes)), 1,
                                                    options.num_scenes - 1);
    }
    std::vector<std::string> train_names, val_names;
    for (int s = 0; s < options.num_scenes; ++s) {
        (s < train ? train_names : val_names).push_back(slots[size_t(s)].name);
    }
    return {{"train", train_names}, {"val", val_names}};
}

/// The tables, in scene and sample order; also sums the samples into `summary`.
NuScenesTables MakeTables(const std::vector<SceneSlot>& slots, const Rig& rig,
                          std::vector<SampleOut>* samples, const SynthOptions& options,
                          SynthSummary* summary) {
    NuScenesTables tables;
    AddSensors(rig, &tables);
    const int n = options.samples_per_scene;
    std::vector<std::string> log_tokens;
    for (size_t s = 0; s < slots.size(); ++s) {
        const SceneSlot& slot = slots[s];
        SampleOut* scene_samples = samples->data() + s * size_t(n);
        log_tokens.push_back(NuScenesToken("log/" + slot.logfile));
        AddLogAndCalibration(slot, rig, &tables);
        const std::vector<std::vector<int>> seen = AnnotatedSamples(slot, scene_samples, n);
        for (int k = 0; k < n; ++k) {
            AddSampleRecords(slot, k, n, &scene_samples[k], seen, &tables);
            AddToSummary(scene_samples[k], summary);
        }
        AddInstances(slot, seen, &tables);
        AddScene(slot, n, &tables);
    }
    tables.map.push_back({NuScenesToken("map/synth"), log_tokens, "semantic_prior", ""});
    tables.splits = Splits(slots, options);
    return tables;
}

}  // namespace

std::string SynthSceneName(int index) {
    char name[32];
    std::snprintf(name, sizeof(name), "synth-%04d", index);
    return name;
}

SynthSummary WriteSyntheticNuScenes(const std::string& dataroot, const SynthOptions& options) {
    Validate(options);
    const Rig rig = MakeRig();
    SynthSummary summary;

    const Stopwatch scene_watch;
    const std::vector<SceneSlot> slots = MakeSceneSlots(options);
    summary.scene_s = scene_watch.Seconds();

    StagedFolder staged(dataroot);  // the dataset appears whole or not at all
    std::vector<SampleOut> samples = MakeSamples(slots, rig, fs::path(staged.path()), options);
    const NuScenesTables tables = MakeTables(slots, rig, &samples, options, &summary);
    summary.scenes = options.num_scenes;
    summary.samples = int(samples.size());
    summary.instances = int(tables.instance.size());

    const Stopwatch write_watch;
    WriteNuScenesTables(staged.path(), options.version, tables);
    staged.Commit();
    summary.write_s += write_watch.Seconds();
    return summary;
}

}  // namespace frustum3d::synth
