// Local ground: the map against analytic grounds (two terraces, a slope), its equality with the
// frame plane where it has no cells, degenerate input and bad settings. On the real nuScenes
// parking lot that stands above the ego's road: tests/datasets/test_nuscenes.cpp.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "frustum3d/core/segmentation/ground_map.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

GroundConfig LocalConfig() {
    GroundConfig config;
    config.method = GroundConfig::Method::kLocal;
    return config;
}

// Points on the surface z = ground(x, y) over |x|, |y| < extent, on a jittered 0.5 m lattice
// with 2 cm of noise, plus a car-sized block of points standing on it at each of `cars`.
template <typename Ground>
Points SampleGround(Ground ground, double extent, const std::vector<Eigen::Vector2d>& cars,
                    std::vector<int>* car_points) {
    std::mt19937_64 rng(7);
    std::normal_distribution<double> noise(0.0, 0.02);
    std::uniform_real_distribution<double> jitter(-0.2, 0.2);
    std::vector<Eigen::Vector3f> points;
    for (double x = -extent; x < extent; x += 0.5) {
        for (double y = -extent; y < extent; y += 0.5) {
            const double px = x + jitter(rng), py = y + jitter(rng);
            points.emplace_back(px, py, ground(px, py) + noise(rng));
        }
    }
    for (const Eigen::Vector2d& car : cars) {
        for (double dx = -2.0; dx <= 2.0; dx += 0.25) {
            for (double dz = 0.2; dz <= 1.5; dz += 0.1) {
                car_points->push_back(int(points.size()));
                const double x = car.x() + dx, y = car.y() - 0.9;  // its near side
                points.emplace_back(x, y, ground(x, y) + dz);
            }
        }
    }
    Points out(3, Eigen::Index(points.size()));
    for (size_t i = 0; i < points.size(); ++i) out.col(Eigen::Index(i)) = points[i];
    return out;
}

std::vector<int> AllIndices(const Points& points) {
    std::vector<int> all(size_t(points.cols()));
    for (size_t i = 0; i < all.size(); ++i) all[i] = int(i);
    return all;
}

// The ego's road at z = -1.8 for x < 10, a lot 0.85 m higher beyond x = 14, a ramp between.
double Terraces(double x, double /*y*/) {
    if (x < 10.0) return -1.8;
    if (x > 14.0) return -0.95;
    return -1.8 + 0.85 * (x - 10.0) / 4.0;
}

TEST(GroundMap, TwoTerracesGetTheirOwnHeightsAndTheLotsGroundIsRemoved) {
    std::vector<int> cars;
    const Points points = SampleGround(Terraces, 40.0, {{-20.0, 5.0}, {30.0, 5.0}}, &cars);
    const GroundConfig config = LocalConfig();
    const GroundPlane frame_plane = FitGroundPlane(points, config);
    ASSERT_TRUE(frame_plane.valid);
    EXPECT_NEAR(frame_plane.HeightAt(0.0, 0.0), -1.8, 0.05);  // the road is the larger surface
    GroundMap map;
    map.Fit(points, frame_plane, config);
    EXPECT_GT(map.fitted_cells(), 200);
    // A cell fits on its neighbours' points too (window 1), so within about a cell and a half of
    // the ramp the heights blend both terraces; beyond, each has its own.
    for (const double y : {-25.0, 0.0, 17.3}) {
        EXPECT_NEAR(map.HeightAt(-20.0, y), -1.8, 0.05) << y;
        EXPECT_NEAR(map.HeightAt(2.0, y), -1.8, 0.05) << y;
        EXPECT_NEAR(map.HeightAt(27.0, y), -0.95, 0.05) << y;
        EXPECT_NEAR(map.HeightAt(33.3, y), -0.95, 0.05) << y;
    }
    // The frame plane keeps the lot's ground (0.85 m above it); the map removes it and keeps
    // every point of both cars; only the ramp and its blended surroundings keep some points.
    std::vector<int> by_plane, by_map;
    RemoveGround(points, AllIndices(points), frame_plane, config, &by_plane);
    RemoveGround(points, AllIndices(points), map, config, &by_map);
    auto off_the_ramp = [&](const std::vector<int>& kept) {
        return std::count_if(kept.begin(), kept.end(), [&](int k) {
            return k < cars.front() && (points(0, k) < 8.0 || points(0, k) > 20.0);
        });
    };
    EXPECT_GT(off_the_ramp(by_plane), 5000);
    EXPECT_LT(off_the_ramp(by_map), 20);
    for (const int c : cars) {
        EXPECT_TRUE(std::binary_search(by_map.begin(), by_map.end(), c)) << c;
    }
    // Heights count from the ground at the object: a level plane at the local height.
    const GroundPlane at_lot = map.PlaneAt(30.0, 5.0);
    ASSERT_TRUE(at_lot.valid);
    EXPECT_NEAR(at_lot.HeightAt(0.0, 0.0), -0.95, 0.05);
    EXPECT_NEAR(at_lot.normal.z(), 1.0, 1e-12);
}

