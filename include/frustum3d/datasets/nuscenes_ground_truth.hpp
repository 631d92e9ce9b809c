#pragma once
// The ground truth of the nuScenes detection evaluation, taken from a dataset as the devkit's
// load_gt and add_center_dist take it: global boxes with the devkit's velocity, attribute and
// point count, and per sample the ego position and the bicycle racks.

#include <string>
#include <vector>

#include "frustum3d/core/geometry/box3d.hpp"
#include "frustum3d/datasets/frame.hpp"
#include "frustum3d/io/nuscenes_submission.hpp"

namespace frustum3d {

class NuScenesDataset;

/// One sample of the evaluated split.
struct NuScenesEvalSample {
    std::string sample_token;
    /// Translation of the LIDAR_TOP keyframe's ego pose: the devkit measures every box's ego_dist
    /// (BEV distance) from it.
    Eigen::Vector3d ego_translation = Eigen::Vector3d::Zero();
    /// The annotations of a detection class, unfiltered, in sample_annotation order (the devkit
    /// filters them by range, points and bike racks at evaluation).
    std::vector<NuScenesBox> gt;
    /// Global boxes of the sample's static_object.bicycle_rack annotations: bicycles and
    /// motorcycles centred inside one are not evaluated (GT and predictions).
    std::vector<Box3D> bike_racks;
};

/// The evaluation sample of a nuScenes frame loaded with all of its annotations. Each box is the
/// annotation's global box: rotation = the yaw-only quaternion of its yaw (nuScenes boxes are
/// yaw-only; the evaluation uses only the yaw), velocity = velocity_global, num_pts =
/// num_lidar_pts + num_radar_pts (-1 when neither is annotated), attribute = the annotation's one
/// attribute or "". Throws std::invalid_argument naming the annotation when it has more than one
/// attribute (the devkit refuses that too).
NuScenesEvalSample NuScenesEvalSampleOf(const Frame& frame);

/// Every selected frame of the dataset, in frame order, without reading point clouds. Throws
/// std::invalid_argument when the dataset filters annotations (the evaluation needs them all,
/// bicycle racks included), DatasetError for a damaged dataset.
std::vector<NuScenesEvalSample> NuScenesEvalSamples(const NuScenesDataset& dataset);

}  // namespace frustum3d
