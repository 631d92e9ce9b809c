// The scan growth for the front check (step 4): a car the frustum cuts grows back whole, its
// neighbour, the ground and points beyond the reach stay out, the result equals a brute-force
// breadth-first search on random clouds, and bad input.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "frustum3d/core/scan_growth.hpp"

namespace frustum3d {
namespace {

// A plane at z = 0, valid: heights count from it.
GroundPlane FlatGround() {
    GroundPlane plane;
    plane.valid = true;
    return plane;
}

Points ToPoints(const std::vector<Eigen::Vector3f>& v) {
    Points p(3, Eigen::Index(v.size()));
    for (size_t i = 0; i < v.size(); ++i) p.col(Eigen::Index(i)) = v[i];
    return p;
}

// A car's body as a block of points every 0.1 m: x in [x0, x0 + length], y in [-0.9, 0.9],
// z in [0.3, 1.5].
void AddCar(double x0, double length, std::vector<Eigen::Vector3f>* out) {
    for (double x = x0; x <= x0 + length + 1e-9; x += 0.1)
        for (double y = -0.9; y <= 0.9 + 1e-9; y += 0.1)
            for (double z = 0.3; z <= 1.5 + 1e-9; z += 0.3)
                out->emplace_back(float(x), float(y), float(z));
}

// The reference: breadth-first search from the seed through the above-ground points within
// `reach` of the seed's centroid, every pair within `link` a neighbour.
std::vector<int> BruteForceGrowth(const Points& points, const std::vector<int>& seed,
                                  const std::vector<std::vector<int>>& others,
                                  const ScanGrowthConfig& config, double band) {
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    for (const int i : seed) centroid += points.col(i).head<2>().cast<double>();
    centroid /= double(seed.size());
    const Eigen::Index n = points.cols();
    std::vector<char> in_seed(size_t(n), 0), in_other(size_t(n), 0), eligible(size_t(n), 0);
    for (const int i : seed) in_seed[size_t(i)] = 1;
    for (const auto& o : others)
        for (const int i : o) in_other[size_t(i)] = 1;
    for (Eigen::Index i = 0; i < n; ++i) {
        const bool near =
            (points.col(i).head<2>().cast<double>() - centroid).norm() <= config.reach;
        // Another seed's points are frustum points, above the ground by construction.
        eligible[size_t(i)] =
            in_seed[size_t(i)] || (near && (in_other[size_t(i)] || points(2, i) > band));
    }
    std::vector<char> reached(size_t(n), 0);
    std::deque<int> queue(seed.begin(), seed.end());
    for (const int i : seed) reached[size_t(i)] = 1;
    while (!queue.empty()) {
        const int i = queue.front();
        queue.pop_front();
        for (Eigen::Index j = 0; j < n; ++j) {
            if (reached[size_t(j)] || !eligible[size_t(j)]) continue;
            if ((points.col(i) - points.col(j)).norm() <= config.link) {
                reached[size_t(j)] = 1;
                queue.push_back(int(j));
            }
        }
    }
    std::vector<int> grown;
    for (Eigen::Index i = 0; i < n; ++i)
        if (reached[size_t(i)] && !in_seed[size_t(i)]) grown.push_back(int(i));
    return grown;
}

TEST(ScanGrowth, ACutCarGrowsBackWholeAndItsNeighbourStaysOut) {
    std::vector<Eigen::Vector3f> v;
    AddCar(0.0, 4.5, &v);  // the car: its back half [0, 2] in the frustum
    const size_t car = v.size();
    AddCar(5.5, 4.5, &v);  // a neighbour 1 m beyond its front
    const size_t neighbour = v.size();
    for (double x = -3.0; x <= 12.0; x += 0.1)  // the road, 5 cm up: in the ground band
        for (double y = -3.0; y <= 3.0; y += 0.1) v.emplace_back(float(x), float(y), 0.05f);
    const Points points = ToPoints(v);
    std::vector<int> seed;
    for (size_t i = 0; i < car; ++i)
        if (v[i].x() <= 2.0f) seed.push_back(int(i));
    ScanGrowthConfig config;
    ScanGrowthWorkspace workspace;
    std::vector<std::vector<int>> grown;
    GrowThroughScan(points, FlatGround(), GroundConfig{}, {&seed}, config, &workspace, &grown);
    ASSERT_EQ(grown.size(), 1u);
    // Exactly the car's front half: no seed point, no neighbour's, no road's.
    std::vector<int> front;
    for (size_t i = 0; i < car; ++i)
        if (v[i].x() > 2.0f) front.push_back(int(i));
    EXPECT_EQ(grown[0], front);
    EXPECT_LT(car, neighbour);

    // A link longer than the gap takes the neighbour too; a reach short of the front stops there.
    config.link = 1.2;
    GrowThroughScan(points, FlatGround(), GroundConfig{}, {&seed}, config, &workspace, &grown);
    const auto neighbours = std::count_if(grown[0].begin(), grown[0].end(), [&](int i) {
        return size_t(i) >= car && size_t(i) < neighbour;
    });
    EXPECT_GT(neighbours, 0);
    EXPECT_TRUE(std::all_of(grown[0].begin(), grown[0].end(),
                            [&](int i) { return size_t(i) < neighbour; }));  // no road
    config.link = 0.4;
    config.reach = 2.0;  // the seed's centroid is at x = 1
    GrowThroughScan(points, FlatGround(), GroundConfig{}, {&seed}, config, &workspace, &grown);
    ASSERT_FALSE(grown[0].empty());
    for (const int i : grown[0])
        EXPECT_LE(std::hypot(v[size_t(i)].x() - 1.0, v[size_t(i)].y()), 2.0);
    EXPECT_LT(grown[0].size(), front.size());
}

TEST(ScanGrowth, EqualsABreadthFirstSearchOnRandomClouds) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> xy(-6.0, 6.0), z(-0.2, 2.0);
    size_t total = 0;
    for (int trial = 0; trial < 20; ++trial) {
        std::vector<Eigen::Vector3f> v;
        for (int i = 0; i < 1500; ++i) v.emplace_back(float(xy(rng)), float(xy(rng)), float(z(rng)));
        const Points points = ToPoints(v);
        // Two seeds of the points above the ground near two places.
        std::vector<int> a, b;
        for (int i = 0; i < 1500; ++i) {
            if (v[size_t(i)].z() <= 0.3f) continue;
            if ((v[size_t(i)].head<2>() - Eigen::Vector2f(-2.f, 0.f)).norm() < 1.0f) a.push_back(i);
            if ((v[size_t(i)].head<2>() - Eigen::Vector2f(2.5f, 1.f)).norm() < 0.8f) b.push_back(i);
        }
        ASSERT_FALSE(a.empty());
        ASSERT_FALSE(b.empty());
        ScanGrowthConfig config;
        config.reach = 3.0 + trial % 3;
        config.link = 0.5 + 0.05 * (trial % 5);
        ScanGrowthWorkspace workspace;
        std::vector<std::vector<int>> grown;
        GrowThroughScan(points, FlatGround(), GroundConfig{}, {&a, &b}, config, &workspace, &grown);
        const double band = GroundConfig{}.inlier_distance;
        EXPECT_EQ(grown[0], BruteForceGrowth(points, a, {b}, config, band)) << trial;
        EXPECT_EQ(grown[1], BruteForceGrowth(points, b, {a}, config, band)) << trial;
        total += grown[0].size() + grown[1].size();
    }
    EXPECT_GT(total, 1000u);  // the chains reach well beyond the seeds
}

TEST(ScanGrowth, EmptyAndNonFiniteInputGrowNothingAndBadInputThrows) {
    std::vector<Eigen::Vector3f> v;
    AddCar(0.0, 4.0, &v);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    v.emplace_back(2.0f, 0.0f, nan);  // a NaN point inside the car
    Points points = ToPoints(v);
    const int nan_index = int(v.size()) - 1;
    ScanGrowthConfig config;
    ScanGrowthWorkspace workspace;
    std::vector<std::vector<int>> grown{{1, 2, 3}};
    // No seeds; an empty seed; a seed of the NaN point alone.
    GrowThroughScan(points, FlatGround(), GroundConfig{}, {}, config, &workspace, &grown);
    EXPECT_TRUE(grown.empty());
    const std::vector<int> empty, only_nan{nan_index}, first{0};
    GrowThroughScan(points, FlatGround(), GroundConfig{}, {&empty, &only_nan}, config, &workspace,
                    &grown);
    ASSERT_EQ(grown.size(), 2u);
    EXPECT_TRUE(grown[0].empty());
    EXPECT_TRUE(grown[1].empty());
    // A one-point seed grows the whole car, never the NaN point.
    GrowThroughScan(points, FlatGround(), GroundConfig{}, {&first}, config, &workspace, &grown);
    EXPECT_EQ(grown[0].size(), v.size() - 2);
    EXPECT_EQ(std::count(grown[0].begin(), grown[0].end(), nan_index), 0);
    // Without a ground plane nothing is ground: the same car.
    GrowThroughScan(points, GroundPlane{}, GroundConfig{}, {&first}, config, &workspace, &grown);
    EXPECT_EQ(grown[0].size(), v.size() - 2);

    const std::vector<int> out_of_range{int(v.size())}, negative{-1};
    EXPECT_THROW(GrowThroughScan(points, FlatGround(), GroundConfig{}, {&out_of_range}, config,
                                 &workspace, &grown),
                 std::invalid_argument);
    EXPECT_THROW(GrowThroughScan(points, FlatGround(), GroundConfig{}, {&negative}, config,
                                 &workspace, &grown),
                 std::invalid_argument);
    EXPECT_THROW(GrowThroughScan(points, FlatGround(), GroundConfig{}, {nullptr}, config,
                                 &workspace, &grown),
                 std::invalid_argument);
    for (const auto& [reach, link] :
         {std::pair{-1.0, 0.4}, std::pair{double(nan), 0.4}, std::pair{6.0, 0.0},
          std::pair{6.0, double(nan)}, std::pair{std::numeric_limits<double>::infinity(), 0.4}}) {
        ScanGrowthConfig bad;
        bad.reach = reach;
        bad.link = link;
        EXPECT_THROW(CheckScanGrowthConfig(bad), std::invalid_argument) << reach << " " << link;
        EXPECT_THROW(GrowThroughScan(points, FlatGround(), GroundConfig{}, {&first}, bad,
                                     &workspace, &grown),
                     std::invalid_argument);
    }
    ScanGrowthConfig off;
    off.reach = 0.0;
    EXPECT_NO_THROW(CheckScanGrowthConfig(off));
    EXPECT_FALSE(off.enabled());
    EXPECT_TRUE(ScanGrowthConfig{}.enabled());
}

}  // namespace
}  // namespace frustum3d
