// SE(3) helpers: nuScenes quaternion order, yaw under frame changes, angle wrapping.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "frustum3d/core/geometry/transform.hpp"

namespace frustum3d {
namespace {

TEST(Transform, QuaternionUsesWxyzOrderAndNormalizes) {
    // 90 degrees about z in nuScenes order (w, x, y, z).
    const double h = std::sqrt(0.5);
    const auto q = QuaternionFromWxyz({2 * h, 0, 0, 2 * h});  // not unit: normalized
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
    const Eigen::Vector3d x = q * Eigen::Vector3d::UnitX();
    EXPECT_TRUE(x.isApprox(Eigen::Vector3d::UnitY(), 1e-12));
    const auto wxyz = QuaternionToWxyz(q);
    EXPECT_NEAR(wxyz[0], h, 1e-15);
    EXPECT_NEAR(wxyz[3], h, 1e-15);
    EXPECT_THROW(QuaternionFromWxyz({0, 0, 0, 0}), std::invalid_argument);
    EXPECT_THROW(QuaternionFromWxyz({std::nan(""), 0, 0, 1}), std::invalid_argument);
}

TEST(Transform, ComposesAndInvertsByFrameNames) {
    const Transform T_ego_lidar = MakeTransform({1, 0, 2}, QuaternionFromYaw(std::numbers::pi / 2));
    const Transform T_global_ego = MakeTransform({100, 50, 0}, QuaternionFromYaw(0.3));
    const Transform T_global_lidar = T_global_ego * T_ego_lidar;
    const Eigen::Vector3d p_lidar(3, 4, 5);
    const Eigen::Vector3d p_global = T_global_lidar * p_lidar;
    EXPECT_TRUE((T_global_lidar.inverse() * p_global).isApprox(p_lidar, 1e-12));
    // Lidar +x is ego +y after a 90 degree yaw, so (3, 4, 5) lands at (1 - 4, 3, 7) in ego.
    EXPECT_TRUE((T_ego_lidar * p_lidar).isApprox(Eigen::Vector3d(-3, 3, 7), 1e-12));
}

TEST(Transform, YawFollowsTheFrameChange) {
    const Eigen::Matrix3d R = QuaternionFromYaw(0.5).toRotationMatrix();
    EXPECT_NEAR(TransformYaw(R, 0.25), 0.75, 1e-12);
    EXPECT_NEAR(YawOfRotation(R), 0.5, 1e-12);
    EXPECT_NEAR(TransformYaw(R, std::numbers::pi), WrapAngle(std::numbers::pi + 0.5), 1e-12);
    // A small roll does not change the heading of a direction in the x-y plane much.
    const Eigen::Matrix3d roll =
        Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitX()).toRotationMatrix();
    EXPECT_NEAR(TransformYaw(roll, 0.0), 0.0, 1e-12);
}

TEST(Transform, WrapAngleIsHalfOpen) {
    EXPECT_DOUBLE_EQ(WrapAngle(std::numbers::pi), std::numbers::pi);
    EXPECT_DOUBLE_EQ(WrapAngle(-std::numbers::pi), std::numbers::pi);
    EXPECT_NEAR(WrapAngle(3 * std::numbers::pi / 2), -std::numbers::pi / 2, 1e-12);
    EXPECT_NEAR(WrapAngle(-7.0), -7.0 + 2 * std::numbers::pi, 1e-12);
    EXPECT_DOUBLE_EQ(WrapAngle(0.0), 0.0);
}

}  // namespace
}  // namespace frustum3d
