// Reading sample_data.json and ego_pose.json: the keyframes (and the LiDAR sweeps) that frames
// need, their links to earlier scans, and the ego poses they reference.

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "nuscenes_json.hpp"

namespace frustum3d::nuscenes_internal {
namespace {

/// A kept record's ego pose: its slot in `ego_pose_slots` (token -> index into
/// Tables::ego_poses), requested by `requester` (a keyframe or a kSweepBit sweep reference) for
/// ReadEgoPoses to fill.
uint32_t EgoPoseSlot(std::string_view ego_pose_token, uint32_t requester,
                     TokenTable* ego_pose_slots, std::vector<uint32_t>* ego_pose_requester) {
    if (ego_pose_token.empty()) throw RecordError("empty ego_pose_token");
    uint32_t ego = ego_pose_slots->Find(ego_pose_token);
    if (ego == kNone) {
        ego = ego_pose_slots->Insert(ego_pose_token);
        ego_pose_requester->push_back(requester);
    }
    return ego;
}

/// The LIDAR_TOP records' prev links, resolved once every record is read.
struct ScanLinks {
    TokenTable tokens;              ///< LIDAR_TOP sample_data tokens kept, in reading order
    std::vector<uint32_t> refs;     ///< per token: its keyframe or kSweepBit sweep reference
    std::vector<std::string> prev;  ///< per token: the prev token as written ("" at the start)
};

void ResolveScanLinks(const ScanLinks& links, Tables* t) {
    for (size_t i = 0; i < links.refs.size(); ++i) {
        if (links.prev[i].empty()) continue;
        const uint32_t prev = links.tokens.Find(links.prev[i]);
        // A prev that is no kept LIDAR_TOP record (another sensor's, or missing) ends the chain.
        if (prev == kNone) continue;
        const uint32_t ref = links.refs[i];
        KeyframeRecord& record = ref & kSweepBit ? t->sweeps[ref & ~kSweepBit] : t->keyframes[ref];
        record.prev_scan = links.refs[prev];
    }
}

}  // namespace

void ReadSampleData(od::parser& parser, bool keep_sweeps, Tables* t, TokenTable* ego_pose_slots,
                    std::vector<uint32_t>* ego_pose_requester) {
    size_t kept = 0;
    ScanLinks links;
    CachedResolver sample_of(t->sample_tokens, "sample_token", "sample");
    t->counts.sample_data =
        ForEachRecord(parser, t->version_dir, "sample_data", [&](od::object& object) {
            static constexpr std::array<const char*, 5> kRequired = {
                "token", "sample_token", "ego_pose_token", "calibrated_sensor_token",
                "is_key_frame"};
            FieldSet seen;
            std::string_view token, ego_pose_token, filename, prev;
            uint32_t sample = kNone, calibrated = kNone;
            int64_t timestamp = 0, width = 0, height = 0;
            bool key_frame = false;
            for (auto field : object) {
                const od::raw_json_string key = Key(field);
                if (key == "token") {
                    token = Str(field.value());
                    seen.Set(0);
                } else if (key == "sample_token") {
                    sample = sample_of(Str(field.value()));
                    seen.Set(1);
                } else if (key == "ego_pose_token") {
                    ego_pose_token = Str(field.value());
                    seen.Set(2);
                } else if (key == "calibrated_sensor_token") {
                    calibrated = Resolve(t->calibrated_sensor_tokens, Str(field.value()),
                                         "calibrated_sensor_token", "calibrated_sensor");
                    seen.Set(3);
                } else if (key == "is_key_frame") {
                    key_frame = field.value().get_bool();
                    seen.Set(4);
                } else if (key == "timestamp") {
                    timestamp = ReadInt(field.value());
                } else if (key == "width") {
                    width = ReadInt(field.value());
                } else if (key == "height") {
                    height = ReadInt(field.value());
                } else if (key == "filename") {
                    filename = Str(field.value());
                } else if (key == "prev" && keep_sweeps) {
                    prev = Str(field.value());
                }
            }
            seen.Require(kRequired);
            const CalibratedSensorRecord& calib = t->calibrated_sensors[calibrated];
            const uint8_t slot = t->sensors[calib.sensor].slot;
            if (slot == kNoSlot || (!key_frame && (slot != 0 || !keep_sweeps))) return;
            if (slot > 0 && !calib.has_intrinsic) {
                throw RecordError("camera " + t->sensors[calib.sensor].channel +
                                  ": calibrated_sensor " +
                                  Quoted(t->calibrated_sensor_tokens.Get(calibrated)) +
                                  " has no camera_intrinsic");
            }
            if (slot > 0 && (width <= 0 || height <= 0)) {
                throw RecordError("camera keyframe without a positive width and height");
            }
            if (filename.empty()) throw RecordError("empty filename");
            KeyframeRecord record;
            record.calibrated_sensor = calibrated;
            record.timestamp = timestamp;
            record.width = int32_t(width);
            record.height = int32_t(height);
            record.filename = std::string(filename);
            uint32_t ref = 0;
            if (key_frame) {
                uint32_t& keyframe_of_slot = t->samples[sample].keyframes[slot];
                if (keyframe_of_slot != kNone) {
                    throw RecordError("sample " + Quoted(t->sample_tokens.Get(sample)) +
                                      " has two keyframes of " + t->sensors[calib.sensor].channel);
                }
                ref = keyframe_of_slot = uint32_t(kept++);
                t->keyframe_tokens.Append(token);
                record.ego_pose =
                    EgoPoseSlot(ego_pose_token, ref, ego_pose_slots, ego_pose_requester);
                t->keyframes.push_back(std::move(record));
            } else {
                ref = kSweepBit | uint32_t(t->sweeps.size());
                t->sweep_tokens.Append(token);
                record.ego_pose =
                    EgoPoseSlot(ego_pose_token, ref, ego_pose_slots, ego_pose_requester);
                t->sweeps.push_back(std::move(record));
            }
            if (slot == 0 && keep_sweeps) {
                if (links.tokens.Insert(token) == kNone) {
                    throw RecordError("duplicate token " + Quoted(token));
                }
                links.refs.push_back(ref);
                links.prev.emplace_back(prev);
            }
        });
    t->counts.keyframe_sample_data = kept;
    ResolveScanLinks(links, t);
}

void ReadEgoPoses(od::parser& parser, Tables* t, const TokenTable& ego_pose_slots,
                  const std::vector<uint32_t>& ego_pose_requester) {
    t->ego_poses.assign(ego_pose_slots.Size(), Transform::Identity());
    std::vector<bool> found(ego_pose_slots.Size(), false);
    t->counts.ego_pose = ForEachRecord(parser, t->version_dir, "ego_pose", [&](od::object& object) {
        static constexpr std::array<const char*, 3> kRequired = {"token", "translation",
                                                                 "rotation"};
        FieldSet seen;
        std::string_view token;
        Eigen::Vector3d translation;
        std::array<double, 4> rotation{};
        for (auto field : object) {
            const od::raw_json_string key = Key(field);
            if (key == "token") {
                token = Str(field.value());
                seen.Set(0);
            } else if (key == "translation") {
                translation = ReadVector3(field.value(), "translation");
                seen.Set(1);
            } else if (key == "rotation") {
                rotation = ReadDoubles<4>(field.value(), "rotation");
                seen.Set(2);
            }
        }
        seen.Require(kRequired);
        const Eigen::Quaterniond unit = UnitQuaternion(rotation, "rotation", token);
        const uint32_t slot = ego_pose_slots.Find(token);
        if (slot == kNone) return;  // a pose no kept record references
        if (found[slot]) throw RecordError("duplicate token " + Quoted(token));
        found[slot] = true;
        t->ego_poses[slot] = MakeTransform(translation, unit);
    });
    for (size_t slot = 0; slot < found.size(); ++slot) {
        if (!found[slot]) {
            const uint32_t requester = ego_pose_requester[slot];
            const std::string data_token = requester & kSweepBit
                                               ? t->sweep_tokens.Get(requester & ~kSweepBit)
                                               : t->keyframe_tokens.Get(requester);
            throw DatasetError((fs::path(t->version_dir) / "sample_data.json").string(),
                               "sample_data " + Quoted(data_token) + ": ego_pose_token " +
                                   Quoted(ego_pose_slots.Get(uint32_t(slot))) +
                                   " is not in ego_pose.json");
        }
    }
}

}  // namespace frustum3d::nuscenes_internal
