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
    /// A box side on the image border (within kImageBorderMargin) is cut by it, while the LiDAR
    /// sees on: the crop moves that side out by this many box heights (horizontally; half as
    /// many vertically), so a truncated car keeps its hidden part [box heights] (0 = off: the
    /// default and the paper; 1.0 gained 0.013 IoU on validation, within its noise, and lost
    /// 0.004 on the time split's test part, docs/ACCURACY.md).
    double truncated_extension = 0.0;
};

/// A box side this near an image border is taken as cut by it [px].
inline constexpr double kImageBorderMargin = 2.0;

/// The region CropFrustum should take for a proposal: the box itself, with the sides that touch
/// the image border moved out by FrustumConfig::truncated_extension.
Box2D CropRegionOf(const Box2D& box, int image_width, int image_height,
                   const FrustumConfig& config);

/// How far beyond the image a crop may reach [px]: a proposal a little outside the image, plus
/// the truncated-box extension (FrustumConfig::truncated_extension image heights at most).
inline constexpr double kCropWindowMargin = 64.0;
double CropWindowMargin(const PinholeCamera& camera, const FrustumConfig& config);

/// Width of a column of the crop index [px] (a power of two; 256 or so columns keep the counting
/// sort's counters in L1 cache).
inline constexpr float kIndexColumnWidth = 8.0f;

/// The LiDAR points of a frame in one camera: pixel coordinates and depth, computed once per camera
/// and frame so that many proposals can crop from it cheaply, and an index of the points in front
/// of the camera by image column, so that a crop reads only the columns of its box.
struct ProjectedPoints {
    std::vector<float> u;      ///< column [px], per point of the cloud (meaningful where depth > 0)
    std::vector<float> v;      ///< row [px]
    std::vector<float> depth;  ///< z in the camera frame [m]; <= 0 behind the camera
    /// The crop index: points with depth > 0 projecting into `window`, grouped by column (column
    /// c holds u in [window.x1 + c w, window.x1 + (c + 1) w), w = kIndexColumnWidth), in point
    /// order within a column.
    Box2D window;
    std::vector<int> by_column;
    std::vector<int> column_start;  ///< column c is by_column[column_start[c], column_start[c+1])
};

/// Projects every point into the camera (points behind the camera get depth <= 0 and placeholder
/// pixels, non-finite on the camera plane itself) and indexes
/// those in front whose projection falls in the image grown by `margin` pixels.
void ProjectPoints(const Points& points_lidar, const PinholeCamera& camera, ProjectedPoints* out,
                   double margin = kCropWindowMargin);

/// The ground-truth 2D box of a 3D box (LiDAR frame): the bounding rectangle of the box after
/// clipping it to the near plane, intersected with the image. Empty optional when nothing is
/// visible.
std::optional<Box2D> ProjectBoxToImage(const Box3D& box_lidar, const PinholeCamera& camera,
                                       const FrustumConfig& config = {});

/// The 2D box of the projected 3D box before intersecting it with the image (clipped to the near
/// plane), for telling whether an object lies wholly inside the image.
std::optional<Box2D> ProjectBoxUnclipped(const Box3D& box_lidar, const PinholeCamera& camera,
                                         const FrustumConfig& config = {});

/// Indices (ascending) of the points whose depth is at least `min_depth` (and > 0) and whose
/// projection falls inside `box`; the part of `box` beyond the projection's window holds none.
/// `indices` is cleared first; its capacity is reused.
void CropFrustum(const ProjectedPoints& projected, const Box2D& box, const FrustumConfig& config,
                 std::vector<int>* indices);

}  // namespace frustum3d
