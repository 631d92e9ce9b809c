// Ground removal: RANSAC + least-squares plane on synthetic tilted roads with objects, the normal
// cone rejecting a wall, determinism, degenerate input, the removal rule, and a real KITTI scan.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <random>
#include <set>
#include <vector>

#include "frustum3d/core/ground.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) / kDeg;
}

struct Scene {
    Points points;
    std::vector<int> ground, objects;
    Eigen::Vector3d normal;
    double offset = 0.0;
};

// A road plane through (0, 0, -1.7) tilted by `tilt_deg` about a horizontal axis, with Gaussian
// noise along the normal, and box-shaped objects standing 0.3-1.8 m above it.
Scene TiltedRoad(int ground_points, int object_points, double tilt_deg, double noise,
                 std::uint64_t seed, double half_extent = 35.0) {
    Scene s;
    const Eigen::Vector3d axis(std::cos(0.5), std::sin(0.5), 0.0);
    s.normal = Eigen::AngleAxisd(tilt_deg * kDeg, axis) * Eigen::Vector3d::UnitZ();
    s.offset = -s.normal.dot(Eigen::Vector3d(0, 0, -1.7));
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> xy(-half_extent, half_extent), unit(0.0, 1.0);
    std::normal_distribution<double> gauss(0.0, noise);
    auto on_plane = [&](double x, double y) {
        const double z = -(s.normal.x() * x + s.normal.y() * y + s.offset) / s.normal.z();
        return Eigen::Vector3d(x, y, z);
    };
    s.points.resize(3, ground_points + object_points);
    int i = 0;
    for (; i < ground_points; ++i) {
        const Eigen::Vector3d p = on_plane(xy(rng), xy(rng)) + gauss(rng) * s.normal;
        s.points.col(i) = p.cast<float>();
        s.ground.push_back(i);
    }
    const std::vector<Eigen::Vector2d> object_centres = {{8, 2}, {15, -4}, {-12, 6}, {25, 10}};
    for (int k = 0; i < ground_points + object_points; ++i, ++k) {
        const Eigen::Vector2d c = object_centres[k % object_centres.size()];
        const double x = c.x() + 4.0 * (unit(rng) - 0.5), y = c.y() + 1.8 * (unit(rng) - 0.5);
        const Eigen::Vector3d p = on_plane(x, y) + (0.3 + 1.5 * unit(rng)) * s.normal;
        s.points.col(i) = p.cast<float>();
        s.objects.push_back(i);
    }
    return s;
}

std::vector<int> AllIndices(const Points& p) {
    std::vector<int> indices(p.cols());
    for (int i = 0; i < int(p.cols()); ++i) indices[i] = i;
    return indices;
}

TEST(Ground, RecoversTiltedPlaneAndRemovesOnlyGround) {
    const Scene s = TiltedRoad(30000, 3000, 3.0, 0.02, 1);
    const GroundConfig config;
    const GroundPlane plane = FitGroundPlane(s.points, config);
    ASSERT_TRUE(plane.valid);
    EXPECT_LT(AngleDeg(plane.normal, s.normal), 0.5);
    EXPECT_NEAR(plane.normal.norm(), 1.0, 1e-12);
    EXPECT_GT(plane.normal.z(), 0.0);
    EXPECT_NEAR(plane.offset, s.offset, 0.02);
    EXPECT_GT(plane.inliers, 10000);
    EXPECT_NEAR(plane.SignedDistance({0, 0, -1.7}), 0.0, 0.02);

    std::vector<int> kept;
    RemoveGround(s.points, AllIndices(s.points), plane, config, &kept);
    const std::set<int> kept_set(kept.begin(), kept.end());
    for (const int i : s.objects) EXPECT_TRUE(kept_set.count(i)) << "object point " << i;
    int ground_kept = 0;
    for (const int i : s.ground) ground_kept += int(kept_set.count(i));
    EXPECT_LE(ground_kept, int(0.01 * double(s.ground.size())));
    EXPECT_TRUE(std::is_sorted(kept.begin(), kept.end()));  // input order is kept
}

