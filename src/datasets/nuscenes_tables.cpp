// Parsing of the nuScenes v1.0 tables with simdjson On-Demand. Each table is one JSON array of
// objects; fields are read in whatever order a file has them, and only what frames need is kept.
// References between tables are resolved (and dangling tokens reported) while reading, which is
// why the tables are read in dependency order. The reading of one table is nuscenes_json.hpp; the
// big tables have files of their own (nuscenes_sample_data.cpp, nuscenes_annotations.cpp).

#include <algorithm>
#include <array>
#include <numeric>
#include <string>
#include <string_view>
#include <vector>

#include "frustum3d/core/detector/detection_classes.hpp"
#include "nuscenes_json.hpp"

namespace frustum3d::nuscenes_internal {
namespace {

// ---------------------------------------------------------------------------------------------
// The tables, in dependency order.

void ReadSensors(od::parser& parser, Tables* t) {
    t->counts.sensor = ForEachRecord(parser, t->version_dir, "sensor", [&](od::object& object) {
        static constexpr std::array<const char*, 2> kRequired = {"token", "channel"};
        FieldSet seen;
        SensorRecord record;
        std::string_view token;
        for (auto field : object) {
            const od::raw_json_string key = Key(field);
            if (key == "token") {
                token = Str(field.value());
                seen.Set(0);
            } else if (key == "channel") {
                record.channel = Str(field.value());
                seen.Set(1);
            } else if (key == "modality") {
                record.modality = Str(field.value());
            }
        }
        seen.Require(kRequired);
        InsertToken(&t->sensor_tokens, token);
        record.slot = SlotOfChannel(record.channel);
        t->sensors.push_back(std::move(record));
    });
}

void ReadCalibratedSensors(od::parser& parser, Tables* t) {
    t->counts.calibrated_sensor =
        ForEachRecord(parser, t->version_dir, "calibrated_sensor", [&](od::object& object) {
            static constexpr std::array<const char*, 4> kRequired = {"token", "sensor_token",
                                                                     "translation", "rotation"};
            FieldSet seen;
            CalibratedSensorRecord record;
            std::string_view token;
            Eigen::Vector3d translation;
            std::array<double, 4> rotation{};
            for (auto field : object) {
                const od::raw_json_string key = Key(field);
                if (key == "token") {
                    token = Str(field.value());
                    seen.Set(0);
                } else if (key == "sensor_token") {
                    record.sensor =
                        Resolve(t->sensor_tokens, Str(field.value()), "sensor_token", "sensor");
                    seen.Set(1);
                } else if (key == "translation") {
                    translation = ReadVector3(field.value(), "translation");
                    seen.Set(2);
                } else if (key == "rotation") {
                    rotation = ReadDoubles<4>(field.value(), "rotation");
                    seen.Set(3);
                } else if (key == "camera_intrinsic") {
                    record.has_intrinsic = ReadIntrinsic(field.value(), &record.K);
                }
            }
            seen.Require(kRequired);
            if (record.has_intrinsic) CheckPinhole(record.K, token);
            InsertToken(&t->calibrated_sensor_tokens, token);
            record.T_ego_sensor =
                MakeTransform(translation, UnitQuaternion(rotation, "rotation", token));
            t->calibrated_sensors.push_back(record);
        });
}

void ReadLogs(od::parser& parser, Tables* t) {
    t->counts.log = ForEachRecord(parser, t->version_dir, "log", [&](od::object& object) {
        static constexpr std::array<const char*, 1> kRequired = {"token"};
        FieldSet seen;
        LogRecord record;
        std::string_view token;
        for (auto field : object) {
            const od::raw_json_string key = Key(field);
            if (key == "token") {
                token = Str(field.value());
                seen.Set(0);
            } else if (key == "logfile") {
                record.logfile = Str(field.value());
            } else if (key == "location") {
                record.location = Str(field.value());
            }
        }
        seen.Require(kRequired);
        InsertToken(&t->log_tokens, token);
        t->logs.push_back(std::move(record));
    });
}

void ReadScenes(od::parser& parser, Tables* t) {
    t->counts.scene = ForEachRecord(parser, t->version_dir, "scene", [&](od::object& object) {
        static constexpr std::array<const char*, 3> kRequired = {"token", "name", "log_token"};
        FieldSet seen;
        SceneRecord record;
        std::string_view token;
        for (auto field : object) {
            const od::raw_json_string key = Key(field);
            if (key == "token") {
                token = Str(field.value());
                seen.Set(0);
            } else if (key == "name") {
                record.name = Str(field.value());
                seen.Set(1);
            } else if (key == "log_token") {
                record.log = Resolve(t->log_tokens, Str(field.value()), "log_token", "log");
                seen.Set(2);
            } else if (key == "description") {
                record.description = Str(field.value());
            }
        }
        seen.Require(kRequired);
        InsertToken(&t->scene_tokens, token);
        t->scenes.push_back(std::move(record));
    });
    // Scene names select scenes, so they must be unique.
    std::vector<std::string_view> names;
    for (const auto& scene : t->scenes) names.push_back(scene.name);
    std::sort(names.begin(), names.end());
    if (const auto it = std::adjacent_find(names.begin(), names.end()); it != names.end()) {
        throw DatasetError((fs::path(t->version_dir) / "scene.json").string(),
                           "duplicate scene name " + Quoted(*it));
    }
}

/// A scene's samples chain by prev/next in increasing timestamps, each in the scene of its
/// neighbours, and each naming its neighbour back. `links[s]` = {prev, next} tokens of sample s.
void CheckSampleChains(const Tables& t, const std::vector<std::array<std::string, 2>>& links) {
    const std::string path = (fs::path(t.version_dir) / "sample.json").string();
    for (uint32_t s = 0; s < links.size(); ++s) {
        for (int side = 0; side < 2; ++side) {
            const std::string& link = links[s][size_t(side)];
            if (link.empty()) continue;
            const char* field = side == 0 ? "prev" : "next";
            const std::string where =
                "sample " + Quoted(t.sample_tokens.Get(s)) + ": " + field + " " + Quoted(link);
            const uint32_t other = t.sample_tokens.Find(link);
            if (other == kNone) throw DatasetError(path, where + " is not in sample.json");
            if (t.samples[other].scene != t.samples[s].scene) {
                throw DatasetError(path, where + " is a sample of another scene_token");
            }
            const int64_t before = t.samples[side == 0 ? other : s].timestamp;
            const int64_t after = t.samples[side == 0 ? s : other].timestamp;
            if (!(after > before)) {
                throw DatasetError(path, where + ": timestamps do not increase along prev/next (" +
                                             std::to_string(before) + " then " +
                                             std::to_string(after) + ")");
            }
            const std::string& back = links[other][size_t(1 - side)];
            if (back != t.sample_tokens.Get(s)) {
                throw DatasetError(path, where + " does not name this sample as its " +
                                             (side == 0 ? "next" : "prev"));
            }
        }
    }
}

void ReadSamples(od::parser& parser, Tables* t) {
    // The prev/next tokens (copies: the table's file is unmapped after it is read), checked once
    // every sample is known.
    std::vector<std::array<std::string, 2>> links;
    t->counts.sample = ForEachRecord(parser, t->version_dir, "sample", [&](od::object& object) {
        static constexpr std::array<const char*, 3> kRequired = {"token", "timestamp",
                                                                 "scene_token"};
        FieldSet seen;
        SampleRecord record;
        record.keyframes.fill(kNone);
        std::string_view token;
        std::array<std::string, 2> link;
        for (auto field : object) {
            const od::raw_json_string key = Key(field);
            if (key == "token") {
                token = Str(field.value());
                seen.Set(0);
            } else if (key == "timestamp") {
                record.timestamp = ReadInt(field.value());
                seen.Set(1);
            } else if (key == "scene_token") {
                record.scene = Resolve(t->scene_tokens, Str(field.value()), "scene_token", "scene");
                seen.Set(2);
            } else if (key == "prev" || key == "next") {
                link[key == "prev" ? 0 : 1] = std::string(Str(field.value()));
            }
        }
        seen.Require(kRequired);
        InsertToken(&t->sample_tokens, token);
        t->samples.push_back(record);
        links.push_back(std::move(link));
    });
    CheckSampleChains(*t, links);
}

void ReadCategories(od::parser& parser, Tables* t) {
    t->counts.category = ForEachRecord(parser, t->version_dir, "category", [&](od::object& object) {
        static constexpr std::array<const char*, 2> kRequired = {"token", "name"};
        FieldSet seen;
        CategoryRecord record;
        std::string_view token;
        for (auto field : object) {
            const od::raw_json_string key = Key(field);
            if (key == "token") {
                token = Str(field.value());
                seen.Set(0);
            } else if (key == "name") {
                record.name = Str(field.value());
                seen.Set(1);
            }
        }
        seen.Require(kRequired);
        InsertToken(&t->category_tokens, token);
        record.detection_class = NuScenesDetectionClass(record.name);
        t->categories.push_back(std::move(record));
    });
}

void ReadAttributes(od::parser& parser, Tables* t) {
    t->counts.attribute =
        ForEachRecord(parser, t->version_dir, "attribute", [&](od::object& object) {
            static constexpr std::array<const char*, 2> kRequired = {"token", "name"};
            FieldSet seen;
            std::string_view token;
            std::string name;
            for (auto field : object) {
                const od::raw_json_string key = Key(field);
                if (key == "token") {
                    token = Str(field.value());
                    seen.Set(0);
                } else if (key == "name") {
                    name = Str(field.value());
                    seen.Set(1);
                }
            }
            seen.Require(kRequired);
            if (t->attribute_names.size() >= 0xFFFF) throw RecordError("too many attributes");
            InsertToken(&t->attribute_tokens, token);
            t->attribute_names.push_back(std::move(name));
        });
}

void ReadVisibilities(od::parser& parser, Tables* t) {
    t->counts.visibility =
        ForEachRecord(parser, t->version_dir, "visibility", [&](od::object& object) {
            static constexpr std::array<const char*, 1> kRequired = {"token"};
            FieldSet seen;
            std::string_view token;
            std::string_view level;
            for (auto field : object) {
                const od::raw_json_string key = Key(field);
                if (key == "token") {
                    token = Str(field.value());
                    seen.Set(0);
                } else if (key == "level") {
                    level = Str(field.value());
                }
            }
            seen.Require(kRequired);
            InsertToken(&t->visibility_tokens, token);
            t->visibility_levels.push_back(VisibilityLevel(level, token));
        });
}

void ReadInstances(od::parser& parser, Tables* t) {
    t->counts.instance = ForEachRecord(parser, t->version_dir, "instance", [&](od::object& object) {
        static constexpr std::array<const char*, 2> kRequired = {"token", "category_token"};
        FieldSet seen;
        std::string_view token;
        uint32_t category = kNone;
        for (auto field : object) {
            const od::raw_json_string key = Key(field);
            if (key == "token") {
                token = Str(field.value());
                seen.Set(0);
            } else if (key == "category_token") {
                category =
                    Resolve(t->category_tokens, Str(field.value()), "category_token", "category");
                seen.Set(1);
            }
        }
        seen.Require(kRequired);
        InsertToken(&t->instance_tokens, token);
        t->instance_categories.push_back(category);
    });
}

/// Groups annotations by sample (stable counting sort) and samples by scene and timestamp.
void BuildIndices(Tables* t) {
    const size_t num_samples = t->samples.size();
    t->annotation_offsets.assign(num_samples + 1, 0);
    for (const auto& a : t->annotations) ++t->annotation_offsets[a.sample + 1];
    std::partial_sum(t->annotation_offsets.begin(), t->annotation_offsets.end(),
                     t->annotation_offsets.begin());
    t->annotation_order.resize(t->annotations.size());
    std::vector<uint32_t> next(t->annotation_offsets.begin(), t->annotation_offsets.end() - 1);
    for (uint32_t i = 0; i < t->annotations.size(); ++i) {
        t->annotation_order[next[t->annotations[i].sample]++] = i;
    }

    t->scene_samples.assign(t->scenes.size(), {});
    for (uint32_t s = 0; s < num_samples; ++s) t->scene_samples[t->samples[s].scene].push_back(s);
    for (auto& samples : t->scene_samples) {
        std::stable_sort(samples.begin(), samples.end(), [&](uint32_t a, uint32_t b) {
            return t->samples[a].timestamp < t->samples[b].timestamp;
        });
    }

    for (uint32_t s = 0; s < num_samples; ++s) {
        if (t->samples[s].keyframes[0] == kNone) {
            throw DatasetError((fs::path(t->version_dir) / "sample_data.json").string(),
                               "sample " + Quoted(t->sample_tokens.Get(s)) +
                                   " has no LIDAR_TOP keyframe sample_data");
        }
    }
}

}  // namespace

std::unique_ptr<NuScenesDataset::Tables> ReadTables(const std::string& version_dir,
                                                    bool keep_sweeps) {
    auto tables = std::make_unique<NuScenesDataset::Tables>();
    tables->version_dir = version_dir;
    od::parser parser;
    ReadSensors(parser, tables.get());
    ReadCalibratedSensors(parser, tables.get());
    ReadLogs(parser, tables.get());
    ReadScenes(parser, tables.get());
    ReadSamples(parser, tables.get());
    ReadCategories(parser, tables.get());
    ReadAttributes(parser, tables.get());
    ReadVisibilities(parser, tables.get());
    ReadInstances(parser, tables.get());
    {
        TokenTable ego_pose_slots;
        std::vector<uint32_t> ego_pose_requester;
        ReadSampleData(parser, keep_sweeps, tables.get(), &ego_pose_slots, &ego_pose_requester);
        ReadEgoPoses(parser, tables.get(), ego_pose_slots, ego_pose_requester);
    }
    ReadAnnotations(parser, tables.get());
    BuildIndices(tables.get());
    return tables;
}

}  // namespace frustum3d::nuscenes_internal
