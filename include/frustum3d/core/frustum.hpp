#pragma once
// Frustum proposals: the 2D box of a 3D box in an image, and the LiDAR points that project inside a
// 2D box.

#include <optional>
#include <vector>

#include "frustum3d/core/box3d.hpp"
#include "frustum3d/core/camera.hpp"

namespace frustum3d {

struct FrustumConfig {
    double min_depth = 0.1;  ///< points nearer than this to the image plane are left out [m]
    double near_plane =
        0.1;  ///< ground-truth boxes are clipped to z_cam >= this before projecting [m]
};

/// The LiDAR points of a frame in one camera: pixel coordinates and depth, computed once per camera
/// and frame so that many proposals can crop from it cheaply.
struct ProjectedPoints {
    std::vector<float> u;      ///< column [px]
    std::vector<float> v;      ///< row [px]
    std::vector<float> depth;  ///< z in the camera frame [m]; <= 0 behind the camera
};

/// Projects every point into the camera (points behind the camera get depth <= 0).
void ProjectPoints(const Points& points_lidar, const PinholeCamera& camera, ProjectedPoints* out);

/// The ground-truth 2D box of a 3D box (LiDAR frame): the bounding rectangle of the box after
/// clipping it to the near plane, intersected with the image. Empty optional when nothing is
/// visible.
std::optional<Box2D> ProjectBoxToImage(const Box3D& box_lidar, const PinholeCamera& camera,
                                       const FrustumConfig& config = {});

/// The 2D box of the projected 3D box before intersecting it with the image (clipped to the near
/// plane), for telling whether an object lies wholly inside the image.
std::optional<Box2D> ProjectBoxUnclipped(const Box3D& box_lidar, const PinholeCamera& camera,
                                         const FrustumConfig& config = {});

/// Indices of the points whose depth is at least `min_depth` and whose projection falls inside
/// `box`. `indices` is cleared first; its capacity is reused.
void CropFrustum(const ProjectedPoints& projected, const Box2D& box, const FrustumConfig& config,
                 std::vector<int>* indices);

}  // namespace frustum3d