TEST(Ground, SteeperTiltAndNoSubsamplingAgree) {
    // 8 degrees is inside the default 10 degree cone; scoring on every candidate gives the same
    // plane to within noise.
    const Scene s = TiltedRoad(20000, 1000, 8.0, 0.02, 2);
    GroundConfig config;
    config.max_height = std::numeric_limits<double>::infinity();
    const GroundPlane sub = FitGroundPlane(s.points, config);
    config.sample_points = 1 << 30;
    const GroundPlane all = FitGroundPlane(s.points, config);
    ASSERT_TRUE(sub.valid && all.valid);
    EXPECT_LT(AngleDeg(sub.normal, s.normal), 0.5);
    EXPECT_LT(AngleDeg(all.normal, s.normal), 0.5);
    EXPECT_NEAR(sub.offset, s.offset, 0.02);
    EXPECT_NEAR(all.offset, s.offset, 0.02);
    // With a 5 degree cone the road itself is out of reach: whatever is returned respects the cone
    // and explains far fewer points.
    config.max_normal_angle_deg = 5.0;
    const GroundPlane narrow = FitGroundPlane(s.points, config);
    EXPECT_LE(AngleDeg(narrow.normal, Eigen::Vector3d::UnitZ()), 5.0 + 1e-9);
    EXPECT_LT(narrow.inliers, all.inliers / 2);
}

TEST(Ground, NormalConeRejectsALargerWall) {
    // A flat road of 5000 points and a near-vertical wall (x = 6) of four times as many, all in fit
    // range (enough that the wall outscores the road even with the road behind it counted against
    // it).
    Scene s = TiltedRoad(5000, 0, 0.0, 0.01, 3, 20.0);
    std::mt19937_64 rng(4);
    std::uniform_real_distribution<float> y(-20.f, 20.f), z(-1.7f, 4.0f);
    const int wall = 20000;
    Points points(3, s.points.cols() + wall);
    points << s.points, Points::Zero(3, wall);
    for (int i = 0; i < wall; ++i) {
        // Leaning 3 degrees off vertical so its normal lies inside a 90 degree cone.
        const float height = z(rng);
        points.col(s.points.cols() + i) = Eigen::Vector3f(6.f + 0.05f * height, y(rng), height);
    }

    GroundConfig config;
    config.max_height = std::numeric_limits<double>::infinity();  // let the whole wall compete
    const GroundPlane plane = FitGroundPlane(points, config);
    ASSERT_TRUE(plane.valid);
    EXPECT_LT(AngleDeg(plane.normal, Eigen::Vector3d::UnitZ()), 0.5);
    EXPECT_NEAR(plane.offset, 1.7, 0.02);
    // Without the cone the wall, having more points, wins: the constraint is what decides.
    config.max_normal_angle_deg = 90.0;
    const GroundPlane unconstrained = FitGroundPlane(points, config);
    ASSERT_TRUE(unconstrained.valid);
    EXPECT_GT(AngleDeg(unconstrained.normal, Eigen::Vector3d::UnitZ()), 80.0);
}

TEST(Ground, ElevatedPlaneWithMoreInliersDoesNotWin) {
    // Car roofs and bonnets in a car park: a horizontal surface 1.3 m above a sparse road with
    // more points in its band than the road has. The road beneath it decides.
    Scene s = TiltedRoad(3000, 0, 0.0, 0.01, 8);
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<float> xy(-20.f, 20.f);
    const int roofs = 2500;  // about 1700 road points lie within the fit range
    Points points(3, s.points.cols() + roofs);
    points << s.points, Points::Zero(3, roofs);
    for (int i = 0; i < roofs; ++i) {
        points.col(s.points.cols() + i) = Eigen::Vector3f(xy(rng), xy(rng), -0.4f);
    }
    const GroundPlane plane = FitGroundPlane(points, GroundConfig{});
    ASSERT_TRUE(plane.valid);
    EXPECT_NEAR(plane.offset, 1.7, 0.02);
    // Without the penalty for points below, the roofs would win.
    GroundConfig no_penalty;
    no_penalty.below_margin = std::numeric_limits<double>::infinity();
    EXPECT_NEAR(FitGroundPlane(points, no_penalty).offset, 0.4, 0.02);
}

