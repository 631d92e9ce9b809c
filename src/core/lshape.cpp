#include "frustum3d/core/lshape.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace frustum3d {

Eigen::Vector2d AmodalCentre(const BevRectangle& rect, const Eigen::Vector2d& sensor,
                             double prior_length, double prior_width) {
    if (!rect.valid) return rect.center;
    const Eigen::Vector2d along(std::cos(rect.heading), std::sin(rect.heading));
    const Eigen::Vector2d across(-along.y(), along.x());
    const Eigen::Vector2d away = rect.center - sensor;
    Eigen::Vector2d centre = rect.center;
    const double grow_length = std::max(0.0, prior_length - rect.length);
    const double grow_width = std::max(0.0, prior_width - rect.width);
    centre += 0.5 * grow_length * (away.dot(along) >= 0.0 ? 1.0 : -1.0) * along;
    centre += 0.5 * grow_width * (away.dot(across) >= 0.0 ? 1.0 : -1.0) * across;
    return centre;
}

BevRectangle FitLShape(const Points& cluster, const LShapeConfig& config) {
    BevRectangle rect;
    const Eigen::Index n = cluster.cols();
    if (n < 2) return rect;
    const Eigen::Index stride =
        std::max<Eigen::Index>(1, (n + config.max_points - 1) / std::max(1, config.max_points));
    std::vector<Eigen::Vector2d> xy;
    for (Eigen::Index i = 0; i < n; i += stride)
        xy.push_back(cluster.col(i).head<2>().cast<double>());
    const int steps = std::max(1, config.angle_steps);
    const double d0 = std::max(1e-6, config.min_distance);
    std::vector<double> c1(xy.size()), c2(xy.size());
    double best_score = -1.0, best_angle = 0.0;
    for (int k = 0; k < steps; ++k) {
        const double angle = 0.5 * std::numbers::pi * k / steps;
        const Eigen::Vector2d e1(std::cos(angle), std::sin(angle)), e2(-e1.y(), e1.x());
        for (size_t i = 0; i < xy.size(); ++i) {
            c1[i] = xy[i].dot(e1);
            c2[i] = xy[i].dot(e2);
        }
        const auto [min1, max1] = std::minmax_element(c1.begin(), c1.end());
        const auto [min2, max2] = std::minmax_element(c2.begin(), c2.end());
        double score = 0.0;
        for (size_t i = 0; i < xy.size(); ++i) {
            // Distance to the nearer of the two edges along each axis, then to the nearest edge.
            const double d1 = std::min(*max1 - c1[i], c1[i] - *min1);
            const double d2 = std::min(*max2 - c2[i], c2[i] - *min2);
            score += 1.0 / std::max(std::min(d1, d2), d0);
        }
        if (score > best_score) {
            best_score = score;
            best_angle = angle;
        }
    }
    const Eigen::Vector2d e1(std::cos(best_angle), std::sin(best_angle)), e2(-e1.y(), e1.x());
    // The extent over every point (not only the subsample).
    double lo1 = std::numeric_limits<double>::infinity(), hi1 = -lo1, lo2 = lo1, hi2 = -lo1;
    for (Eigen::Index i = 0; i < n; ++i) {
        const Eigen::Vector2d p = cluster.col(i).head<2>().cast<double>();
        lo1 = std::min(lo1, p.dot(e1));
        hi1 = std::max(hi1, p.dot(e1));
        lo2 = std::min(lo2, p.dot(e2));
        hi2 = std::max(hi2, p.dot(e2));
    }
    rect.center = 0.5 * (lo1 + hi1) * e1 + 0.5 * (lo2 + hi2) * e2;
    const double extent1 = hi1 - lo1, extent2 = hi2 - lo2;
    if (extent1 >= extent2) {
        rect.heading = best_angle;
        rect.length = extent1;
        rect.width = extent2;
    } else {
        rect.heading = best_angle + 0.5 * std::numbers::pi;
        rect.length = extent2;
        rect.width = extent1;
    }
    if (rect.heading >= std::numbers::pi) rect.heading -= std::numbers::pi;
    rect.valid = true;
    return rect;
}

}  // namespace frustum3d