TEST(GroundMap, ASlopeIsFollowedBetweenTheCellCentres) {
    auto slope = [](double x, double y) { return -1.7 + 0.06 * x - 0.02 * y; };
    std::vector<int> cars;
    const Points points = SampleGround(slope, 45.0, {}, &cars);
    GroundConfig config = LocalConfig();
    GroundPlane level;  // a level frame plane at the sensor's road: wrong far out
    level.normal = Eigen::Vector3d::UnitZ();
    level.offset = 1.7;
    level.valid = true;
    GroundMap map;
    map.Fit(points, level, config);
    double worst = 0.0;
    // Within +-25 m the slope stays within max_offset (2.5 m) of the level frame plane.
    for (double x = -25.0; x <= 25.0; x += 1.3) {
        for (double y = -25.0; y <= 25.0; y += 1.7) {
            worst = std::max(worst, std::abs(map.HeightAt(x, y) - slope(x, y)));
        }
    }
    EXPECT_LT(worst, 0.05);
    EXPECT_NEAR(map.HeightAt(60.0, 0.0), -1.7, 1e-9);  // outside the map: the frame plane
}

TEST(GroundMap, WithoutCellsItIsTheFramePlaneExactly) {
    std::vector<int> cars;
    const Points points = SampleGround(Terraces, 30.0, {{20.0, 0.0}}, &cars);
    GroundConfig ransac = LocalConfig();
    ransac.method = GroundConfig::Method::kRansac;
    const GroundPlane plane = FitGroundPlane(points, ransac);
    GroundMap map;
    map.Fit(points, plane, ransac);
    EXPECT_EQ(map.fitted_cells(), 0);
    for (const double x : {-12.0, 3.0, 25.0}) {
        EXPECT_EQ(map.HeightAt(x, 1.0), plane.HeightAt(x, 1.0));
    }
    const GroundPlane at = map.PlaneAt(25.0, 1.0);
    EXPECT_EQ(at.normal, plane.normal);
    EXPECT_EQ(at.offset, plane.offset);
    std::vector<int> by_plane, by_map;
    RemoveGround(points, AllIndices(points), plane, ransac, &by_plane);
    RemoveGround(points, AllIndices(points), map, ransac, &by_map);
    EXPECT_EQ(by_map, by_plane);
    // An invalid frame plane: no cells, nothing is ground.
    map.Fit(points, GroundPlane{}, LocalConfig());
    EXPECT_EQ(map.fitted_cells(), 0);
    EXPECT_TRUE(std::isnan(map.HeightAt(0.0, 0.0)));
    RemoveGround(points, AllIndices(points), map, LocalConfig(), &by_map);
    EXPECT_EQ(by_map.size(), size_t(points.cols()));
    // The default-constructed map answers like an invalid plane.
    EXPECT_TRUE(std::isnan(GroundMap().HeightAt(1.0, 2.0)));
}

TEST(GroundMap, EmptyNanAndSparseInput) {
    GroundPlane level;
    level.normal = Eigen::Vector3d::UnitZ();
    level.offset = 1.8;
    level.valid = true;
    const GroundConfig config = LocalConfig();
    GroundMap map;
    map.Fit(Points(3, 0), level, config);
    EXPECT_EQ(map.fitted_cells(), 0);
    EXPECT_NEAR(map.HeightAt(5.0, 5.0), -1.8, 1e-12);
    // NaN points never fit and are dropped by the removal; 19 points are too few for a cell.
    Points sparse(3, 21);
    for (int i = 0; i < 19; ++i) sparse.col(i) = Eigen::Vector3f(0.1f * float(i), 0.0f, -1.0f);
    sparse.col(19) = Eigen::Vector3f(std::nanf(""), 0.0f, -1.0f);
    sparse.col(20) = Eigen::Vector3f(1.0f, 1.0f, std::nanf(""));
    map.Fit(sparse, level, config);
    EXPECT_EQ(map.fitted_cells(), 0);
    EXPECT_TRUE(std::isnan(map.HeightAt(std::nan(""), 0.0)) ||
                map.HeightAt(std::nan(""), 0.0) == level.HeightAt(0.0, 0.0));
    std::vector<int> kept;
    RemoveGround(sparse, {0, 19, 20}, map, config, &kept);
    EXPECT_EQ(kept, std::vector<int>{0});  // 0.8 m above the level plane
    EXPECT_THROW(RemoveGround(sparse, {21}, map, config, &kept), std::invalid_argument);
}

TEST(GroundMap, RefusesUnusableSettings) {
    const Points none(3, 0);
    GroundPlane level;
    level.valid = true;
    level.offset = 1.8;
    for (auto change : std::vector<void (*)(GroundConfig::Local*)>{
             [](GroundConfig::Local* l) { l->cell_size = 0.0; },
             [](GroundConfig::Local* l) { l->window = -1; },
             [](GroundConfig::Local* l) { l->range = std::nan(""); },
             [](GroundConfig::Local* l) { l->min_points = 2; },
             [](GroundConfig::Local* l) { l->fit_band = 0.0; },
             [](GroundConfig::Local* l) { l->max_normal_angle_deg = 90.0; }}) {
        GroundConfig config = LocalConfig();
        change(&config.local);
        GroundMap map;
        EXPECT_THROW(map.Fit(none, level, config), std::invalid_argument);
    }
}

}  // namespace
}  // namespace frustum3d
