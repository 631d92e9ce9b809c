#include "frustum3d/core/geometry/projection_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace frustum3d {
namespace {

// A corner this near the camera plane (or behind it) does not project [m].
constexpr double kMinCameraDepth = 0.1;

}  // namespace

void CheckProjectionFitConfig(const ProjectionFitConfig& config) {
    if (config.max_points < 0 || !(config.search > 0.0) || !(config.step > 0.0) ||
        !std::isfinite(config.search) || !std::isfinite(config.step) ||
        config.search / config.step > 1e5) {
        throw std::invalid_argument(
            "detector: projection_fit needs max_points >= 0, finite search and step > 0, and at "
            "most 1e5 steps");
    }
}

double ProjectionMismatch(const Box3D& box, const ProposalView& view) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    double left = kInf, right = -kInf, top = kInf, bottom = -kInf;
    for (const Eigen::Vector3d& corner : BoxCorners(box)) {
        const Eigen::Vector3d p = view.T_cam_object * corner;
        if (!(p.z() > kMinCameraDepth)) return kInf;
        const double x = p.x() / p.z(), y = p.y() / p.z();
        left = std::min(left, x);
        right = std::max(right, x);
        top = std::min(top, y);
        bottom = std::max(bottom, y);
    }
    double cost = 0.0;
    int sides = 0;
    auto side = [&](bool cut, double predicted, double observed) {
        if (cut) return;
        cost += (predicted - observed) * (predicted - observed);
        ++sides;
    };
    side(view.cut_left, left, view.box.x1);
    side(view.cut_right, right, view.box.x2);
    side(view.cut_top, top, view.box.y1);
    side(view.cut_bottom, bottom, view.box.y2);
    return sides > 0 ? cost : kInf;
}

Box3D FitBoxToProposal(const Box3D& box, const ProposalView& view,
                       const ProjectionFitConfig& config) {
    const Eigen::Vector2d centre = box.center.head<2>();
    const double range = centre.norm();
    if (!view.valid || !(range > 1e-6) || !std::isfinite(range)) return box;
    const Eigen::Vector2d ray = centre / range;
    Box3D moved = box;
    auto mismatch_at = [&](double shift) {
        if (range + shift <= kMinCameraDepth) return std::numeric_limits<double>::infinity();
        moved.center.head<2>() = centre + shift * ray;
        return ProjectionMismatch(moved, view);
    };
    double best_shift = 0.0, best = mismatch_at(0.0);
    const int steps = int(std::floor(config.search / config.step));
    for (int k = -steps; k <= steps; ++k) {
        const double shift = k * config.step;
        const double cost = mismatch_at(shift);
        if (cost < best) {
            best = cost;
            best_shift = shift;
        }
    }
    // A tenth of the step about the best: the grid's rounding is a tenth of its error.
    const double coarse = best_shift;
    for (int k = -10; k <= 10; ++k) {
        const double shift = coarse + 0.1 * k * config.step;
        if (std::abs(shift) > config.search) continue;
        const double cost = mismatch_at(shift);
        if (cost < best) {
            best = cost;
            best_shift = shift;
        }
    }
    if (!std::isfinite(best)) return box;
    Box3D out = box;
    out.center.head<2>() = centre + best_shift * ray;
    return out;
}

}  // namespace frustum3d
