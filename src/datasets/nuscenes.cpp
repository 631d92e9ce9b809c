// NuScenesDataset: scene selection (explicit names, official or splits.json splits) and frames
// assembled from the parsed tables (nuscenes_tables.cpp).

#include "frustum3d/datasets/nuscenes.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

#include "frustum3d/core/base/text.hpp"
#include "frustum3d/core/geometry/transform.hpp"
#include "frustum3d/io/errors.hpp"
#include "frustum3d/io/files.hpp"
#include "frustum3d/io/point_cloud.hpp"
#include "nuscenes_tables.hpp"

namespace frustum3d {
namespace {

namespace fs = std::filesystem;
using nuscenes_internal::kNone;
using nuscenes_internal::kSweepBit;

/// Folders of DATAROOT that look like version folders (they hold a scene.json).
std::vector<std::string> VersionsIn(const fs::path& dataroot) {
    std::vector<std::string> versions;
    std::error_code ec;
    for (fs::directory_iterator it(dataroot, ec), end; !ec && it != end; it.increment(ec)) {
        if (it->is_directory(ec) && fs::exists(it->path() / "scene.json", ec)) {
            versions.push_back(it->path().filename().string());
        }
    }
    std::sort(versions.begin(), versions.end());
    return versions;
}

/// splits.json in the devkit's format, {"name": ["scene-a", ...], ...}; empty when absent.
std::map<std::string, std::vector<std::string>> ReadSplitsFile(const fs::path& path) {
    std::map<std::string, std::vector<std::string>> splits;
    std::error_code ec;
    if (!fs::exists(path, ec)) return splits;
    const std::string text = ReadFile(path.string(), kMaxSplitsBytes, "kMaxSplitsBytes");
    nlohmann::json json;
    try {
        json = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
        throw DatasetError(path.string(), std::string("malformed JSON: ") + e.what());
    }
    if (!json.is_object()) {
        throw DatasetError(path.string(), "expected an object {\"split\": [scene names]}");
    }
    for (const auto& [name, scenes] : json.items()) {
        if (!scenes.is_array()) {
            throw DatasetError(path.string(), "split '" + name + "' is not a list of scene names");
        }
        auto& list = splits[name];
        for (const auto& scene : scenes) {
            if (!scene.is_string()) {
                throw DatasetError(path.string(),
                                   "split '" + name + "' holds a value that is not a scene name");
            }
            list.push_back(scene.get<std::string>());
        }
    }
    return splits;
}

/// The devkit's NuScenes.box_velocity: centre difference over time difference between the
/// previous and the next annotation of the instance (or the current one where a neighbour is
/// missing); NaN without neighbours or when they are more than 1.5 s apart (3 s for the centred
/// difference). Times are taken as the devkit takes them, 1e-6 * timestamp, so the numbers agree.
Eigen::Vector2d BoxVelocity(const NuScenesDataset::Tables& t, uint32_t annotation) {
    constexpr double kMaxTimeDiff = 1.5;  // [s], the devkit's default
    const auto& current = t.annotations[annotation];
    const bool has_prev = current.prev != kNone;
    const bool has_next = current.next != kNone;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (!has_prev && !has_next) return {nan, nan};
    const auto& first = has_prev ? t.annotations[current.prev] : current;
    const auto& last = has_next ? t.annotations[current.next] : current;
    const double time_diff = 1e-6 * double(t.samples[last.sample].timestamp) -
                             1e-6 * double(t.samples[first.sample].timestamp);
    const double max_time_diff = has_prev && has_next ? 2.0 * kMaxTimeDiff : kMaxTimeDiff;
    if (time_diff > max_time_diff) return {nan, nan};
    return {(last.translation[0] - first.translation[0]) / time_diff,
            (last.translation[1] - first.translation[1]) / time_diff};
}

}  // namespace

NuScenesDataset::NuScenesDataset(std::string dataroot, const DatasetOptions& options)
    : dataroot_(std::move(dataroot)),
      version_(options.version),
      filter_(options.filter),
      past_scans_(options.past_scans) {
    if (past_scans_.max_scans < 0 || !(past_scans_.max_age > 0.0) ||
        !std::isfinite(past_scans_.max_age)) {
        throw std::invalid_argument(
            "DatasetOptions.past_scans: max_scans must be >= 0 and max_age a positive number of "
            "seconds");
    }
    std::error_code ec;
    if (!fs::is_directory(dataroot_, ec)) {
        throw DatasetError(dataroot_, "nuScenes dataroot is not a directory");
    }
    if (version_.empty() || version_.find('/') != std::string::npos) {
        throw DatasetError(dataroot_, "invalid nuScenes version '" + version_ + "'");
    }
    const fs::path version_dir = fs::path(dataroot_) / version_;
    if (!fs::is_directory(version_dir, ec)) {
        const auto versions = VersionsIn(dataroot_);
        throw DatasetError(version_dir.string(),
                           "nuScenes version folder not found (versions here: " +
                               (versions.empty() ? std::string("none") : Join(versions)) + ")");
    }
    tables_ = nuscenes_internal::ReadTables(version_dir.string(), past_scans_.max_scans > 0);
    const Tables& t = *tables_;
    implausible_ = nuscenes_internal::CheckPlausibility(t, options.plausibility, &skipped_);

    std::unordered_map<std::string_view, uint32_t> scene_by_name;
    for (uint32_t i = 0; i < t.scenes.size(); ++i) scene_by_name.emplace(t.scenes[i].name, i);
    const std::string scene_path = (version_dir / "scene.json").string();
    const fs::path splits_path = version_dir / "splits.json";
    const auto custom = ReadSplitsFile(splits_path);
    for (const auto& [name, scenes] : custom) custom_splits_.push_back(name);

    std::vector<uint32_t> selected;
    if (!options.scenes.empty()) {
        std::unordered_set<uint32_t> seen;
        for (const auto& name : options.scenes) {
            const auto it = scene_by_name.find(name);
            if (it == scene_by_name.end()) {
                throw DatasetError(scene_path, "unknown scene '" + name + "' in " + version_ +
                                                   " (scenes: " + Join(AllSceneNames(), ", ", 8) +
                                                   ")");
            }
            if (seen.insert(it->second).second) selected.push_back(it->second);
        }
    } else if (!options.split.empty()) {
        split_ = options.split;
        if (const auto it = custom.find(split_); it != custom.end()) {
            for (const auto& name : it->second) {
                const auto scene = scene_by_name.find(name);
                if (scene == scene_by_name.end()) {
                    throw DatasetError(splits_path.string(), "split '" + split_ +
                                                                 "' names scene '" + name +
                                                                 "', which is not in scene.json");
                }
                selected.push_back(scene->second);
            }
        } else if (const auto official = NuScenesOfficialSplit(split_); !official.empty()) {
            // Versions hold subsets of the 1000 scenes: keep the split's scenes that are here.
            for (const auto& name : official) {
                if (const auto scene = scene_by_name.find(name); scene != scene_by_name.end()) {
                    selected.push_back(scene->second);
                }
            }
            if (selected.empty()) {
                throw DatasetError(version_dir.string(),
                                   "none of the " + std::to_string(official.size()) +
                                       " scenes of split '" + split_ + "' is in " + version_);
            }
        } else {
            throw DatasetError(version_dir.string(),
                               "unknown split '" + split_ +
                                   "' (available splits: " + Join(AvailableSplits()) + ")");
        }
        std::sort(selected.begin(), selected.end());
        selected.erase(std::unique(selected.begin(), selected.end()), selected.end());
    } else {
        selected.resize(t.scenes.size());
        for (uint32_t i = 0; i < selected.size(); ++i) selected[i] = i;
    }
    if (options.scenes.empty()) {
        std::sort(selected.begin(), selected.end(),
                  [&](uint32_t a, uint32_t b) { return t.scenes[a].name < t.scenes[b].name; });
    }

    frame_of_sample_.assign(t.samples.size(), -1);
    for (const uint32_t scene : selected) {
        scene_names_.push_back(t.scenes[scene].name);
        const std::vector<uint32_t>& samples = t.scene_samples[scene];  // in time order
        const auto [begin, end] = TimePartRange(samples.size(), options.time);
        for (size_t k = begin; k < end; ++k) {
            const uint32_t sample = samples[k];
            frame_of_sample_[sample] = int32_t(frame_samples_.size());
            frame_samples_.push_back(sample);
            sample_tokens_.push_back(t.sample_tokens.Get(sample));
        }
    }
}

NuScenesDataset::~NuScenesDataset() = default;

Frame NuScenesDataset::LoadFrame(size_t index, bool with_points) const {
    if (index >= frame_samples_.size()) {
        throw std::out_of_range("NuScenesDataset::LoadFrame: index " + std::to_string(index) +
                                " >= " + std::to_string(frame_samples_.size()) + " frames");
    }
    return BuildFrame(frame_samples_[index], with_points);
}

std::optional<size_t> NuScenesDataset::FrameIndex(const std::string& sample_token) const {
    const uint32_t sample = tables_->sample_tokens.Find(sample_token);
    if (sample == kNone || frame_of_sample_[sample] < 0) return std::nullopt;
    return size_t(frame_of_sample_[sample]);
}

Frame NuScenesDataset::LoadSample(const std::string& sample_token, bool with_points) const {
    const uint32_t sample = tables_->sample_tokens.Find(sample_token);
    if (sample == kNone) {
        throw DatasetError((fs::path(tables_->version_dir) / "sample.json").string(),
                           "unknown sample token '" + sample_token + "'");
    }
    return BuildFrame(sample, with_points);
}

std::vector<std::string> NuScenesDataset::AllSceneNames() const {
    std::vector<std::string> names;
    names.reserve(tables_->scenes.size());
    for (const auto& scene : tables_->scenes) names.push_back(scene.name);
    return names;
}

std::vector<std::string> NuScenesDataset::AvailableSplits() const {
    auto names = NuScenesSplitNames();
    names.insert(names.end(), custom_splits_.begin(), custom_splits_.end());
    return names;
}

const NuScenesTableCounts& NuScenesDataset::Counts() const { return tables_->counts; }

Frame NuScenesDataset::BuildFrame(uint32_t sample, bool with_points) const {
    const Tables& t = *tables_;
    const auto& record = t.samples[sample];
    Frame frame;
    frame.dataset = "nuscenes";
    frame.scene = t.scenes[record.scene].name;
    frame.token = t.sample_tokens.Get(sample);
    frame.timestamp = record.timestamp;

    const uint32_t lidar_index = record.keyframes[0];
    const auto& lidar = t.keyframes[lidar_index];
    frame.lidar_path = (fs::path(dataroot_) / lidar.filename).string();
    frame.lidar_token = t.keyframe_tokens.Get(lidar_index);
    frame.T_global_ego = t.ego_poses[lidar.ego_pose];
    frame.T_global_lidar =
        frame.T_global_ego * t.calibrated_sensors[lidar.calibrated_sensor].T_ego_sensor;

    // Cameras compose through their own ego pose: lidar -> ego(t_lidar) -> global -> ego(t_cam)
    // -> camera, as the devkit does; the car moves ~0.3 m between the two timestamps.
    for (size_t slot = 1; slot < record.keyframes.size(); ++slot) {
        const uint32_t index = record.keyframes[slot];
        if (index == kNone) continue;
        const auto& data = t.keyframes[index];
        const auto& calib = t.calibrated_sensors[data.calibrated_sensor];
        CameraView view;
        view.name = std::string(kNuScenesCameras[slot - 1]);
        view.camera.K = calib.K;
        view.camera.T_cam_lidar = calib.T_ego_sensor.inverse(Eigen::Isometry) *
                                  t.ego_poses[data.ego_pose].inverse(Eigen::Isometry) *
                                  frame.T_global_lidar;
        view.camera.width = data.width;
        view.camera.height = data.height;
        view.image_path = (fs::path(dataroot_) / data.filename).string();
        view.token = t.keyframe_tokens.Get(index);
        view.timestamp = data.timestamp;
        frame.cameras.push_back(std::move(view));
    }

    const Transform T_lidar_global = frame.T_global_lidar.inverse(Eigen::Isometry);
    const Eigen::Matrix3d R_lidar_global = T_lidar_global.linear();
    for (uint32_t k = t.annotation_offsets[sample]; k < t.annotation_offsets[sample + 1]; ++k) {
        const uint32_t a = t.annotation_order[k];
        if (implausible_[a] != 0) continue;  // skipped and noted when the dataset was opened
        const auto& rec = t.annotations[a];
        Annotation ann;
        ann.token = t.annotation_tokens.Get(a);
        ann.instance_token = t.instance_tokens.Get(rec.instance);
        const auto& category = t.categories[t.instance_categories[rec.instance]];
        ann.category = category.name;
        ann.detection_class = category.detection_class;
        ann.box_global.center = {rec.translation[0], rec.translation[1], rec.translation[2]};
        ann.box_global.w = rec.size[0];
        ann.box_global.l = rec.size[1];
        ann.box_global.h = rec.size[2];
        ann.box_global.yaw = rec.yaw;
        ann.box = ann.box_global;
        ann.box.center = T_lidar_global * ann.box_global.center;
        ann.box.yaw = TransformYaw(R_lidar_global, rec.yaw);
        ann.velocity_global = BoxVelocity(t, a);
        ann.num_lidar_pts = rec.num_lidar_pts;
        ann.num_radar_pts = rec.num_radar_pts;
        ann.visibility = rec.visibility;
        for (uint32_t i = 0; i < rec.attribute_count; ++i) {
            ann.attributes.push_back(t.attribute_names[t.attribute_pool[rec.attribute_begin + i]]);
        }
        if (PassesFilter(ann, filter_)) frame.annotations.push_back(std::move(ann));
    }

    AddPastScans(lidar, with_points, &frame);
    if (with_points) ReadFloatPointFile(frame.lidar_path, 5, &frame.points, &frame.intensity);
    return frame;
}

void NuScenesDataset::AddPastScans(const nuscenes_internal::KeyframeRecord& lidar, bool with_points,
                                   Frame* frame) const {
    const Tables& t = *tables_;
    // Ages count from the sample's timestamp, which nuScenes defines as its LIDAR_TOP keyframe's.
    const int64_t oldest = frame->timestamp - std::llround(1e6 * past_scans_.max_age);
    int64_t newer = frame->timestamp;
    for (uint32_t ref = lidar.prev_scan;
         ref != kNone && int(frame->past_scans.size()) < past_scans_.max_scans;) {
        const bool sweep = (ref & kSweepBit) != 0;
        const auto& record = sweep ? t.sweeps[ref & ~kSweepBit] : t.keyframes[ref];
        // A chain that does not go back in time (a damaged table) ends here.
        if (record.timestamp >= newer || record.timestamp < oldest) break;
        PastScan scan;
        scan.lidar_path = (fs::path(dataroot_) / record.filename).string();
        // nuScenes' keyframe-only archives ship no sweep files: the chain ends where they are
        // absent (a file that is there but damaged is an error, as the keyframe's is).
        std::error_code ec;
        if (with_points && !fs::exists(scan.lidar_path, ec)) break;
        scan.token = sweep ? t.sweep_tokens.Get(ref & ~kSweepBit) : t.keyframe_tokens.Get(ref);
        scan.timestamp = record.timestamp;
        scan.T_global_lidar = t.ego_poses[record.ego_pose] *
                              t.calibrated_sensors[record.calibrated_sensor].T_ego_sensor;
        if (with_points) {
            std::vector<float> intensity;
            ReadFloatPointFile(scan.lidar_path, 5, &scan.points, &intensity);
        }
        frame->past_scans.push_back(std::move(scan));
        newer = record.timestamp;
        ref = record.prev_scan;
    }
}

}  // namespace frustum3d
