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

#include "frustum3d/core/segmentation/scan_growth.hpp"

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
// z in [0.4, 1.6].
void AddCar(double x0, double length, std::vector<Eigen::Vector3f>* out) {
    for (double x = x0; x <= x0 + length + 1e-9; x += 0.1)
        for (double y = -0.9; y <= 0.9 + 1e-9; y += 0.1)
            for (double z = 0.4; z <= 1.6 + 1e-9; z += 0.3)
                out->emplace_back(float(x), float(y), float(z));
}

// The reference: breadth-first search from the seed through the points above `band` within the
// reach of the seed's centroid, every pair within `link` a neighbour; the seed's own left out.
std::vector<int> BruteForceGrowth(const Points& points, const std::vector<int>& seed,
                                  const ScanGrowthConfig& config, double band) {
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    for (const int i : seed) centroid += points.col(i).head<2>().cast<double>();
    centroid /= double(seed.size());
    const Eigen::Index n = points.cols();
    std::vector<char> in_seed(size_t(n), 0), eligible(size_t(n), 0), reached(size_t(n), 0);
    for (const int i : seed) in_seed[size_t(i)] = 1;
    for (Eigen::Index i = 0; i < n; ++i) {
        const bool near =
            (points.col(i).head<2>().cast<double>() - centroid).norm() <= config.reach;
        eligible[size_t(i)] = in_seed[size_t(i)] || (near && points(2, i) > band);
    }
    std::deque<int> queue(seed.begin(), seed.end());
    for (const int i : seed) reached[size_t(i)] = 1;
    while (!queue.empty()) {
        const int i = queue.front();
        queue.pop_front();
        for (Eigen::Index j = 0; j < n; ++j) {
            if (reached[size_t(j)] || !eligible[size_t(j)]) continue;
            if ((points.col(i) - points.col(j)).cast<double>().norm() <= config.link) {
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
    for (double x = -3.0; x <= 12.0; x += 0.1)  // a kerb beside both cars, 0.15 m up
        for (double z = 0.1; z <= 0.2 + 1e-9; z += 0.1) v.emplace_back(float(x), 1.1f, float(z));
    const Points points = ToPoints(v);
    std::vector<int> seed;
    for (size_t i = 0; i < car; ++i)
        if (v[i].x() <= 2.0f) seed.push_back(int(i));
    ScanGrowthConfig config;
    ScanGrowthWorkspace workspace;
    std::vector<int> grown;
    GrowThroughScan(points, FlatGround(), GroundConfig{}, seed, config, &workspace, &grown);
    // Exactly the car's front half: no seed point, no neighbour's, no road's.
    std::vector<int> front;
    for (size_t i = 0; i < car; ++i)
        if (v[i].x() > 2.0f) front.push_back(int(i));
    EXPECT_EQ(grown, front);

    // A link longer than the gap takes the neighbour too; a reach short of the front stops there.
    config.link = 1.2;
    GrowThroughScan(points, FlatGround(), GroundConfig{}, seed, config, &workspace, &grown);
    const auto neighbours = std::count_if(grown.begin(), grown.end(), [&](int i) {
        return size_t(i) >= car && size_t(i) < neighbour;
    });
    EXPECT_GT(neighbours, 0);
    EXPECT_TRUE(std::all_of(grown.begin(), grown.end(),
                            [&](int i) { return size_t(i) < neighbour; }));  // no road
    config.link = 0.4;
    // Without the height floor the kerb links the car to its neighbour.
    config.min_height = 0.0;
    GrowThroughScan(points, FlatGround(), GroundConfig{}, seed, config, &workspace, &grown);
    EXPECT_GT(std::count_if(grown.begin(), grown.end(),
                            [&](int i) { return size_t(i) >= car && size_t(i) < neighbour; }),
              0);
    config.min_height = ScanGrowthConfig{}.min_height;
    config.reach = 2.0;  // the seed's centroid is at x = 1
    GrowThroughScan(points, FlatGround(), GroundConfig{}, seed, config, &workspace, &grown);
    ASSERT_FALSE(grown.empty());
    for (const int i : grown) EXPECT_LE(std::hypot(v[size_t(i)].x() - 1.0, v[size_t(i)].y()), 2.0);
    EXPECT_LT(grown.size(), front.size());
}

TEST(ScanGrowth, EqualsABreadthFirstSearchOnRandomClouds) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> xy(-9.0, 9.0), z(-0.2, 2.0);
    size_t total = 0;
    for (int trial = 0; trial < 20; ++trial) {
        std::vector<Eigen::Vector3f> v;
        for (int i = 0; i < 3000; ++i)
            v.emplace_back(float(xy(rng)), float(xy(rng)), float(z(rng)));
        // In azimuth order, as a spinning LiDAR stores its sweep: the blocks are local.
        std::sort(v.begin(), v.end(), [](const Eigen::Vector3f& p, const Eigen::Vector3f& q) {
            return std::atan2(p.y(), p.x()) < std::atan2(q.y(), q.x());
        });
        const Points points = ToPoints(v);
        // Two seeds of the points above the ground near two places.
        std::vector<int> a, b;
        for (int i = 0; i < 3000; ++i) {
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
        PointBlocks blocks;
        ComputePointBlocks(points, &blocks);
        const double band = std::max(GroundConfig{}.inlier_distance, config.min_height);
        for (const std::vector<int>* seed : {&a, &b}) {
            std::vector<int> grown, with_blocks;
            GrowThroughScan(points, FlatGround(), GroundConfig{}, *seed, config, &workspace,
                            &grown);
            EXPECT_EQ(grown, BruteForceGrowth(points, *seed, config, band)) << trial;
            // The scan's blocks skip far runs only: the same growth.
            GrowThroughScan(points, FlatGround(), GroundConfig{}, *seed, config, &workspace,
                            &with_blocks, &blocks);
            EXPECT_EQ(with_blocks, grown) << trial;
            total += grown.size();
        }
    }
    EXPECT_GT(total, 1000u);  // the chains reach well beyond the seeds
}

// Far from the origin the cells' indices are large and negative: the same growth as the brute
// force; beyond the packing limit a point is never grown into.
TEST(ScanGrowth, FarFromTheOriginGrowsAlikeAndBeyondTheLimitNothingJoins) {
    std::vector<Eigen::Vector3f> v;
    AddCar(0.0, 4.5, &v);
    AddCar(5.5, 4.5, &v);
    for (Eigen::Vector3f& p : v) p += Eigen::Vector3f(-5.0e4f, 5.0e4f, 0.0f);
    const Points points = ToPoints(v);
    std::vector<int> seed;
    for (size_t i = 0; i < v.size(); ++i)
        if (v[i].x() <= -5.0e4f + 2.0f) seed.push_back(int(i));
    ScanGrowthConfig config;
    ScanGrowthWorkspace workspace;
    std::vector<int> grown;
    GrowThroughScan(points, FlatGround(), GroundConfig{}, seed, config, &workspace, &grown);
    EXPECT_FALSE(grown.empty());
    EXPECT_EQ(grown, BruteForceGrowth(points, seed, config, config.min_height));

    // A car at 300 km with the default link: past 2^20 cells of 0.23 m, it grows nothing.
    Points beyond = ToPoints(v);
    beyond.row(0).array() += 3.5e5f;
    GrowThroughScan(beyond, FlatGround(), GroundConfig{}, seed, config, &workspace, &grown);
    EXPECT_TRUE(grown.empty());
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
    std::vector<int> grown{1, 2, 3};
    // An empty seed; a seed of the NaN point alone: nothing (the output cleared).
    const std::vector<int> empty, only_nan{nan_index}, first{0}, twice{0, 0};
    GrowThroughScan(points, FlatGround(), GroundConfig{}, empty, config, &workspace, &grown);
    EXPECT_TRUE(grown.empty());
    GrowThroughScan(points, FlatGround(), GroundConfig{}, only_nan, config, &workspace, &grown);
    EXPECT_TRUE(grown.empty());
    // A one-point seed grows the whole car, never the NaN point; a repeated index is one point.
    GrowThroughScan(points, FlatGround(), GroundConfig{}, first, config, &workspace, &grown);
    EXPECT_EQ(grown.size(), v.size() - 2);
    EXPECT_EQ(std::count(grown.begin(), grown.end(), nan_index), 0);
    std::vector<int> from_twice;
    GrowThroughScan(points, FlatGround(), GroundConfig{}, twice, config, &workspace, &from_twice);
    EXPECT_EQ(from_twice, grown);
    // Without a ground plane (none found, or none asked for) nothing grows: the chain would run
    // over the road.
    GrowThroughScan(points, GroundPlane{}, GroundConfig{}, first, config, &workspace, &grown);
    EXPECT_TRUE(grown.empty());
    GroundConfig no_ground;
    no_ground.method = GroundConfig::Method::kNone;
    GrowThroughScan(points, FlatGround(), no_ground, first, config, &workspace, &grown);
    EXPECT_TRUE(grown.empty());

    const std::vector<int> out_of_range{int(v.size())}, negative{-1};
    EXPECT_THROW(GrowThroughScan(points, FlatGround(), GroundConfig{}, out_of_range, config,
                                 &workspace, &grown),
                 std::invalid_argument);
    EXPECT_THROW(
        GrowThroughScan(points, FlatGround(), GroundConfig{}, negative, config, &workspace, &grown),
        std::invalid_argument);
    PointBlocks other;
    ComputePointBlocks(points.leftCols(10), &other);
    EXPECT_THROW(GrowThroughScan(points, FlatGround(), GroundConfig{}, first, config, &workspace,
                                 &grown, &other),
                 std::invalid_argument);
    EXPECT_THROW(
        GrowThroughScan(points, FlatGround(), GroundConfig{}, first, config, nullptr, &grown),
        std::invalid_argument);
    // After a refused call the workspace still grows as before.
    std::vector<int> again;
    GrowThroughScan(points, FlatGround(), GroundConfig{}, first, config, &workspace, &again);
    EXPECT_EQ(again.size(), v.size() - 2);
    for (const auto& [reach, link] :
         {std::pair{-1.0, 0.4}, std::pair{double(nan), 0.4}, std::pair{6.0, 0.0},
          std::pair{6.0, double(nan)}, std::pair{std::numeric_limits<double>::infinity(), 0.4}}) {
        ScanGrowthConfig bad;
        bad.reach = reach;
        bad.link = link;
        EXPECT_THROW(CheckScanGrowthConfig(bad), std::invalid_argument) << reach << " " << link;
        EXPECT_THROW(
            GrowThroughScan(points, FlatGround(), GroundConfig{}, first, bad, &workspace, &grown),
            std::invalid_argument);
    }
    for (const double height : {-0.1, double(nan)}) {
        ScanGrowthConfig bad;
        bad.min_height = height;
        EXPECT_THROW(CheckScanGrowthConfig(bad), std::invalid_argument) << height;
    }
    ScanGrowthConfig off;
    off.reach = 0.0;
    EXPECT_NO_THROW(CheckScanGrowthConfig(off));
    EXPECT_FALSE(off.enabled());
    EXPECT_TRUE(ScanGrowthConfig{}.enabled());
}

}  // namespace
}  // namespace frustum3d
