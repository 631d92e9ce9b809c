#include "scan_scenes.hpp"

#include <cmath>
#include <numbers>
#include <random>

namespace frustum3d::testing {

Points ToPoints(const std::vector<Eigen::Vector3f>& v) {
    Points p(3, Eigen::Index(v.size()));
    for (size_t i = 0; i < v.size(); ++i) p.col(Eigen::Index(i)) = v[i];
    return p;
}

Box3D CarBox(double cx, double cy) {
    Box3D box;
    box.center = {cx, cy, -1.05};
    box.w = 1.8, box.l = 4.5, box.h = 1.5;
    return box;
}

Points RoofRingScan(double sensor_x, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<Eigen::Vector3f> points;
    const double cx = 2.0, cy = -3.4, roof = -0.3;
    for (int i = 0; i < 400; ++i) {
        points.emplace_back(float(cx - 2.25 + 4.5 * u(rng)), float(cy + 0.9),
                            float(-1.6 + (roof - 0.05 + 1.6) * u(rng)));
    }
    for (const double end : {-2.25, 2.25}) {
        for (int i = 0; i < 100; ++i) {
            points.emplace_back(float(cx + end), float(cy - 0.9 + 1.8 * u(rng)),
                                float(-1.6 + (roof - 0.05 + 1.6) * u(rng)));
        }
    }
    for (double e = 0.02; e < 0.2; e += 0.02) {
        const double r = -roof / std::tan(e);
        for (double a = 0.0; a < 2.0 * std::numbers::pi; a += std::numbers::pi / 900.0) {
            const double x = sensor_x + r * std::cos(a), y = r * std::sin(a);
            if (std::abs(x - cx) <= 2.25 && std::abs(y - cy) <= 0.9) {
                points.emplace_back(float(x), float(y), float(roof));
            }
        }
    }
    return ToPoints(points);
}

}  // namespace frustum3d::testing
