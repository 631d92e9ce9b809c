#pragma once
// Internal to the nuScenes loader: the parsed tables, stored compactly enough for v1.0-trainval
// (1.2 M annotations, 2.6 M sample_data). Only what frames need is kept: keyframe sample_data of
// LIDAR_TOP and the six cameras, the ego poses they reference, and annotations as plain numbers
// with table indices instead of tokens.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "frustum3d/datasets/nuscenes.hpp"

namespace frustum3d::nuscenes_internal {

inline constexpr uint32_t kNone = 0xFFFFFFFFu;

/// Sensor slots of a sample: 0 = LIDAR_TOP, 1..6 = kNuScenesCameras.
inline constexpr int kNumSlots = 7;
inline constexpr uint8_t kNoSlot = 0xFF;

/// A 32-character lowercase hex token (every nuScenes token) as 16 bytes.
struct HexToken {
    uint64_t hi = 0;
    uint64_t lo = 0;
    bool operator==(const HexToken&) const = default;
};

struct HexTokenHash {
    size_t operator()(const HexToken& token) const noexcept {
        // Tokens are md5/uuid hex, so their bits are already uniform; one multiply mixes halves.
        return size_t(token.hi ^ (token.lo * 0x9E3779B97F4A7C15ull));
    }
};

/// Whether `text` is 32 lowercase hex characters; fills `token` when it is.
bool ParseHexToken(std::string_view text, HexToken* token);

/// Hash and equality that let unordered_map<std::string, ...> find a string_view.
struct StringHash {
    using is_transparent = void;
    size_t operator()(std::string_view text) const noexcept {
        return std::hash<std::string_view>{}(text);
    }
};

/// The tokens of one table by record index. Tokens that are not 32 lowercase hex characters (custom
/// datasets, visibility "1".."4") are kept as strings on the side.
class TokenList {
  public:
    void Reserve(size_t n) { keys_.reserve(n); }
    /// Appends a token and returns its index.
    uint32_t Append(std::string_view token);
    /// The token of record `index`, as written in the table.
    std::string Get(uint32_t index) const;
    size_t Size() const { return keys_.size(); }

  protected:
    std::vector<HexToken> keys_;
    std::unordered_map<uint32_t, std::string> other_;  ///< index -> non-hex token
};

/// A TokenList with a token -> index lookup.
class TokenTable : public TokenList {
  public:
    void Reserve(size_t n);
    /// Appends a token; returns kNone (and appends nothing) when it is already present.
    uint32_t Insert(std::string_view token);
    /// Index of `token`, or kNone.
    uint32_t Find(std::string_view token) const;

  private:
    std::unordered_map<HexToken, uint32_t, HexTokenHash> hex_index_;
    std::unordered_map<std::string, uint32_t, StringHash, std::equal_to<>> other_index_;
};

struct SensorRecord {
    std::string channel;
    std::string modality;
    uint8_t slot = kNoSlot;  ///< 0..6, or kNoSlot for radars and other sensors
};

struct CalibratedSensorRecord {
    uint32_t sensor = kNone;
    Transform T_ego_sensor = Transform::Identity();
    Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
    bool has_intrinsic = false;
};

struct LogRecord {
    std::string logfile;
    std::string location;
};

struct SceneRecord {
    std::string name;
    std::string description;
    uint32_t log = kNone;
};

struct SampleRecord {
    int64_t timestamp = 0;
    uint32_t scene = kNone;
    std::array<uint32_t, kNumSlots> keyframes;  ///< index into Tables::keyframes per slot
};

/// A reference to a kept LIDAR_TOP record: an index into Tables::keyframes, or with kSweepBit set
/// into Tables::sweeps.
inline constexpr uint32_t kSweepBit = 0x80000000u;

/// A keyframe sample_data record of LIDAR_TOP or a camera, or a LIDAR_TOP sweep.
struct KeyframeRecord {
    /// LIDAR_TOP with past scans kept: the scan its `prev` names (a keyframe index, or a sweep's
    /// with kSweepBit), kNone at the start of the chain or when past scans are not kept.
    uint32_t prev_scan = kNone;
    uint32_t calibrated_sensor = kNone;
    uint32_t ego_pose = kNone;  ///< index into Tables::ego_poses
    int64_t timestamp = 0;
    int32_t width = 0;
    int32_t height = 0;
    std::string filename;  ///< relative to DATAROOT
};

struct CategoryRecord {
    std::string name;
    std::string detection_class;  ///< NuScenesDetectionClass(name), computed once
};

struct AnnotationRecord {
    std::array<double, 3> translation{};  ///< global box centre [m]
    std::array<double, 3> size{};         ///< w, l, h [m]
    double yaw = 0.0;                     ///< global heading [rad]
    uint32_t sample = kNone;
    uint32_t instance = kNone;
    uint32_t prev = kNone;         ///< annotation index of the instance's previous box, or kNone
    uint32_t next = kNone;         ///< annotation index of the instance's next box, or kNone
    uint32_t attribute_begin = 0;  ///< into Tables::attribute_pool
    int32_t num_lidar_pts = -1;
    int32_t num_radar_pts = -1;
    uint8_t attribute_count = 0;
    int8_t visibility = 0;  ///< level 1..4, 0 unknown
};

}  // namespace frustum3d::nuscenes_internal

