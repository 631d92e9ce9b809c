#pragma once
// The object frame (ObjectFrame::kObject): each frustum seen along its own ray, with heights from
// the ground, so that one car looks the same at every bearing and mounting height.

#include <vector>

#include "frustum3d/core/base/types.hpp"
#include "frustum3d/core/geometry/box3d.hpp"
#include "frustum3d/core/geometry/frustum.hpp"
#include "frustum3d/core/geometry/ground_plane.hpp"
#include "frustum3d/core/geometry/transform.hpp"

namespace frustum3d {

/// LiDAR -> object frame for a frustum: a rotation about the LiDAR z axis that turns the axis's
/// bearing to +x, and a shift along z that puts the ground plane's height at the sensor to 0
/// (no shift when the plane is invalid).
Transform ObjectFrameOf(const FrustumAxis& axis, const GroundPlane& plane);

/// A box moved by a transform that rotates about z only (and translates).
Box3D TransformBox(const Transform& T, const Box3D& box);

/// The median depth along the axis of the points `indices`: where a frustum's points mostly
/// are (0 for none). `scratch` is reused.
double MedianDepth(const PointsView& points, const std::vector<int>& indices,
                   const FrustumAxis& axis, std::vector<double>* scratch);

}  // namespace frustum3d
