// The nuScenes tables against PlausibilityLimits: the calibration and the ego motion (errors)
// and the annotations (skipped, counted and named).

#include <filesystem>

#include "frustum3d/datasets/plausibility.hpp"
#include "frustum3d/io/errors.hpp"
#include "nuscenes_tables.hpp"

namespace frustum3d::nuscenes_internal {
namespace {

namespace fs = std::filesystem;
using Tables = NuScenesDataset::Tables;

std::string Quoted(const std::string& text) { return "'" + text + "'"; }

std::string TablePath(const Tables& t, const char* table) {
    return (fs::path(t.version_dir) / (std::string(table) + ".json")).string();
}

/// Every camera keyframe's principal point lies within the margin of its image.
void CheckCameras(const Tables& t, const PlausibilityLimits& limits) {
    const std::string path = TablePath(t, "calibrated_sensor");
    for (size_t k = 0; k < t.keyframes.size(); ++k) {
        const KeyframeRecord& data = t.keyframes[k];
        const CalibratedSensorRecord& calib = t.calibrated_sensors[data.calibrated_sensor];
        if (!calib.has_intrinsic || t.sensors[calib.sensor].slot == 0) continue;
        CheckPrincipalPoint(
            calib.K, data.width, data.height, limits, path,
            "calibrated_sensor " + Quoted(t.calibrated_sensor_tokens.Get(data.calibrated_sensor)) +
                " (camera " + t.sensors[calib.sensor].channel + ", image of sample_data " +
                Quoted(t.keyframe_tokens.Get(uint32_t(k))) + ")");
    }
}

/// A scene's samples are at distinct times, and between two of them, and between a sample's
/// LIDAR_TOP and its cameras, the ego moves no faster than the limits allow.
void CheckSceneMotion(const Tables& t, uint32_t scene, const PlausibilityLimits& limits) {
    const std::vector<uint32_t>& samples = t.scene_samples[scene];  // sorted by timestamp
    const std::string& name = t.scenes[scene].name;
    for (size_t i = 0; i < samples.size(); ++i) {
        const SampleRecord& sample = t.samples[samples[i]];
        const KeyframeRecord& lidar = t.keyframes[sample.keyframes[0]];
        const Eigen::Vector3d position = t.ego_poses[lidar.ego_pose].translation();
        for (size_t slot = 1; slot < sample.keyframes.size(); ++slot) {
            if (sample.keyframes[slot] == kNone) continue;
            const KeyframeRecord& camera = t.keyframes[sample.keyframes[slot]];
            if (camera.timestamp == 0 || lidar.timestamp == 0) continue;  // times unknown
            const std::string problem = EgoJumpProblem(position, lidar.timestamp,
                                                       t.ego_poses[camera.ego_pose].translation(),
                                                       camera.timestamp, limits);
            if (problem.empty()) continue;
            throw DatasetError(
                TablePath(t, "ego_pose"),
                "scene " + Quoted(name) + ", sample " + Quoted(t.sample_tokens.Get(samples[i])) +
                    ": from the ego pose of LIDAR_TOP sample_data " +
                    Quoted(t.keyframe_tokens.Get(sample.keyframes[0])) +
                    " to that of camera sample_data " +
                    Quoted(t.keyframe_tokens.Get(sample.keyframes[slot])) + " " + problem);
        }
        if (i == 0) continue;
        const SampleRecord& before = t.samples[samples[i - 1]];
        const std::string where = "scene " + Quoted(name) + ": samples " +
                                  Quoted(t.sample_tokens.Get(samples[i - 1])) + " and " +
                                  Quoted(t.sample_tokens.Get(samples[i]));
        if (before.timestamp == sample.timestamp) {
            throw DatasetError(TablePath(t, "sample"), where + " have the same timestamp " +
                                                           std::to_string(sample.timestamp));
        }
        const KeyframeRecord& previous = t.keyframes[before.keyframes[0]];
        const std::string problem =
            EgoJumpProblem(t.ego_poses[previous.ego_pose].translation(), before.timestamp, position,
                           sample.timestamp, limits);
        if (!problem.empty()) {
            throw DatasetError(TablePath(t, "ego_pose"),
                               where + " (LIDAR_TOP sample_data " +
                                   Quoted(t.keyframe_tokens.Get(before.keyframes[0])) + " then " +
                                   Quoted(t.keyframe_tokens.Get(sample.keyframes[0])) +
                                   "): " + problem);
        }
    }
}

}  // namespace

std::vector<uint8_t> CheckPlausibility(const Tables& t, const PlausibilityLimits& limits,
                                       SkipLog* log) {
    CheckPlausibilityLimits(limits);
    CheckCameras(t, limits);
    for (uint32_t scene = 0; scene < t.scenes.size(); ++scene) CheckSceneMotion(t, scene, limits);

    // Each box in its sample's LiDAR frame, where its range is its centre's distance.
    std::vector<Transform> lidar_from_global(t.samples.size());
    for (size_t s = 0; s < t.samples.size(); ++s) {
        const KeyframeRecord& lidar = t.keyframes[t.samples[s].keyframes[0]];
        lidar_from_global[s] = (t.ego_poses[lidar.ego_pose] *
                                t.calibrated_sensors[lidar.calibrated_sensor].T_ego_sensor)
                                   .inverse(Eigen::Isometry);
    }
    const std::string path = TablePath(t, "sample_annotation");
    std::vector<uint8_t> skip(t.annotations.size(), 0);
    for (uint32_t a = 0; a < t.annotations.size(); ++a) {
        const AnnotationRecord& record = t.annotations[a];
        Box3D box;
        box.center =
            lidar_from_global[record.sample] *
            Eigen::Vector3d(record.translation[0], record.translation[1], record.translation[2]);
        box.w = record.size[0];
        box.l = record.size[1];
        box.h = record.size[2];
        ImplausibleKind kind = ImplausibleKind::kNone;
        const std::string problem = ImplausibleBoxProblem(box, limits, &kind);
        if (problem.empty()) continue;
        skip[a] = 1;
        const std::string name = "sample_annotation " + Quoted(t.annotation_tokens.Get(a)) + " (" +
                                 t.categories[t.instance_categories[record.instance]].name + ")";
        log->Note(path, name, kind, problem);
        ProcessSkipLog().Note(path, name, kind, problem);
    }
    return skip;
}

}  // namespace frustum3d::nuscenes_internal
