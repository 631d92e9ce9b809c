// Ground removal: RANSAC + least-squares plane on synthetic tilted roads with objects, the normal
// cone rejecting a wall, determinism, degenerate input, the removal rule, and a real KITTI scan.
//
// Labels beside unit (tests/CMakeLists.txt; gtest patterns, ':' between):
// ctest-label real-data: Ground.RealKittiScan

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <numeric>
#include <random>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "frustum3d/core/base/random.hpp"
#include "frustum3d/core/segmentation/ground.hpp"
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

// The plane's z under a point: a level road 1.8 m below the sensor, a 5 % slope along x, and
// none for an invalid or a vertical plane.
TEST(Ground, HeightAtIsThePlanesZ) {
    GroundPlane level;
    level.valid = true;
    level.offset = 1.8;  // z + 1.8 = 0
    EXPECT_DOUBLE_EQ(level.HeightAt(12.0, -7.0), -1.8);
    GroundPlane slope;
    slope.valid = true;
    slope.normal = Eigen::Vector3d(-0.05, 0.0, 1.0).normalized();
    slope.offset = 1.8 * slope.normal.z();
    EXPECT_NEAR(slope.HeightAt(20.0, 3.0), -1.8 + 0.05 * 20.0, 1e-12);
    EXPECT_NEAR(slope.SignedDistance({20.0, 3.0, slope.HeightAt(20.0, 3.0)}), 0.0, 1e-12);
    GroundPlane invalid = level;
    invalid.valid = false;
    EXPECT_TRUE(std::isnan(invalid.HeightAt(0.0, 0.0)));
    GroundPlane wall;
    wall.valid = true;
    wall.normal = Eigen::Vector3d::UnitX();
    EXPECT_TRUE(std::isnan(wall.HeightAt(0.0, 0.0)));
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

// Today's fit as it was first written (before the structure-of-arrays, branch-free, screened and
// AVX2 version): 3 x M double candidates, every hypothesis scored in double, a branch per point.
// The fast fit must give its plane. (The draws are the library's UniformBelow.)
int ReferenceScore(const Eigen::Matrix3Xd& pts, const Eigen::Vector3d& n, double d,
                   const GroundConfig& c) {
    int score = 0;
    for (Eigen::Index i = 0; i < pts.cols(); ++i) {
        const double dist = n.x() * pts(0, i) + n.y() * pts(1, i) + n.z() * pts(2, i) + d;
        if (std::abs(dist) <= c.inlier_distance) {
            ++score;
        } else if (dist < -c.below_margin) {
            --score;
        }
    }
    return score;
}

bool ReferenceRefit(const Eigen::Matrix3Xd& pts, double band, Eigen::Vector3d* n, double* d) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
    Eigen::Index count = 0;
    const Eigen::Vector3d shift = -(*d) * (*n);
    for (Eigen::Index i = 0; i < pts.cols(); ++i) {
        const Eigen::Vector3d p = pts.col(i);
        if (std::abs(n->dot(p) + *d) > band) continue;
        sum += p - shift;
        outer.noalias() += (p - shift) * (p - shift).transpose();
        ++count;
    }
    if (count < 3) return false;
    const Eigen::Vector3d mean = sum / double(count);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(outer / double(count) -
                                                                mean * mean.transpose());
    Eigen::Vector3d normal = solver.eigenvectors().col(0);
    if (solver.info() != Eigen::Success || !normal.allFinite() || normal.norm() < 0.5) return false;
    normal.normalize();
    if (normal.z() < 0.0) normal = -normal;
    *n = normal;
    *d = -normal.dot(mean + shift);
    return true;
}

GroundPlane ReferenceFit(const Points& points, const GroundConfig& c) {
    std::vector<Eigen::Vector3d> kept;
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
        const Eigen::Vector3d p = points.col(i).cast<double>();
        if (p.allFinite() && p.head<2>().squaredNorm() <= c.fit_range * c.fit_range &&
            p.z() < c.max_height) {
            kept.push_back(p);
        }
    }
    GroundPlane plane;
    const auto m = Eigen::Index(kept.size());
    if (m < 3) return plane;
    Eigen::Matrix3Xd candidates(3, m);
    for (Eigen::Index i = 0; i < m; ++i) candidates.col(i) = kept[size_t(i)];
    std::mt19937_64 rng(c.seed);
    std::vector<int> order(static_cast<size_t>(m));
    std::iota(order.begin(), order.end(), 0);
    const Eigen::Index k = std::min<Eigen::Index>(m, c.sample_points);
    for (Eigen::Index i = 0; k < m && i < k; ++i) {
        std::swap(order[size_t(i)],
                  order[size_t(i + Eigen::Index(UniformBelow(rng, std::uint64_t(m - i))))]);
    }
    Eigen::Matrix3Xd subset(3, k);
    for (Eigen::Index i = 0; i < k; ++i) subset.col(i) = candidates.col(order[size_t(i)]);
    const double min_cos = std::cos(c.max_normal_angle_deg * kDeg);
    int best = std::numeric_limits<int>::min(), accepted = 0;
    Eigen::Vector3d best_n = Eigen::Vector3d::UnitZ();
    double best_d = 0.0;
    for (long long draw = 0; draw < 20LL * c.iterations && accepted < c.iterations; ++draw) {
        Eigen::Index at[3];
        for (auto& i : at) i = Eigen::Index(UniformBelow(rng, std::uint64_t(k)));
        if (at[0] == at[1] || at[0] == at[2] || at[1] == at[2]) continue;
        const Eigen::Vector3d a = subset.col(at[0]);
        const Eigen::Vector3d u = subset.col(at[1]) - a, v = subset.col(at[2]) - a;
        Eigen::Vector3d n = u.cross(v);
        const double norm = n.norm();
        if (!(norm > 1e-9 * u.squaredNorm() + 1e-12)) continue;
        n /= norm;
        if (n.z() < 0.0) n = -n;
        if (n.z() < min_cos) continue;
        ++accepted;
        const int score = ReferenceScore(subset, n, -n.dot(a), c);
        if (score > best) std::tie(best, best_n, best_d) = std::make_tuple(score, n, -n.dot(a));
    }
    if (best == std::numeric_limits<int>::min()) return plane;
    for (int r = 0; r < c.refine_iterations; ++r) {
        Eigen::Vector3d n = best_n;
        double d = best_d;
        if (!ReferenceRefit(candidates, c.inlier_distance, &n, &d) || n.z() < min_cos) break;
        std::tie(best_n, best_d) = std::make_tuple(n, d);
    }
    plane.normal = best_n;
    plane.offset = best_d;
    for (Eigen::Index i = 0; i < m; ++i) {
        plane.inliers += std::abs(best_n.dot(candidates.col(i)) + best_d) <= c.inlier_distance;
    }
    plane.valid = plane.inliers >= std::max(3, c.min_inliers);
    return plane;
}

