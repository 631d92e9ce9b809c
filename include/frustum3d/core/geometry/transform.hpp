#pragma once
// SE(3) helpers. Transforms are named by their frames: T_cam_lidar maps LiDAR points into the
// camera frame. Quaternions follow the nuScenes order (w, x, y, z).

#include <array>
#include <numbers>

#include "frustum3d/core/base/types.hpp"

namespace frustum3d {

/// Quaternion from nuScenes order (w, x, y, z), normalized. Throws std::invalid_argument for a
/// zero or non-finite quaternion.
Eigen::Quaterniond QuaternionFromWxyz(const std::array<double, 4>& wxyz);

/// (w, x, y, z) of a quaternion.
std::array<double, 4> QuaternionToWxyz(const Eigen::Quaterniond& q);

/// Rigid transform from a translation and a rotation.
Transform MakeTransform(const Eigen::Vector3d& translation, const Eigen::Quaterniond& rotation);

/// Quaternion of a pure rotation about +z by `yaw` radians.
Eigen::Quaterniond QuaternionFromYaw(double yaw);

/// Heading angle of the direction `linear * (cos yaw, sin yaw, 0)`, i.e. yaw after a change of
/// frame, measured in the x-y plane of the target frame.
double TransformYaw(const Eigen::Matrix3d& linear, double yaw);

/// Yaw (heading of the rotated +x axis in the x-y plane) of a rotation.
double YawOfRotation(const Eigen::Matrix3d& rotation);

/// Angle wrapped to (-pi, pi].
double WrapAngle(double angle);

}  // namespace frustum3d