namespace frustum3d {

struct NuScenesDataset::Tables {
    using TokenTable = nuscenes_internal::TokenTable;
    using TokenList = nuscenes_internal::TokenList;

    std::string version_dir;
    NuScenesTableCounts counts;

    TokenTable sensor_tokens;
    std::vector<nuscenes_internal::SensorRecord> sensors;
    TokenTable calibrated_sensor_tokens;
    std::vector<nuscenes_internal::CalibratedSensorRecord> calibrated_sensors;
    TokenTable log_tokens;
    std::vector<nuscenes_internal::LogRecord> logs;
    TokenTable scene_tokens;
    std::vector<nuscenes_internal::SceneRecord> scenes;
    TokenTable sample_tokens;
    std::vector<nuscenes_internal::SampleRecord> samples;
    TokenTable category_tokens;
    std::vector<nuscenes_internal::CategoryRecord> categories;
    TokenTable attribute_tokens;
    std::vector<std::string> attribute_names;
    TokenTable visibility_tokens;
    std::vector<int8_t> visibility_levels;
    TokenTable instance_tokens;
    std::vector<uint32_t> instance_categories;

    TokenList keyframe_tokens;  ///< sample_data tokens of the kept keyframes
    std::vector<nuscenes_internal::KeyframeRecord> keyframes;
    std::vector<Transform> ego_poses;  ///< only those kept records reference
    /// LIDAR_TOP sweeps (is_key_frame false), only when past scans are asked for.
    TokenList sweep_tokens;
    std::vector<nuscenes_internal::KeyframeRecord> sweeps;

    TokenList annotation_tokens;
    std::vector<nuscenes_internal::AnnotationRecord> annotations;
    std::vector<uint16_t> attribute_pool;
    std::vector<uint32_t> annotation_offsets;  ///< per sample, into annotation_order (CSR)
    std::vector<uint32_t> annotation_order;    ///< annotation indices grouped by sample

    std::vector<std::vector<uint32_t>> scene_samples;  ///< per scene, sorted by timestamp
};

namespace nuscenes_internal {

/// Reads and cross-checks every table of `version_dir`; with `keep_sweeps` also the LIDAR_TOP
/// sweeps and every LIDAR_TOP record's prev link. Throws DatasetError naming the file.
std::unique_ptr<NuScenesDataset::Tables> ReadTables(const std::string& version_dir,
                                                    bool keep_sweeps = false);

/// Checks the tables against `limits` (plausibility.hpp): a camera's principal point far outside
/// its image, two samples of a scene at the same time, or an ego pose that jumps (between two
/// samples of a scene, or between a sample's LIDAR_TOP and camera poses) throw DatasetError naming
/// the table and the records. Returns a flag per annotation: 1 when its box is impossible (too
/// large, too far from its sample's LiDAR), which is then noted in `log` and ProcessSkipLog().
std::vector<uint8_t> CheckPlausibility(const NuScenesDataset::Tables& tables,
                                       const PlausibilityLimits& limits, SkipLog* log);

}  // namespace nuscenes_internal

}  // namespace frustum3d
