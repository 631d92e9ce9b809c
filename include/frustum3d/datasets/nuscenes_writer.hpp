#pragma once
// The tables of a nuScenes-schema version folder as typed records, and the one function that
// writes them, so that every writer (the tiny fixture, the simulator) gives the same layout and
// JSON. Fields keep nuScenes' names; see nuscenes_schema.hpp for tokens and the fixed tables.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "frustum3d/core/base/types.hpp"

namespace frustum3d {

/// A rotation as nuScenes writes it: (w, x, y, z), e.g. from NuScenesWxyz.
using NuScenesRotation = std::array<double, 4>;

struct NuScenesSensorRecord {
    std::string token, channel, modality;  ///< modality: "lidar" or "camera"
};

struct NuScenesCalibratedSensorRecord {
    std::string token, sensor_token;
    Eigen::Vector3d translation = Eigen::Vector3d::Zero();  ///< sensor in ego [m]
    NuScenesRotation rotation = {1.0, 0.0, 0.0, 0.0};       ///< ego <- sensor
    std::optional<Eigen::Matrix3d> camera_intrinsic;        ///< none for a LiDAR (written as [])
};

struct NuScenesLogRecord {
    std::string token, logfile, vehicle, date_captured, location;
};

struct NuScenesSceneRecord {
    std::string token, log_token;
    int nbr_samples = 0;
    std::string first_sample_token, last_sample_token, name, description;
};

struct NuScenesSampleRecord {
    std::string token;
    int64_t timestamp = 0;   ///< [us]
    std::string prev, next;  ///< "" at the ends of the scene
    std::string scene_token;
};

struct NuScenesSampleDataRecord {
    std::string token, sample_token, ego_pose_token, calibrated_sensor_token;
    int64_t timestamp = 0;   ///< [us]
    std::string fileformat;  ///< "pcd", "jpg", "png"
    bool is_key_frame = true;
    int height = 0, width = 0;  ///< 0 for a LiDAR
    std::string filename;       ///< relative to the dataroot
    std::string prev, next;
};

struct NuScenesEgoPoseRecord {
    std::string token;
    int64_t timestamp = 0;                                  ///< [us]
    NuScenesRotation rotation = {1.0, 0.0, 0.0, 0.0};       ///< global <- ego
    Eigen::Vector3d translation = Eigen::Vector3d::Zero();  ///< [m]
};

struct NuScenesAnnotationRecord {
    std::string token, sample_token, instance_token;
    std::string visibility_token;  ///< "1".."4"
    std::vector<std::string> attribute_tokens;
    Eigen::Vector3d translation = Eigen::Vector3d::Zero();  ///< box centre, global [m]
    std::array<double, 3> size = {0.0, 0.0, 0.0};           ///< w, l, h [m]
    NuScenesRotation rotation = {1.0, 0.0, 0.0, 0.0};
    std::string prev, next;
    int num_lidar_pts = 0, num_radar_pts = 0;
};

struct NuScenesInstanceRecord {
    std::string token, category_token;
    int nbr_annotations = 0;
    std::string first_annotation_token, last_annotation_token;
};

struct NuScenesMapRecord {
    std::string token;
    std::vector<std::string> log_tokens;
    std::string category, filename;
};

/// Every record of one version folder, in the order they are written. The fixed tables
/// (attribute, category, visibility) are nuscenes_schema's.
struct NuScenesTables {
    std::vector<NuScenesSensorRecord> sensor;
    std::vector<NuScenesCalibratedSensorRecord> calibrated_sensor;
    std::vector<NuScenesLogRecord> log;
    std::vector<NuScenesMapRecord> map;
    std::vector<NuScenesSceneRecord> scene;
    std::vector<NuScenesSampleRecord> sample;
    std::vector<NuScenesSampleDataRecord> sample_data;
    std::vector<NuScenesEgoPoseRecord> ego_pose;
    std::vector<NuScenesAnnotationRecord> sample_annotation;
    std::vector<NuScenesInstanceRecord> instance;
    /// splits.json: split name -> scene names, written in this order.
    std::vector<std::pair<std::string, std::vector<std::string>>> splits;
};

/// Writes the 13 tables DATAROOT/VERSION/<table>.json (one record per line, as the released
/// folders) and DATAROOT/VERSION/splits.json, each through WriteFileAtomic. Throws DatasetError
/// when a file cannot be written.
void WriteNuScenesTables(const std::string& dataroot, const std::string& version,
                         const NuScenesTables& tables);

}  // namespace frustum3d
