#pragma once
// Oriented 3D boxes: corners, point containment, exact rotated BEV and 3D IoU, nuScenes errors.
//
// Convention: centre (x, y, z) of the box, size (w, l, h) [m] with l along the heading, w across
// it and h along +z; yaw = angle of the heading from +x towards +y, in (-pi, pi].

#include <array>
#include <vector>

#include "frustum3d/core/base/types.hpp"

namespace frustum3d {

struct Box3D {
    Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< box centre [m]
    double w = 0.0;                                    ///< width, across the heading [m]
    double l = 0.0;                                    ///< length, along the heading [m]
    double h = 0.0;                                    ///< height, along +z [m]
    double yaw = 0.0;                                  ///< heading from +x towards +y [rad]

    double Volume() const { return w * l * h; }
    double Bottom() const { return center.z() - 0.5 * h; }
    double Top() const { return center.z() + 0.5 * h; }
};

/// The 8 corners. Indices 0-3 are the bottom face, 4-7 the top face, in the same order:
/// front-left, rear-left, rear-right, front-right ("front" = +heading, "left" = +w side), so that
/// corner i + 4 is above corner i and the bottom face is counter-clockwise seen from above.
std::array<Eigen::Vector3d, 8> BoxCorners(const Box3D& box);

/// The 4 bird's-eye-view corners (x, y), counter-clockwise.
std::array<Eigen::Vector2d, 4> BevCorners(const Box3D& box);

/// Whether a point lies inside the box (closed, with an optional margin [m] on every side).
bool BoxContains(const Box3D& box, const Eigen::Vector3d& point, double margin = 0.0);

/// Number of points of a cloud inside the box.
int CountPointsInBox(const PointsView& points, const Box3D& box);

/// Area of a simple polygon (shoelace formula, positive for counter-clockwise).
double PolygonArea(const std::vector<Eigen::Vector2d>& polygon);

/// Intersection of two convex polygons given counter-clockwise (Sutherland-Hodgman clipping).
std::vector<Eigen::Vector2d> ClipConvexPolygon(const std::vector<Eigen::Vector2d>& subject,
                                               const std::vector<Eigen::Vector2d>& clip);

/// Exact area of the intersection of the two boxes' BEV rectangles [m^2].
double BevIntersectionArea(const Box3D& a, const Box3D& b);

/// Rotated bird's-eye-view IoU.
double BevIou(const Box3D& a, const Box3D& b);

/// Exact 3D IoU of two yaw-rotated boxes (BEV intersection x vertical overlap).
double Iou3D(const Box3D& a, const Box3D& b);

/// nuScenes' aligned-size IoU: IoU after aligning centres and headings (ASE = 1 - this).
double AlignedSizeIou(const Box3D& a, const Box3D& b);

/// |yaw_a - yaw_b| wrapped to [0, pi] (nuScenes AOE for one pair).
double HeadingDifference(double yaw_a, double yaw_b);

/// Heading difference modulo pi, in [0, pi/2]: for methods that cannot tell front from back.
double HeadingDifferenceModPi(double yaw_a, double yaw_b);

/// The axis of a heading: the angle modulo pi, in [0, pi).
double AxisAngle(double yaw);

/// Whether every field of the box is finite and its sizes are positive.
bool IsValidBox(const Box3D& box);

}  // namespace frustum3d