TEST(Ground, MaxHeightIgnoresAnOverheadPlane) {
    // A dense horizontal ceiling 3 m above the sensor (an overpass) outnumbers the road.
    Scene s = TiltedRoad(3000, 0, 0.0, 0.01, 5);
    std::mt19937_64 rng(6);
    std::uniform_real_distribution<float> xy(-20.f, 20.f);
    const int ceiling = 9000;
    Points points(3, s.points.cols() + ceiling);
    points << s.points, Points::Zero(3, ceiling);
    for (int i = 0; i < ceiling; ++i) {
        points.col(s.points.cols() + i) = Eigen::Vector3f(xy(rng), xy(rng), 3.0f);
    }
    GroundConfig config;
    EXPECT_NEAR(FitGroundPlane(points, config).offset, 1.7, 0.02);
    config.max_height = std::numeric_limits<double>::infinity();
    EXPECT_NEAR(FitGroundPlane(points, config).offset, -3.0, 0.02);
}

TEST(Ground, DeterministicForAFixedSeed) {
    const Scene s = TiltedRoad(20000, 2000, 2.0, 0.03, 7);
    GroundConfig config;
    const GroundPlane a = FitGroundPlane(s.points, config);
    const GroundPlane b = FitGroundPlane(s.points, config);
    EXPECT_EQ(a.normal, b.normal);
    EXPECT_EQ(a.offset, b.offset);
    EXPECT_EQ(a.inliers, b.inliers);
    config.seed = 12345;
    const GroundPlane c = FitGroundPlane(s.points, config);
    ASSERT_TRUE(c.valid);
    EXPECT_LT(AngleDeg(a.normal, c.normal), 0.2);
}

TEST(Ground, DegenerateInputGivesAnInvalidPlaneThatKeepsEverything) {
    const GroundConfig config;
    EXPECT_FALSE(FitGroundPlane(Points(3, 0), config).valid);
    Points two(3, 2);
    two << 1.f, 2.f, 0.f, 0.f, -1.7f, -1.7f;
    EXPECT_FALSE(FitGroundPlane(two, config).valid);
    Points collinear(3, 300);
    for (int i = 0; i < 300; ++i) collinear.col(i) = Eigen::Vector3f(0.1f * float(i), 0.f, -1.7f);
    EXPECT_FALSE(FitGroundPlane(collinear, config).valid);
    // A small plane: below min_inliers it is not trusted.
    const Scene small = TiltedRoad(60, 0, 0.0, 0.01, 8);
    EXPECT_FALSE(FitGroundPlane(small.points, config).valid);
    GroundConfig relaxed = config;
    relaxed.min_inliers = 20;
    EXPECT_TRUE(FitGroundPlane(small.points, relaxed).valid);

    const GroundPlane invalid;
    std::vector<int> kept = {99};
    RemoveGround(small.points, {3, 1, 2}, invalid, config, &kept);
    EXPECT_EQ(kept, (std::vector<int>{3, 1, 2}));
    RemoveGround(small.points, {}, invalid, config, &kept);
    EXPECT_TRUE(kept.empty());
}

TEST(Ground, MethodNoneKeepsEverything) {
    const Scene s = TiltedRoad(5000, 100, 1.0, 0.02, 9);
    GroundConfig config;
    const GroundPlane plane = FitGroundPlane(s.points, config);
    ASSERT_TRUE(plane.valid);
    config.method = GroundConfig::Method::kNone;
    EXPECT_FALSE(FitGroundPlane(s.points, config).valid);
    std::vector<int> kept;
    RemoveGround(s.points, AllIndices(s.points), plane, config, &kept);
    EXPECT_EQ(kept, AllIndices(s.points));
}

