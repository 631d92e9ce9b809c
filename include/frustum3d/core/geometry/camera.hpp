#pragma once
// Pinhole camera model: intrinsics K and the extrinsic T_cam_lidar.

#include "frustum3d/core/base/types.hpp"

namespace frustum3d {

/// A pinhole camera (no distortion) seen from the LiDAR frame.
struct PinholeCamera {
    Eigen::Matrix3d K = Eigen::Matrix3d::Identity();  ///< intrinsics [px]
    Transform T_cam_lidar = Transform::Identity();    ///< LiDAR frame -> camera frame (z forward)
    int width = 0;                                    ///< image width [px]
    int height = 0;                                   ///< image height [px]

    /// The full image as a 2D box.
    Box2D ImageBox() const { return {0.0, 0.0, double(width), double(height)}; }
};

/// Pixel coordinates of a camera-frame point (no depth check; the caller ensures z > 0).
inline Eigen::Vector2d ProjectCameraPoint(const Eigen::Matrix3d& K, const Eigen::Vector3d& p_cam) {
    const Eigen::Vector3d uvw = K * p_cam;
    return {uvw.x() / uvw.z(), uvw.y() / uvw.z()};
}

/// The largest magnitude ValidateCamera accepts in K [px].
inline constexpr double kMaxIntrinsic = 1e6;

/// Throws std::invalid_argument when the camera cannot project (non-finite or singular K, an
/// entry of K beyond kMaxIntrinsic, an image of non-positive size, a non-finite transform).
/// `what` names the source in the message.
void ValidateCamera(const PinholeCamera& camera, const char* what);

}  // namespace frustum3d
