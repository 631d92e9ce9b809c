#include "frustum3d/core/geometry/box3d.hpp"

#include <cmath>
#include <numbers>

#include "frustum3d/core/geometry/transform.hpp"

namespace frustum3d {
namespace {

// Corner signs in the box frame (x along the heading, y to its left), counter-clockwise from above.
constexpr double kCornerSignX[4] = {+1.0, -1.0, -1.0, +1.0};
constexpr double kCornerSignY[4] = {+1.0, +1.0, -1.0, -1.0};

// Positive when p is to the left of the directed line a -> b.
double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
    return (b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x());
}

}  // namespace

std::array<Eigen::Vector2d, 4> BevCorners(const Box3D& box) {
    const double c = std::cos(box.yaw);
    const double s = std::sin(box.yaw);
    std::array<Eigen::Vector2d, 4> corners;
    for (int i = 0; i < 4; ++i) {
        const double lx = 0.5 * box.l * kCornerSignX[i];
        const double ly = 0.5 * box.w * kCornerSignY[i];
        corners[i] = {box.center.x() + c * lx - s * ly, box.center.y() + s * lx + c * ly};
    }
    return corners;
}

std::array<Eigen::Vector3d, 8> BoxCorners(const Box3D& box) {
    const auto bev = BevCorners(box);
    std::array<Eigen::Vector3d, 8> corners;
    for (int i = 0; i < 4; ++i) {
        corners[i] = {bev[i].x(), bev[i].y(), box.Bottom()};
        corners[i + 4] = {bev[i].x(), bev[i].y(), box.Top()};
    }
    return corners;
}

bool BoxContains(const Box3D& box, const Eigen::Vector3d& point, double margin) {
    const Eigen::Vector3d d = point - box.center;
    const double c = std::cos(box.yaw);
    const double s = std::sin(box.yaw);
    const double along = c * d.x() + s * d.y();
    const double across = -s * d.x() + c * d.y();
    return std::abs(along) <= 0.5 * box.l + margin && std::abs(across) <= 0.5 * box.w + margin &&
           std::abs(d.z()) <= 0.5 * box.h + margin;
}

int CountPointsInBox(const PointsView& points, const Box3D& box) {
    // Single precision in the box frame: the same test as BoxContains, vectorizable.
    const float c = float(std::cos(box.yaw));
    const float s = float(std::sin(box.yaw));
    const float cx = float(box.center.x()), cy = float(box.center.y()), cz = float(box.center.z());
    const float half_l = float(0.5 * box.l), half_w = float(0.5 * box.w),
                half_h = float(0.5 * box.h);
    int count = 0;
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
        const float dx = points(0, i) - cx;
        const float dy = points(1, i) - cy;
        const float dz = points(2, i) - cz;
        const float along = c * dx + s * dy;
        const float across = -s * dx + c * dy;
        count += int(std::abs(along) <= half_l) & int(std::abs(across) <= half_w) &
                 int(std::abs(dz) <= half_h);
    }
    return count;
}

double PolygonArea(const std::vector<Eigen::Vector2d>& polygon) {
    double twice_area = 0.0;
    for (size_t i = 0, n = polygon.size(); i < n; ++i) {
        const auto& a = polygon[i];
        const auto& b = polygon[(i + 1) % n];
        twice_area += a.x() * b.y() - b.x() * a.y();
    }
    return 0.5 * twice_area;
}

std::vector<Eigen::Vector2d> ClipConvexPolygon(const std::vector<Eigen::Vector2d>& subject,
                                               const std::vector<Eigen::Vector2d>& clip) {
    std::vector<Eigen::Vector2d> output = subject;
    std::vector<Eigen::Vector2d> input;
    for (size_t e = 0, n = clip.size(); e < n && !output.empty(); ++e) {
        const Eigen::Vector2d& a = clip[e];
        const Eigen::Vector2d& b = clip[(e + 1) % n];
        input.swap(output);
        output.clear();
        for (size_t i = 0, m = input.size(); i < m; ++i) {
            const Eigen::Vector2d& p = input[i];
            const Eigen::Vector2d& q = input[(i + 1) % m];
            const double dp = Cross(a, b, p);
            const double dq = Cross(a, b, q);
            if (dp >= 0.0) output.push_back(p);
            if ((dp >= 0.0) != (dq >= 0.0)) {
                // The edge p -> q crosses the clip line: add the crossing point.
                const double t = dp / (dp - dq);
                output.push_back(p + t * (q - p));
            }
        }
    }
    return output;
}

double BevIntersectionArea(const Box3D& a, const Box3D& b) {
    const auto ca = BevCorners(a);
    const auto cb = BevCorners(b);
    const std::vector<Eigen::Vector2d> pa(ca.begin(), ca.end());
    const std::vector<Eigen::Vector2d> pb(cb.begin(), cb.end());
    const auto clipped = ClipConvexPolygon(pa, pb);
    return clipped.size() < 3 ? 0.0 : std::max(0.0, PolygonArea(clipped));
}

double BevIou(const Box3D& a, const Box3D& b) {
    const double inter = BevIntersectionArea(a, b);
    const double uni = a.w * a.l + b.w * b.l - inter;
    return uni > 0.0 ? std::clamp(inter / uni, 0.0, 1.0) : 0.0;
}

double Iou3D(const Box3D& a, const Box3D& b) {
    const double overlap_z = std::min(a.Top(), b.Top()) - std::max(a.Bottom(), b.Bottom());
    if (overlap_z <= 0.0) return 0.0;
    const double inter = BevIntersectionArea(a, b) * overlap_z;
    const double uni = a.Volume() + b.Volume() - inter;
    return uni > 0.0 ? std::clamp(inter / uni, 0.0, 1.0) : 0.0;
}

double AlignedSizeIou(const Box3D& a, const Box3D& b) {
    const double inter = std::min(a.w, b.w) * std::min(a.l, b.l) * std::min(a.h, b.h);
    const double uni = a.Volume() + b.Volume() - inter;
    return uni > 0.0 ? inter / uni : 0.0;
}

double HeadingDifference(double yaw_a, double yaw_b) { return std::abs(WrapAngle(yaw_a - yaw_b)); }

double HeadingDifferenceModPi(double yaw_a, double yaw_b) {
    const double d = HeadingDifference(yaw_a, yaw_b);
    return std::min(d, std::numbers::pi - d);
}

double AxisAngle(double yaw) {
    double a = std::fmod(yaw, std::numbers::pi);
    if (a < 0.0) a += std::numbers::pi;
    return a >= std::numbers::pi ? 0.0 : a;
}

bool IsValidBox(const Box3D& box) {
    return box.center.allFinite() && std::isfinite(box.yaw) && std::isfinite(box.w) &&
           std::isfinite(box.l) && std::isfinite(box.h) && box.w > 0.0 && box.l > 0.0 &&
           box.h > 0.0;
}

}  // namespace frustum3d
