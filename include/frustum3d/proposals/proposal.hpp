#pragma once
// A frustum proposal: one 2D box in one camera and the LiDAR points that project inside it.

#include <optional>
#include <string>
#include <vector>

#include "frustum3d/core/geometry/box3d.hpp"
#include "frustum3d/core/geometry/frustum.hpp"
#include "frustum3d/datasets/frame.hpp"

namespace frustum3d {

struct Proposal {
    std::string sample_token;          ///< frame / sample the proposal belongs to
    int camera_index = -1;             ///< index into Frame::cameras
    std::string camera_name;           ///< "CAM_FRONT", "image_2", ...
    std::string annotation_token;      ///< matched ground truth (empty for unmatched detections)
    int annotation_index = -1;         ///< index into Frame::annotations, -1 when unmatched
    std::string detection_class;       ///< class of the 2D box
    Box2D box2d;                       ///< [px]
    double score = 1.0;                ///< 2D confidence (1 for ground truth)
    std::vector<int> frustum_indices;  ///< indices into Frame::points
    std::optional<Box3D> gt_box;       ///< ground truth in the LiDAR frame, when matched
    int num_lidar_pts = -1;            ///< annotated point count of the ground truth
    int visibility = 0;                ///< nuScenes visibility level of the ground truth
};

struct GtProposalConfig {
    FrustumConfig frustum;      ///< near plane and minimum point depth
    bool all_cameras = false;   ///< one proposal per camera that sees the object, not only the best
    bool crop_frustums = true;  ///< false: leave frustum_indices empty (a Detector crops itself)
};

/// Ground-truth proposals of a frame: for every annotation, its projected 2D box in the camera
/// where the visible 2D area is largest (or in every camera that sees it), with its frustum points.
/// Annotations that no camera sees, or without a valid 3D box (KITTI DontCare), are skipped.
/// `frame.points` must be loaded.
std::vector<Proposal> GenerateGtProposals(const Frame& frame, const GtProposalConfig& config = {});

/// The frustum points of 2D boxes in one camera of a frame, for proposals from any source:
/// fills `frustum_indices` of every proposal whose camera_index is `camera_index`.
void CropFrustums(const Frame& frame, int camera_index, const FrustumConfig& config,
                  std::vector<Proposal>* proposals);

}  // namespace frustum3d
