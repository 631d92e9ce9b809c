#include "frustum3d/core/geometry/transform.hpp"

#include <cmath>
#include <stdexcept>

namespace frustum3d {

Eigen::Quaterniond QuaternionFromWxyz(const std::array<double, 4>& wxyz) {
    Eigen::Quaterniond q(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
    const double norm = q.norm();
    if (!std::isfinite(norm) || norm < 1e-12) {
        throw std::invalid_argument("quaternion (w, x, y, z) is zero or not finite");
    }
    q.coeffs() /= norm;
    return q;
}

std::array<double, 4> QuaternionToWxyz(const Eigen::Quaterniond& q) {
    return {q.w(), q.x(), q.y(), q.z()};
}

Transform MakeTransform(const Eigen::Vector3d& translation, const Eigen::Quaterniond& rotation) {
    Transform t = Transform::Identity();
    t.linear() = rotation.normalized().toRotationMatrix();
    t.translation() = translation;
    return t;
}

Eigen::Quaterniond QuaternionFromYaw(double yaw) {
    return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
}

double TransformYaw(const Eigen::Matrix3d& linear, double yaw) {
    const Eigen::Vector3d heading = linear * Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0.0);
    return WrapAngle(std::atan2(heading.y(), heading.x()));
}

double YawOfRotation(const Eigen::Matrix3d& rotation) {
    return WrapAngle(std::atan2(rotation(1, 0), rotation(0, 0)));
}

double WrapAngle(double angle) {
    constexpr double kTwoPi = 2.0 * std::numbers::pi;
    double wrapped = std::fmod(angle, kTwoPi);
    if (wrapped <= -std::numbers::pi) wrapped += kTwoPi;
    if (wrapped > std::numbers::pi) wrapped -= kTwoPi;
    return wrapped;
}

}  // namespace frustum3d
