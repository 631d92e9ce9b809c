#include "frustum3d/core/geometry/box_fit.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace frustum3d {

void FootprintOf(const Points& cluster, BevFootprint* footprint) {
    const Eigen::Index n = cluster.cols();
    const Eigen::Index kept = std::min<Eigen::Index>(n, kMaxFootprintPoints);
    footprint->resize(2, kept);
    for (Eigen::Index k = 0; k < kept; ++k) {
        // Evenly spread over the cluster: LiDAR points come ring by ring.
        const Eigen::Index i = k * n / kept;
        footprint->col(k) = cluster.col(i).head<2>();
    }
}

namespace {

// The shifts t of an interval [low, high] for which p - t u lies in [-half, half] on one box axis;
// false when none does.
bool AxisInterval(double p, double u, double half, double* low, double* high) {
    if (std::abs(u) < 1e-12) {
        if (std::abs(p) > half) return false;
        return true;  // every shift keeps this axis inside
    }
    const double a = (p - half) / u;
    const double b = (p + half) / u;
    *low = std::max(*low, std::min(a, b));
    *high = std::min(*high, std::max(a, b));
    return *low <= *high;
}

}  // namespace

Box3D FitBoxToFootprint(const Box3D& box, const BevFootprint& footprint,
                        const BoxFitConfig& config) {
    const Eigen::Index n = footprint.cols();
    const Eigen::Vector2d centre = box.center.head<2>();
    const double range = centre.norm();
    if (!(config.min_share > 0.0) || n == 0 || !(range > 1e-6) || !std::isfinite(range)) {
        return box;
    }
    const double margin = config.margin > 0.0 ? config.margin : 0.0;
    const double half_length = 0.5 * box.l + margin;
    const double half_width = 0.5 * box.w + margin;
    const Eigen::Vector2d ray = centre / range;
    const Eigen::Vector2d along(std::cos(box.yaw), std::sin(box.yaw));
    const Eigen::Vector2d across(-along.y(), along.x());
    const double ray_along = ray.dot(along);
    const double ray_across = ray.dot(across);

    // Each point is inside for one interval of shifts (the rectangle is convex): collect them.
    std::array<double, kMaxFootprintPoints> lows;
    std::array<double, kMaxFootprintPoints> highs;
    size_t intervals = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
        const Eigen::Vector2d d = footprint.col(i).cast<double>() - centre;
        double low = -std::numeric_limits<double>::infinity();
        double high = std::numeric_limits<double>::infinity();
        if (!AxisInterval(d.dot(along), ray_along, half_length, &low, &high)) continue;
        if (!AxisInterval(d.dot(across), ray_across, half_width, &low, &high)) continue;
        lows[intervals] = low;
        highs[intervals] = high;
        ++intervals;
    }
    const size_t needed = size_t(std::ceil(std::min(config.min_share, 1.0) * double(n) - 1e-9));
    if (intervals < needed) return box;
    std::sort(lows.begin(), lows.begin() + intervals);
    std::sort(highs.begin(), highs.begin() + intervals);
    // Points inside after a shift t: intervals begun (low <= t) minus those ended (high < t).
    auto inside = [&](double t) {
        const auto begun = std::upper_bound(lows.begin(), lows.begin() + intervals, t);
        const auto ended = std::lower_bound(highs.begin(), highs.begin() + intervals, t);
        return size_t(begun - lows.begin()) - size_t(ended - highs.begin());
    };
    if (inside(0.0) >= needed) return box;
    // A run of shifts that holds enough points begins at some low and ends at some high: the
    // smallest shift is one of those ends.
    double best = std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < intervals; ++k) {
        for (const double t : {lows[k], highs[k]}) {
            if (std::isfinite(t) && std::abs(t) < std::abs(best) && inside(t) >= needed) best = t;
        }
    }
    if (!std::isfinite(best)) return box;
    Box3D out = box;
    out.center.head<2>() += best * ray;
    return out;
}

}  // namespace frustum3d
