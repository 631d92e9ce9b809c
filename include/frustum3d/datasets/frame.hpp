#pragma once
// One frame (a KITTI frame or a nuScenes keyframe sample) as plain data: the LiDAR sweep in its
// sensor frame, the cameras that see it and the ground-truth boxes converted into the LiDAR frame.

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "frustum3d/core/detector/observation.hpp"
#include "frustum3d/core/geometry/box3d.hpp"
#include "frustum3d/core/geometry/camera.hpp"

namespace frustum3d {

/// One camera of a frame.
struct CameraView {
    std::string name;        ///< "CAM_FRONT", ... (nuScenes) or "image_2" (KITTI)
    PinholeCamera camera;    ///< intrinsics and T_cam_lidar
    std::string image_path;  ///< absolute or dataroot-joined path to the image file
    std::string token;       ///< nuScenes sample_data token; KITTI frame id
    int64_t timestamp = 0;   ///< [us]; 0 when unknown
};

/// KITTI difficulty by the official rules (min 2D height, max occlusion, max truncation).
enum class KittiDifficulty { kEasy = 0, kModerate = 1, kHard = 2, kNone = 3 };

/// A ground-truth object.
struct Annotation {
    std::string token;            ///< nuScenes sample_annotation token; KITTI "<frame>_<line>"
    std::string instance_token;   ///< nuScenes instance token (empty for KITTI)
    std::string category;         ///< nuScenes category name or KITTI type ("Car", ...)
    std::string detection_class;  ///< "car", "truck", ... or empty when not a detection class
    Box3D box;                    ///< in the LiDAR frame of the frame
    Box3D box_global;             ///< nuScenes: in the global frame as annotated; KITTI: = box
    int num_lidar_pts = -1;       ///< as annotated (-1 when the dataset does not say)
    int num_radar_pts = -1;       ///< as annotated (-1 when the dataset does not say)
    int visibility = 0;           ///< nuScenes visibility level 1..4; 0 unknown
    std::vector<std::string> attributes;  ///< nuScenes attribute names
    /// nuScenes: global (vx, vy) [m/s] as the devkit's box_velocity estimates it from the previous
    /// and next annotation of the instance; NaN when it has no neighbour or they are too far apart
    /// in time. KITTI: NaN.
    Eigen::Vector2d velocity_global{std::numeric_limits<double>::quiet_NaN(),
                                    std::numeric_limits<double>::quiet_NaN()};
    // KITTI label fields (defaults elsewhere).
    double truncation = 0.0;  ///< KITTI truncated, 0..1
    int occlusion = 0;        ///< KITTI occluded, 0..3
    double alpha = 0.0;       ///< KITTI observation angle [rad]
    Box2D bbox2d;             ///< KITTI 2D box as labelled [px]
    KittiDifficulty difficulty = KittiDifficulty::kNone;
};

/// A LiDAR scan taken before a frame's own: nuScenes' sweeps, and on a dataset whose every scan is
/// a keyframe (PandaSet at 10 Hz) the earlier keyframes. What a detector may use of the past
/// without breaking causality: the points, not the labels.
struct PastScan {
    std::string lidar_path;                            ///< point cloud file
    std::string token;                                 ///< nuScenes LIDAR_TOP sample_data token
    int64_t timestamp = 0;                             ///< [us], earlier than the frame's
    Transform T_global_lidar = Transform::Identity();  ///< the sensor's pose at that time
    Points points;  ///< in that scan's own LiDAR frame (empty until loaded)
};

/// One frame.
struct Frame {
    std::string dataset;      ///< "kitti" | "nuscenes"
    std::string scene;        ///< nuScenes scene name; KITTI "training" / "testing"
    std::string token;        ///< nuScenes sample token; KITTI frame id ("000008")
    int64_t timestamp = 0;    ///< [us]
    std::string lidar_path;   ///< point cloud file
    std::string lidar_token;  ///< nuScenes LIDAR_TOP sample_data token
    Transform T_global_lidar = Transform::Identity();  ///< nuScenes; identity for KITTI
    /// nuScenes: the ego pose of the LIDAR_TOP keyframe (the devkit measures ego_dist from its
    /// translation); identity for KITTI.
    Transform T_global_ego = Transform::Identity();
    Points points;                        ///< LiDAR points in the LiDAR frame (empty until loaded)
    std::vector<float> intensity;         ///< one per point
    std::vector<CameraView> cameras;      ///< every camera of the frame
    std::vector<Annotation> annotations;  ///< ground truth in the LiDAR frame (empty for test sets)
    /// The LiDAR scans before this one, newest first, as DatasetOptions::past_scans asks (none
    /// by default; KITTI has none). Their points are read with the frame's.
    std::vector<PastScan> past_scans;
};

/// What the detector may know of a frame besides its points and cameras: T_ego_lidar from the
/// frame's poses (nuScenes: the keyframe's ego pose and the LiDAR's; KITTI: identity, its
/// Velodyne's x axis is the vehicle's forward axis).
FrameContext DetectorContextOf(const Frame& frame);

/// Which annotations a dataset keeps. The defaults keep everything.
struct AnnotationFilter {
    std::vector<std::string> classes;  ///< detection classes to keep; empty keeps all (even none)
    int min_visibility = 0;            ///< nuScenes visibility level >= this (0 keeps unknown)
    int min_lidar_points = 0;          ///< num_lidar_pts >= this
    double max_distance = std::numeric_limits<double>::infinity();  ///< BEV range from LiDAR [m]
};

/// Whether an annotation passes the filter.
bool PassesFilter(const Annotation& annotation, const AnnotationFilter& filter);

}  // namespace frustum3d
