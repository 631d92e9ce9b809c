#pragma once
// Plain data types shared by every stage.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>

namespace frustum3d {

/// A point cloud as 3 x N floats (x, y, z in metres), in the frame named by its owner.
using Points = Eigen::Matrix3Xf;

/// A read-only view of a frame's points: binds to `Points` and to any 3 x N float block whose
/// coordinates of a point are adjacent (an (N, 3+) row-major array, e.g. numpy's) without a copy.
using PointsView = Eigen::Ref<const Points>;

/// A rigid (or, for KITTI's rectified camera, near-rigid affine) transform named `T_to_from`.
using Transform = Eigen::Affine3d;

/// An axis-aligned 2D box in pixels of the full-resolution image: [x1, y1, x2, y2].
struct Box2D {
    double x1 = 0.0;  ///< left   [px]
    double y1 = 0.0;  ///< top    [px]
    double x2 = 0.0;  ///< right  [px]
    double y2 = 0.0;  ///< bottom [px]

    double Width() const { return std::max(0.0, x2 - x1); }
    double Height() const { return std::max(0.0, y2 - y1); }
    double Area() const { return Width() * Height(); }
    bool Empty() const { return !(x2 > x1 && y2 > y1); }
    bool Contains(double u, double v) const { return u >= x1 && u <= x2 && v >= y1 && v <= y2; }
};

/// Intersection of two 2D boxes (may be empty).
inline Box2D Intersect(const Box2D& a, const Box2D& b) {
    return {std::max(a.x1, b.x1), std::max(a.y1, b.y1), std::min(a.x2, b.x2), std::min(a.y2, b.y2)};
}

/// Intersection over union of two 2D boxes; 0 when either is empty.
inline double Iou2D(const Box2D& a, const Box2D& b) {
    const double inter = Intersect(a, b).Area();
    const double uni = a.Area() + b.Area() - inter;
    return uni > 0.0 ? inter / uni : 0.0;
}

}  // namespace frustum3d
