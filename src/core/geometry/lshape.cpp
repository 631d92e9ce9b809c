#include "frustum3d/core/geometry/lshape.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

namespace frustum3d {
namespace {

// The searched points' coordinates along the two edges of one orientation.
struct Projection {
    std::array<double, kMaxLShapePoints> c1, c2;
    double min1 = 0.0, max1 = 0.0, min2 = 0.0, max2 = 0.0;

    void Of(const std::array<Eigen::Vector2d, kMaxLShapePoints>& xy, int n, double angle) {
        const Eigen::Vector2d e1(std::cos(angle), std::sin(angle)), e2(-e1.y(), e1.x());
        min1 = min2 = std::numeric_limits<double>::infinity();
        max1 = max2 = -min1;
        for (int i = 0; i < n; ++i) {
            c1[size_t(i)] = xy[size_t(i)].dot(e1);
            c2[size_t(i)] = xy[size_t(i)].dot(e2);
            min1 = std::min(min1, c1[size_t(i)]);
            max1 = std::max(max1, c1[size_t(i)]);
            min2 = std::min(min2, c2[size_t(i)]);
            max2 = std::max(max2, c2[size_t(i)]);
        }
    }
    // Distances of point i to the nearer edge across axis 1 and across axis 2.
    double D1(int i) const { return std::min(max1 - c1[size_t(i)], c1[size_t(i)] - min1); }
    double D2(int i) const { return std::min(max2 - c2[size_t(i)], c2[size_t(i)] - min2); }
};

// The criterion as a cost (lower is better, >= 0).
double CostOf(const Projection& p, int n, const LShapeConfig& config) {
    using Criterion = LShapeConfig::Criterion;
    switch (config.criterion) {
        case Criterion::kArea:
            return (p.max1 - p.min1) * (p.max2 - p.min2);
        case Criterion::kCloseness: {
            const double d0 = std::max(1e-6, config.min_distance);
            double score = 0.0;
            for (int i = 0; i < n; ++i) score += 1.0 / std::max(std::min(p.D1(i), p.D2(i)), d0);
            return 1.0 / score;
        }
        case Criterion::kVariance:
            break;
    }
    // Zhang et al.: the points split by their nearer edge; the variances of the two groups'
    // distances to it, summed.
    double sum[2] = {0.0, 0.0}, squares[2] = {0.0, 0.0};
    int count[2] = {0, 0};
    for (int i = 0; i < n; ++i) {
        const double d1 = p.D1(i), d2 = p.D2(i);
        const int g = d1 <= d2 ? 0 : 1;
        const double d = g == 0 ? d1 : d2;
        sum[g] += d;
        squares[g] += d * d;
        ++count[g];
    }
    double cost = 0.0;
    for (int g = 0; g < 2; ++g) {
        if (count[g] > 0) cost += squares[g] / count[g] - (sum[g] / count[g]) * (sum[g] / count[g]);
    }
    return std::max(0.0, cost);
}

}  // namespace

BevRectangle FitLShape(const Points& cluster, const LShapeConfig& config) {
    return FitLShapeXY(cluster.topRows<2>(), config);
}

BevRectangle FitLShapeXY(const Eigen::Ref<const Eigen::Matrix2Xf>& cluster,
                         const LShapeConfig& config) {
    BevRectangle rect;
    const Eigen::Index total = cluster.cols();
    if (total < 2) return rect;
    const int cap = std::clamp(config.max_points, 2, kMaxLShapePoints);
    const Eigen::Index stride = std::max<Eigen::Index>(1, (total + cap - 1) / cap);
    // Centred on the first point: the costs then do not lose digits far from the sensor.
    const Eigen::Vector2d origin = cluster.col(0).cast<double>();
    std::array<Eigen::Vector2d, kMaxLShapePoints> xy;
    int n = 0;
    for (Eigen::Index i = 0; i < total && n < kMaxLShapePoints; i += stride) {
        xy[size_t(n++)] = cluster.col(i).cast<double>() - origin;
    }
    const int steps = std::max(1, config.angle_steps);
    Projection p;
    double best_cost = std::numeric_limits<double>::infinity(), worst_cost = 0.0, best_angle = 0.0;
    for (int k = 0; k < steps; ++k) {
        const double angle = 0.5 * std::numbers::pi * k / steps;
        p.Of(xy, n, angle);
        const double cost = CostOf(p, n, config);
        if (cost < best_cost) {
            best_cost = cost;
            best_angle = angle;
        }
        worst_cost = std::max(worst_cost, cost);
    }
    rect.points = n;
    rect.contrast = worst_cost > 0.0 ? std::clamp(1.0 - best_cost / worst_cost, 0.0, 1.0) : 0.0;
    const Eigen::Vector2d e1(std::cos(best_angle), std::sin(best_angle)), e2(-e1.y(), e1.x());
    // The extent over every point (not only the subsample).
    double lo1 = std::numeric_limits<double>::infinity(), hi1 = -lo1, lo2 = lo1, hi2 = -lo1;
    for (Eigen::Index i = 0; i < total; ++i) {
        const Eigen::Vector2d q = cluster.col(i).cast<double>() - origin;
        lo1 = std::min(lo1, q.dot(e1));
        hi1 = std::max(hi1, q.dot(e1));
        lo2 = std::min(lo2, q.dot(e2));
        hi2 = std::max(hi2, q.dot(e2));
    }
    rect.center = origin + 0.5 * (lo1 + hi1) * e1 + 0.5 * (lo2 + hi2) * e2;
    const double extent1 = hi1 - lo1, extent2 = hi2 - lo2;
    const bool first_is_long = extent1 >= extent2;
    rect.heading = first_is_long ? best_angle : best_angle + 0.5 * std::numbers::pi;
    rect.length = first_is_long ? extent1 : extent2;
    rect.width = first_is_long ? extent2 : extent1;
    if (rect.heading >= std::numbers::pi) rect.heading -= std::numbers::pi;
    // The fit's quality and its visible faces, on the searched points. A point nearer an edge
    // across axis 1 lies on a face along axis 2, and the other way round.
    p.Of(xy, n, best_angle);
    double distance_sum = 0.0;
    int on_edge = 0;
    constexpr double kInf = std::numeric_limits<double>::infinity();
    double face_lo[2] = {kInf, kInf}, face_hi[2] = {-kInf, -kInf};
    int face_count[2] = {0, 0};
    for (int i = 0; i < n; ++i) {
        const double d1 = p.D1(i), d2 = p.D2(i);
        const double d = std::min(d1, d2);
        distance_sum += d;
        on_edge += d <= config.edge_band;
        // Face 0 runs along axis 1 (measured by c1), face 1 along axis 2.
        const int face = d2 <= d1 ? 0 : 1;
        const double along = face == 0 ? p.c1[size_t(i)] : p.c2[size_t(i)];
        face_lo[face] = std::min(face_lo[face], along);
        face_hi[face] = std::max(face_hi[face], along);
        ++face_count[face];
    }
    rect.edge_distance = distance_sum / n;
    rect.edge_share = double(on_edge) / n;
    // Faces in the rectangle's order: along its heading (the long edge) first.
    for (int f = 0; f < 2; ++f) {
        const int face = first_is_long ? f : 1 - f;
        rect.face_points[f] = face_count[face];
        rect.face_extent[f] = face_count[face] > 0 ? face_hi[face] - face_lo[face] : 0.0;
    }
    rect.valid = true;
    return rect;
}

}  // namespace frustum3d
