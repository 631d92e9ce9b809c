#pragma once
// Step 4's 2D-3D box constraint (beyond the paper; Mousavian et al., "3D Bounding Box Estimation
// Using Deep Learning and Geometry", CVPR 2017): a 3D box must project onto its 2D box. A sparse
// LiDAR (32 beams, a car 30 m away: a handful of points on its near face) pins a car's depth along
// the ray poorly, and the learners place it from the cluster's centroid; the 2D box, whose width
// and height shrink as 1 / depth, pins it well once the box's size and heading are known. The box
// moves along its viewing ray to the depth at which its eight corners, projected into the camera,
// best meet the 2D box's sides (those the image's border does not cut). With ground-truth 2D boxes
// (projected 3D boxes) the constraint is exact; detector boxes are tight to the visible part.

#include "frustum3d/core/base/types.hpp"
#include "frustum3d/core/geometry/box3d.hpp"
#include "frustum3d/core/geometry/transform.hpp"

namespace frustum3d {

/// The proposal as its camera sees it, for the frame steps 3-4 work in.
struct ProposalView {
    Transform T_cam_object = Transform::Identity();  ///< object frame -> camera frame (z forward)
    /// The 2D box in normalised image coordinates: ((u - cx) / fx, (v - cy) / fy).
    Box2D box;
    /// Which sides the image's border cuts (the object goes on beyond them).
    bool cut_left = false, cut_right = false, cut_top = false, cut_bottom = false;
    bool valid = false;  ///< false: no camera (nothing is fitted)
};

struct ProjectionFitConfig {
    /// Clusters of fewer points take the depth the 2D box implies; 0 = off (the paper). Denser
    /// clusters pin the depth by their own points.
    int max_points = 0;
    double search = 8.0;  ///< [m] searched each way along the ray from the learned centre (> 0)
    double step = 0.05;   ///< [m] the search's resolution (> 0)
};

/// Throws std::invalid_argument for settings out of range.
void CheckProjectionFitConfig(const ProjectionFitConfig& config);

/// The squared distance, summed over the uncut sides, between the 2D box and the extent of
/// `box`'s corners projected with `view` (normalised coordinates); +infinity when a corner lies
/// behind the camera or every side is cut.
double ProjectionMismatch(const Box3D& box, const ProposalView& view);

/// `box` (object frame) moved along the ray from the frame's origin (the sensor) through its
/// centre to the depth of least ProjectionMismatch within config.search of where it is, on a grid
/// of config.step (then refined to a tenth of it). Unchanged when the view is invalid, when no
/// searched depth projects, or for a box centred on the sensor. No allocation.
Box3D FitBoxToProposal(const Box3D& box, const ProposalView& view,
                       const ProjectionFitConfig& config);

}  // namespace frustum3d