TEST(Ground, RemovalRuleBandBelowInPlaceAndNonFinite) {
    GroundPlane plane;
    plane.valid = true;
    plane.normal = Eigen::Vector3d::UnitZ();
    plane.offset = 1.7;  // road at z = -1.7
    Points p(3, 6);
    p << 0, 0, 0, 0, 0, 0,  //
        0, 0, 0, 0, 0, 0,   //
        -1.7f, -1.65f, -1.6f, -2.5f, 0.f, std::numeric_limits<float>::quiet_NaN();
    // Heights: 0, 0.05 (in band), 0.1 (above), -0.8 (below), 1.7, NaN.
    GroundConfig config;
    std::vector<int> kept;
    kept.reserve(64);
    const int* storage = kept.data();
    RemoveGround(p, {0, 1, 2, 3, 4, 5}, plane, config, &kept);
    EXPECT_EQ(kept, (std::vector<int>{2, 4}));
    EXPECT_EQ(kept.data(), storage);  // capacity reused
    std::vector<int> in_place = {5, 4, 3, 2, 1, 0};
    RemoveGround(p, in_place, plane, config, &in_place);
    EXPECT_EQ(in_place, (std::vector<int>{4, 2}));
    config.inlier_distance = 0.2;
    RemoveGround(p, {0, 1, 2, 3, 4, 5}, plane, config, &kept);
    EXPECT_EQ(kept, (std::vector<int>{4}));
    EXPECT_THROW(RemoveGround(p, {6}, plane, config, &kept), std::invalid_argument);
    EXPECT_THROW(RemoveGround(p, {-1}, plane, config, &kept), std::invalid_argument);
}

TEST(Ground, RejectsBadConfiguration) {
    const Points p = TiltedRoad(100, 0, 0.0, 0.01, 10).points;
    auto fit = [&p](auto change) {
        GroundConfig config;
        change(config);
        return FitGroundPlane(p, config);
    };
    EXPECT_THROW(fit([](GroundConfig& c) { c.inlier_distance = 0.0; }), std::invalid_argument);
    EXPECT_THROW(fit([](GroundConfig& c) { c.max_normal_angle_deg = 91.0; }),
                 std::invalid_argument);
    EXPECT_THROW(fit([](GroundConfig& c) { c.iterations = 0; }), std::invalid_argument);
    EXPECT_THROW(fit([](GroundConfig& c) { c.sample_points = 2; }), std::invalid_argument);
    EXPECT_THROW(fit([](GroundConfig& c) { c.fit_range = -1.0; }), std::invalid_argument);
    EXPECT_THROW(fit([](GroundConfig& c) { c.max_height = std::nan(""); }), std::invalid_argument);
}

// The KITTI Velodyne is mounted 1.73 m above the road: the fitted plane must say so.
TEST(Ground, RealKittiScan) {
    FRUSTUM3D_REQUIRE_SHARED("data/kitti/training/velodyne/000000.bin");
    const auto path = testing::SharedDir() / "data/kitti/training/velodyne/000000.bin";
    std::ifstream in(path, std::ios::binary);
    std::vector<float> raw(std::filesystem::file_size(path) / sizeof(float));
    in.read(reinterpret_cast<char*>(raw.data()), std::streamsize(raw.size() * sizeof(float)));
    ASSERT_TRUE(in.good());
    Points points(3, Eigen::Index(raw.size() / 4));
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
        points.col(i) = Eigen::Vector3f(raw[4 * i], raw[4 * i + 1], raw[4 * i + 2]);
    }
    ASSERT_GT(points.cols(), 50000);
    const GroundConfig config;
    const GroundPlane plane = FitGroundPlane(points, config);
    ASSERT_TRUE(plane.valid);
    EXPECT_LT(AngleDeg(plane.normal, Eigen::Vector3d::UnitZ()), 3.0);
    EXPECT_GT(plane.offset, 1.55);
    EXPECT_LT(plane.offset, 1.90);
    EXPECT_GT(plane.inliers, 10000);
    std::vector<int> kept;
    RemoveGround(points, AllIndices(points), plane, config, &kept);
    // A third or more of a driving scan is road.
    EXPECT_LT(double(kept.size()), 0.75 * double(points.cols()));
    EXPECT_GT(double(kept.size()), 0.2 * double(points.cols()));
}

}  // namespace
}  // namespace frustum3d
