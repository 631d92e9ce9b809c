// The one nuScenes-schema table writer: typed records to the released JSON layout.

#include "frustum3d/datasets/nuscenes_writer.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "frustum3d/datasets/nuscenes_schema.hpp"
#include "frustum3d/io/files.hpp"

namespace frustum3d {
namespace {

// Ordered: the keys are written in nuScenes' order, not sorted.
using Json = nlohmann::ordered_json;

Json Xyz(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

Json ToJson(const NuScenesSensorRecord& r) {
    return Json{{"token", r.token}, {"channel", r.channel}, {"modality", r.modality}};
}

Json ToJson(const NuScenesCalibratedSensorRecord& r) {
    Json intrinsic = Json::array();
    if (r.camera_intrinsic) {
        const Eigen::Matrix3d& K = *r.camera_intrinsic;
        for (int row = 0; row < 3; ++row) {
            intrinsic.push_back(Json::array({K(row, 0), K(row, 1), K(row, 2)}));
        }
    }
    return Json{{"token", r.token},
                {"sensor_token", r.sensor_token},
                {"translation", Xyz(r.translation)},
                {"rotation", r.rotation},
                {"camera_intrinsic", std::move(intrinsic)}};
}

Json ToJson(const NuScenesLogRecord& r) {
    return Json{{"token", r.token},
                {"logfile", r.logfile},
                {"vehicle", r.vehicle},
                {"date_captured", r.date_captured},
                {"location", r.location}};
}

Json ToJson(const NuScenesMapRecord& r) {
    return Json{{"token", r.token},
                {"log_tokens", r.log_tokens},
                {"category", r.category},
                {"filename", r.filename}};
}

Json ToJson(const NuScenesSceneRecord& r) {
    return Json{{"token", r.token},
                {"log_token", r.log_token},
                {"nbr_samples", r.nbr_samples},
                {"first_sample_token", r.first_sample_token},
                {"last_sample_token", r.last_sample_token},
                {"name", r.name},
                {"description", r.description}};
}

Json ToJson(const NuScenesSampleRecord& r) {
    return Json{{"token", r.token},
                {"timestamp", r.timestamp},
                {"prev", r.prev},
                {"next", r.next},
                {"scene_token", r.scene_token}};
}

Json ToJson(const NuScenesSampleDataRecord& r) {
    return Json{{"token", r.token},
                {"sample_token", r.sample_token},
                {"ego_pose_token", r.ego_pose_token},
                {"calibrated_sensor_token", r.calibrated_sensor_token},
                {"timestamp", r.timestamp},
                {"fileformat", r.fileformat},
                {"is_key_frame", r.is_key_frame},
                {"height", r.height},
                {"width", r.width},
                {"filename", r.filename},
                {"prev", r.prev},
                {"next", r.next}};
}

Json ToJson(const NuScenesEgoPoseRecord& r) {
    return Json{{"token", r.token},
                {"timestamp", r.timestamp},
                {"rotation", r.rotation},
                {"translation", Xyz(r.translation)}};
}

Json ToJson(const NuScenesAnnotationRecord& r) {
    return Json{{"token", r.token},
                {"sample_token", r.sample_token},
                {"instance_token", r.instance_token},
                {"visibility_token", r.visibility_token},
                {"attribute_tokens", r.attribute_tokens},
                {"translation", Xyz(r.translation)},
                {"size", r.size},
                {"rotation", r.rotation},
                {"prev", r.prev},
                {"next", r.next},
                {"num_lidar_pts", r.num_lidar_pts},
                {"num_radar_pts", r.num_radar_pts}};
}

Json ToJson(const NuScenesInstanceRecord& r) {
    return Json{{"token", r.token},
                {"category_token", r.category_token},
                {"nbr_annotations", r.nbr_annotations},
                {"first_annotation_token", r.first_annotation_token},
                {"last_annotation_token", r.last_annotation_token}};
}

template <class Record>
void WriteTable(const std::filesystem::path& version_dir, const char* name,
                const std::vector<Record>& records) {
    std::vector<std::string> lines;
    lines.reserve(records.size());
    for (const Record& record : records) lines.push_back(ToJson(record).dump());
    WriteFileAtomic((version_dir / (std::string(name) + ".json")).string(),
                    NuScenesTableText(lines));
}

}  // namespace

void WriteNuScenesTables(const std::string& dataroot, const std::string& version,
                         const NuScenesTables& tables) {
    const std::filesystem::path version_dir = std::filesystem::path(dataroot) / version;
    WriteTable(version_dir, "calibrated_sensor", tables.calibrated_sensor);
    WriteTable(version_dir, "ego_pose", tables.ego_pose);
    WriteTable(version_dir, "instance", tables.instance);
    WriteTable(version_dir, "log", tables.log);
    WriteTable(version_dir, "map", tables.map);
    WriteTable(version_dir, "sample", tables.sample);
    WriteTable(version_dir, "sample_annotation", tables.sample_annotation);
    WriteTable(version_dir, "sample_data", tables.sample_data);
    WriteTable(version_dir, "scene", tables.scene);
    WriteTable(version_dir, "sensor", tables.sensor);
    for (const char* name : {"attribute", "category", "visibility"}) {
        WriteFileAtomic((version_dir / (std::string(name) + ".json")).string(),
                        NuScenesFixedTable(name));
    }
    Json splits = Json::object();
    for (const auto& [name, scenes] : tables.splits) splits[name] = scenes;
    WriteFileAtomic((version_dir / "splits.json").string(), splits.dump() + "\n");
}

}  // namespace frustum3d
