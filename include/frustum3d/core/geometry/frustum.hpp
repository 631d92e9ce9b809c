#pragma once
// Frustum proposals: the 2D box of a 3D box in an image, and the LiDAR points that project inside a
// 2D box.

#include <optional>
#include <vector>

#include "frustum3d/core/geometry/box3d.hpp"
#include "frustum3d/core/geometry/camera.hpp"

namespace frustum3d {

/// The frustum's central ray in the LiDAR frame: from the camera centre through the 2D box centre.
struct FrustumAxis {
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();      ///< camera centre [m]
    Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  ///< unit direction
};

/// The axis of the frustum of `box` (the back-projection of its centre through K). Throws
/// std::invalid_argument for a camera that fails ValidateCamera.
FrustumAxis FrustumAxisOf(const PinholeCamera& camera, const Box2D& box);

struct FrustumConfig {
    double min_depth = 0.1;  ///< points nearer than this to the image plane are left out [m]
    double near_plane =
        0.1;  ///< ground-truth boxes are clipped to z_cam >= this before projecting [m]
};

/// A box side this near an image border is taken as cut by it [px].
inline constexpr double kImageBorderMargin = 2.0;

/// Which sides of a 2D box the image's border cuts (within kImageBorderMargin): the object goes
/// on beyond them.
struct BorderCuts {
    bool left = false, top = false, right = false, bottom = false;
    bool any() const { return left || top || right || bottom; }
};
inline BorderCuts BorderCutsOf(const Box2D& box, int image_width, int image_height) {
    return {box.x1 <= kImageBorderMargin, box.y1 <= kImageBorderMargin,
            box.x2 >= image_width - kImageBorderMargin,
            box.y2 >= image_height - kImageBorderMargin};
}

/// How far beyond the image the crop index reaches [px]: a proposal may lie a little outside the
/// image.
inline constexpr double kCropWindowMargin = 64.0;

/// Width of a column of the crop index [px] (a power of two; 256 or so columns keep the counting
/// sort's counters in L1 cache).
inline constexpr float kIndexColumnWidth = 8.0f;

/// Consecutive points per block of PointBlocks. A spinning LiDAR's sweep is stored in firing
/// order, so 32 consecutive points span about 5 degrees of azimuth (KITTI, PandaSet).
inline constexpr int kPointBlockSize = 32;

/// The axis-aligned bounds of each run of kPointBlockSize consecutive points (the last run may be
/// shorter), computed once per frame so that each camera's projection skips the runs that cannot
/// reach its image. Non-finite coordinates are left out of the bounds.
struct PointBlocks {
    std::vector<float> bounds;  ///< 6 per block: min x, y, z, max x, y, z [m]
    size_t points = 0;          ///< the cloud's point count they were computed for
};
void ComputePointBlocks(const PointsView& points, PointBlocks* blocks);

/// The LiDAR points of a frame in one camera, indexed by image column so that a crop reads only
/// the columns of its box: computed once per camera and frame, shared by its proposals.
struct ProjectedPoints {
    /// The projection in single precision, as the index computes it: [u w, v w, w] = P [x; 1]
    /// (P = K [R | t]) and depth = D [x; 1] (D = row 2 of [R | t]).
    Eigen::Matrix<float, 3, 4> P = Eigen::Matrix<float, 3, 4>::Zero();
    Eigen::Matrix<float, 1, 4> D = Eigen::Matrix<float, 1, 4>::Zero();
    /// The crop index: points with depth > 0 projecting into `window`, grouped by column (column
    /// c holds u in [window.x1 + c w, window.x1 + (c + 1) w), w = kIndexColumnWidth), in point
    /// order within a column.
    Box2D window;
    std::vector<int> by_column;     ///< point indices into the cloud
    std::vector<int> column_start;  ///< column c is by_column[column_start[c], column_start[c+1])
    std::vector<float> u;           ///< column [px] of each by_column entry
    std::vector<float> v;           ///< row [px] of each entry
    std::vector<float> depth;       ///< camera-frame z [m] of each entry

    /// Pixel coordinates and depth of any point (LiDAR frame), with the index's arithmetic.
    void Project(const float* xyz, float* u_out, float* v_out, float* depth_out) const {
        const float inv_w =
            1.0f / (P(2, 0) * xyz[0] + P(2, 1) * xyz[1] + P(2, 2) * xyz[2] + P(2, 3));
        *u_out = (P(0, 0) * xyz[0] + P(0, 1) * xyz[1] + P(0, 2) * xyz[2] + P(0, 3)) * inv_w;
        *v_out = (P(1, 0) * xyz[0] + P(1, 1) * xyz[1] + P(1, 2) * xyz[2] + P(1, 3)) * inv_w;
        *depth_out = D(0) * xyz[0] + D(1) * xyz[1] + D(2) * xyz[2] + D(3);
    }
};

/// Projects the points into the camera and indexes those in front (depth > 0) whose projection
/// falls in the image grown by `margin` pixels. `blocks` (ComputePointBlocks of the same cloud)
/// lets it skip runs of points that cannot project into that window (a conservative test with
/// 2 px and 1 mm to spare, so the index is that of projecting every point); without it, every
/// point is projected. A point behind the camera gets a placeholder, non-finite on the camera
/// plane itself. Throws std::invalid_argument for blocks of another cloud size.
void ProjectPoints(const PointsView& points_lidar, const PinholeCamera& camera,
                   ProjectedPoints* out, double margin = kCropWindowMargin,
                   const PointBlocks* blocks = nullptr);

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
