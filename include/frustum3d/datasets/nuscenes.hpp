#pragma once
// nuScenes v1.0 schema: the tables of one version folder (DATAROOT/VERSION/*.json), the official
// scene splits and one Frame per keyframe sample.
//
// Works for any dataset in the schema (v1.0-mini, v1.0-trainval, v1.0-test and conversions such as
// v1.0-pandaset). Only keyframe sample_data of LIDAR_TOP and the six cameras are kept in memory
// (and the LIDAR_TOP sweeps when DatasetOptions::past_scans asks for them); other sweeps and
// sensors are parsed, checked against calibrated_sensor and sample, and dropped.

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "frustum3d/datasets/dataset.hpp"

namespace frustum3d {

namespace nuscenes_internal {
struct KeyframeRecord;
}  // namespace nuscenes_internal

/// The six camera channels, in the order a Frame lists them (those a sample has).
inline constexpr std::array<std::string_view, 6> kNuScenesCameras = {
    "CAM_FRONT", "CAM_FRONT_RIGHT", "CAM_BACK_RIGHT",
    "CAM_BACK",  "CAM_BACK_LEFT",   "CAM_FRONT_LEFT"};

/// The scene names of an official split of nuscenes-devkit (utils/splits.py): "train" (700),
/// "val" (150), "test" (150), "mini_train" (8), "mini_val" (2), and "mini" (mini_train + mini_val,
/// the ten scenes of v1.0-mini). Returns an empty vector for any other name (no throw).
std::vector<std::string> NuScenesOfficialSplit(const std::string& name);

/// The names NuScenesOfficialSplit knows.
std::vector<std::string> NuScenesSplitNames();

/// Number of records read from each table. sample_data and ego_pose count every record (sweeps
/// included); keyframe_sample_data counts the LIDAR_TOP and camera keyframes kept.
struct NuScenesTableCounts {
    size_t scene = 0;
    size_t sample = 0;
    size_t sample_data = 0;
    size_t keyframe_sample_data = 0;
    size_t ego_pose = 0;
    size_t calibrated_sensor = 0;
    size_t sensor = 0;
    size_t sample_annotation = 0;
    size_t instance = 0;
    size_t category = 0;
    size_t attribute = 0;
    size_t visibility = 0;
    size_t log = 0;
};

/// The largest table file read [bytes]: 2 GiB. v1.0-trainval's largest, sample_data.json (2.6 M
/// records), is about 1.2 GiB. A table is mapped, not copied; simdjson's index of it takes up to
/// 4 bytes per byte of JSON (reserved, only what the records use becomes resident) and the kept
/// records about 100 bytes each (a sample_annotation.json of 10^6 records, 416 MiB: 867 MiB peak
/// RSS measured, the mapped file included).
inline constexpr size_t kMaxNuScenesTableBytes = size_t(2) << 30;

/// The largest splits.json read [bytes]: 64 MiB (the official splits of every scene take 20 KiB).
inline constexpr size_t kMaxSplitsBytes = size_t(64) << 20;

/// A nuScenes-schema dataset at DATAROOT with version folder `options.version`.
///
/// Scene selection: `options.scenes` (explicit names, kept in the given order) overrides
/// `options.split`, which is an official split (NuScenesOfficialSplit, restricted to the scenes the
/// version has) or a key of DATAROOT/VERSION/splits.json ({"name": ["scene-a", ...]}; a key there
/// takes precedence over an official name). An empty split selects every scene. Split selections
/// are ordered by scene name. Frames are the keyframe samples of the selected scenes, by scene and
/// then timestamp.
///
/// Every table is parsed and cross-checked in the constructor: a missing version folder or table,
/// a table larger than kMaxNuScenesTableBytes, malformed JSON, a dangling token, a sample without a
/// LIDAR_TOP keyframe, a camera without intrinsics, an unknown split or scene throw DatasetError
/// naming the file. So do impossible values (DatasetOptions::plausibility): a principal point far
/// outside its image, two samples of a scene at the same time, an ego pose that jumps; an
/// impossible box (too large, too far) is skipped and noted in Skipped(). A missing or truncated
/// point cloud is reported by LoadFrame. After construction
/// the object is immutable, so LoadFrame may be called from several threads.
class NuScenesDataset : public Dataset {
  public:
    NuScenesDataset(std::string dataroot, const DatasetOptions& options);
    ~NuScenesDataset() override;
    NuScenesDataset(const NuScenesDataset&) = delete;
    NuScenesDataset& operator=(const NuScenesDataset&) = delete;

    std::string Name() const override { return "nuscenes"; }
    std::vector<std::string> SceneNames() const override { return scene_names_; }
    size_t NumFrames() const override { return sample_tokens_.size(); }
    Frame LoadFrame(size_t index, bool with_points = true) const override;

    /// The version folder name ("v1.0-mini", ...).
    const std::string& version() const { return version_; }
    /// The annotation filter frames are built with.
    const AnnotationFilter& filter() const { return filter_; }
    /// The split used for the selection; empty for explicit scenes or all scenes.
    const std::string& split() const { return split_; }
    /// The sample tokens of the selected frames, in frame order.
    const std::vector<std::string>& SampleTokens() const { return sample_tokens_; }
    /// Index of the selected frame with this sample token, or nullopt when the token is not a
    /// sample of the selected scenes.
    std::optional<size_t> FrameIndex(const std::string& sample_token) const;
    /// The frame of any sample of the version, selected or not. Throws DatasetError for a token
    /// that is not in sample.json.
    Frame LoadSample(const std::string& sample_token, bool with_points = true) const;
    /// Every scene of the version, in scene.json order.
    std::vector<std::string> AllSceneNames() const;
    /// The splits `options.split` accepts here: the official names, then the keys of splits.json.
    std::vector<std::string> AvailableSplits() const;
    /// Records per table.
    const NuScenesTableCounts& Counts() const;
    /// The annotations of the version (every scene, selected or not) skipped for impossible
    /// values; complete once the dataset is open.
    const SkipLog& Skipped() const override { return skipped_; }

    struct Tables;  ///< parsed tables (defined in the implementation)

  private:
    Frame BuildFrame(uint32_t sample, bool with_points) const;
    void AddPastScans(const nuscenes_internal::KeyframeRecord& lidar, bool with_points,
                      Frame* frame) const;

    std::string dataroot_;
    std::string version_;
    std::string split_;
    AnnotationFilter filter_;
    PastScanOptions past_scans_;
    std::unique_ptr<const Tables> tables_;
    std::vector<std::string> scene_names_;    ///< selected scenes
    std::vector<uint32_t> frame_samples_;     ///< sample index per frame
    std::vector<std::string> sample_tokens_;  ///< sample token per frame
    std::vector<int32_t> frame_of_sample_;    ///< frame index per sample, -1 when not selected
    std::vector<std::string> custom_splits_;  ///< keys of splits.json
    std::vector<uint8_t> implausible_;        ///< per annotation: 1 = skipped (plausibility)
    SkipLog skipped_;
};

}  // namespace frustum3d