void ExpectTheReferencePlane(const Points& points, const GroundConfig& config,
                             const std::string& what) {
    const GroundPlane expected = ReferenceFit(points, config);
    const GroundPlane actual = FitGroundPlane(points, config);
    EXPECT_EQ(actual.valid, expected.valid) << what;
    EXPECT_EQ(actual.inliers, expected.inliers) << what;
    // The same hypothesis wins (a different one would leave the two refits ~1e-5 apart); the
    // refit's sums only add up in another order (four lanes).
    EXPECT_LT((actual.normal - expected.normal).norm(), 1e-9) << what;
    EXPECT_NEAR(actual.offset, expected.offset, 1e-9) << what;
    // A strided view of the same points (numpy's (N, 4) layout) gives the same bits.
    Eigen::Matrix4Xf wide = Eigen::Matrix4Xf::Zero(4, points.cols());
    wide.topRows<3>() = points;
    const Eigen::Map<const Points, Eigen::Unaligned, Eigen::OuterStride<>> view(
        wide.data(), 3, wide.cols(), Eigen::OuterStride<>(4));
    const GroundPlane strided = FitGroundPlane(view, config);
    EXPECT_EQ(strided.normal, actual.normal) << what;
    EXPECT_EQ(strided.offset, actual.offset) << what;
    EXPECT_EQ(strided.inliers, actual.inliers) << what;
}

// The KITTI Velodyne is mounted 1.73 m above the road: the fitted plane must say so.
TEST(Ground, RealKittiScan) {
    FRUSTUM3D_REQUIRE_SHARED("data/kitti/training/velodyne/000000.bin");
    const Points points =
        testing::ReadScanXyz(testing::SharedDir() / "data/kitti/training/velodyne/000000.bin", 4);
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

// The fast fit gives the plane of the reference on every real scan of ../shared (KITTI
// Velodyne, PandaSet's Pandar64, nuScenes' 32-beam), and on synthetic roads with NaN points.
TEST(Ground, FastFitGivesTheReferencePlaneOnRealScans) {
    FRUSTUM3D_REQUIRE_SHARED("data/kitti/training/velodyne/000000.bin");
    const auto data = testing::SharedDir() / "data";
    std::vector<std::pair<std::filesystem::path, int>> scans;  // file, floats per point
    for (const auto& e : std::filesystem::directory_iterator(data / "kitti/training/velodyne")) {
        scans.push_back({e.path(), 4});
    }
    for (const char* set : {"nuscenes-pandaset", "nuscenes-sample"}) {
        const auto folder = data / set / "samples/LIDAR_TOP";
        if (!std::filesystem::exists(folder)) continue;
        std::vector<std::filesystem::path> files;
        for (const auto& e : std::filesystem::directory_iterator(folder)) files.push_back(e.path());
        std::sort(files.begin(), files.end());
        for (size_t i = 0; i < files.size(); i += 5) scans.push_back({files[i], 5});
    }
    ASSERT_GE(scans.size(), 12u);
    for (const auto& [path, floats] : scans) {
        const Points points = testing::ReadScanXyz(path, floats);
        ExpectTheReferencePlane(points, GroundConfig{}, path.filename().string());
        GroundConfig all;
        all.sample_points = 1 << 30;  // every candidate scores, no subset
        all.iterations = 50;
        ExpectTheReferencePlane(points, all, path.filename().string() + " (no subset)");
    }
}

TEST(Ground, FastFitGivesTheReferencePlaneOnSyntheticRoads) {
    for (const std::uint64_t seed : {1u, 2u, 3u}) {
        Scene s = TiltedRoad(20000, 3000, 4.0 * double(seed), 0.03, seed);
        s.points(0, 5) = std::numeric_limits<float>::quiet_NaN();
        s.points(2, 9) = std::numeric_limits<float>::infinity();
        ExpectTheReferencePlane(s.points, GroundConfig{}, "seed " + std::to_string(seed));
    }
}

}  // namespace
}  // namespace frustum3d
