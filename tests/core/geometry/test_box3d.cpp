// Box3D geometry: corners, containment, exact rotated BEV / 3D IoU against hand-computed cases and
// a Monte Carlo reference, nuScenes aligned-size IoU and heading differences.
//
// Labels beside unit (tests/CMakeLists.txt; gtest patterns, ':' between):
// ctest-label slow: Box3D.AgreesWithMonteCarloOnRandomPairs

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "frustum3d/core/geometry/box3d.hpp"

namespace frustum3d {
namespace {

Box3D MakeBox(double x, double y, double z, double w, double l, double h, double yaw) {
    Box3D box;
    box.center = {x, y, z};
    box.w = w;
    box.l = l;
    box.h = h;
    box.yaw = yaw;
    return box;
}

TEST(Box3D, CornersFollowTheDocumentedOrder) {
    const Box3D box = MakeBox(1, 2, 3, 2, 4, 6, 0.0);
    const auto c = BoxCorners(box);
    EXPECT_TRUE(c[0].isApprox(Eigen::Vector3d(3, 3, 0)));   // front-left bottom
    EXPECT_TRUE(c[1].isApprox(Eigen::Vector3d(-1, 3, 0)));  // rear-left bottom
    EXPECT_TRUE(c[2].isApprox(Eigen::Vector3d(-1, 1, 0)));  // rear-right bottom
    EXPECT_TRUE(c[3].isApprox(Eigen::Vector3d(3, 1, 0)));   // front-right bottom
    for (int i = 0; i < 4; ++i) {
        EXPECT_DOUBLE_EQ(c[i + 4].z(), 6.0);
        EXPECT_TRUE(c[i + 4].head<2>().isApprox(c[i].head<2>()));
    }
    // Rotated by 90 degrees the front (+l) points along +y.
    const auto r = BoxCorners(MakeBox(0, 0, 0, 2, 4, 2, std::numbers::pi / 2));
    EXPECT_NEAR(r[0].x(), -1.0, 1e-12);
    EXPECT_NEAR(r[0].y(), 2.0, 1e-12);
    const std::vector<Eigen::Vector2d> bev = {r[0].head<2>(), r[1].head<2>(), r[2].head<2>(),
                                              r[3].head<2>()};
    EXPECT_NEAR(PolygonArea(bev), 8.0, 1e-12);  // positive: counter-clockwise
}

TEST(Box3D, ContainsAndCounts) {
    const Box3D box = MakeBox(10, 0, 0, 2, 4, 2, std::numbers::pi / 4);
    EXPECT_TRUE(BoxContains(box, {10, 0, 0}));
    const Eigen::Vector3d along =
        Eigen::Vector3d(10, 0, 0) + 1.9 * Eigen::Vector3d(1, 1, 0) / std::sqrt(2.0);
    EXPECT_TRUE(BoxContains(box, along));
    EXPECT_FALSE(BoxContains(box, {11.9, 0, 0}));  // beyond the half-width across the heading
    EXPECT_FALSE(BoxContains(box, {10, 0, 1.01}));
    EXPECT_TRUE(BoxContains(box, {10, 0, 1.01}, 0.02));
    Points points(3, 4);
    points << 10, 10, 11.9, 10, 0, 0, 0, 0, 0, 0.5, 0, 1.5;
    EXPECT_EQ(CountPointsInBox(points, box), 2);
    EXPECT_EQ(CountPointsInBox(Points(3, 0), box), 0);
}

TEST(Box3D, IdenticalBoxesHaveIouOne) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> pos(-50, 50), size(0.3, 12), yaw(-4, 4);
    for (int i = 0; i < 200; ++i) {
        const Box3D box =
            MakeBox(pos(rng), pos(rng), pos(rng), size(rng), size(rng), size(rng), yaw(rng));
        EXPECT_NEAR(Iou3D(box, box), 1.0, 1e-9);
        EXPECT_NEAR(BevIou(box, box), 1.0, 1e-9);
        EXPECT_NEAR(AlignedSizeIou(box, box), 1.0, 1e-12);
    }
}

TEST(Box3D, DisjointBoxesHaveIouZero) {
    const Box3D a = MakeBox(0, 0, 0, 2, 4, 2, 0.3);
    EXPECT_EQ(Iou3D(a, MakeBox(10, 0, 0, 2, 4, 2, 0.3)), 0.0);
    EXPECT_EQ(BevIou(a, MakeBox(0, 10, 0, 2, 4, 2, 1.0)), 0.0);
    // Same footprint, stacked without vertical overlap: BEV 1, 3D 0.
    const Box3D above = MakeBox(0, 0, 2.5, 2, 4, 2, 0.3);
    EXPECT_NEAR(BevIou(a, above), 1.0, 1e-9);
    EXPECT_EQ(Iou3D(a, above), 0.0);
}

TEST(Box3D, ContainmentGivesVolumeRatio) {
    const Box3D big = MakeBox(0, 0, 0, 4, 8, 4, 0.7);
    const Box3D small = MakeBox(0.5, 0.2, 0.1, 1, 2, 1, 0.7 + 0.4);
    EXPECT_NEAR(Iou3D(big, small), small.Volume() / big.Volume(), 1e-9);
    EXPECT_NEAR(BevIou(small, big), (1.0 * 2.0) / (4.0 * 8.0), 1e-9);
}

TEST(Box3D, HandComputedRotatedCases) {
    // A square and the same square turned by 45 degrees meet in a regular octagon: IoU = 1/sqrt(2).
    const Box3D square = MakeBox(0, 0, 0, 2, 2, 1, 0.0);
    const Box3D turned = MakeBox(0, 0, 0, 2, 2, 1, std::numbers::pi / 4);
    EXPECT_NEAR(BevIntersectionArea(square, turned), 8.0 * (std::sqrt(2.0) - 1.0), 1e-9);
    EXPECT_NEAR(BevIou(square, turned), 1.0 / std::sqrt(2.0), 1e-9);
    EXPECT_NEAR(Iou3D(square, turned), 1.0 / std::sqrt(2.0), 1e-9);
    // Shifted along the heading by 1 m and up by 1 m: BEV 6 / 10, 3D 6 / 26.
    const Box3D a = MakeBox(0, 0, 0, 2, 4, 2, 0.0);
    const Box3D b = MakeBox(1, 0, 1, 2, 4, 2, 0.0);
    EXPECT_NEAR(BevIou(a, b), 0.6, 1e-12);
    EXPECT_NEAR(Iou3D(a, b), 6.0 / 26.0, 1e-12);
    // The same shift with both boxes turned by 30 degrees about the same origin changes nothing.
    const double t = std::numbers::pi / 6;
    const Box3D ra = MakeBox(0, 0, 0, 2, 4, 2, t);
    const Box3D rb = MakeBox(std::cos(t), std::sin(t), 1, 2, 4, 2, t);
    EXPECT_NEAR(Iou3D(ra, rb), 6.0 / 26.0, 1e-12);
    // A box turned by 90 degrees equals the one with width and length swapped.
    EXPECT_NEAR(
        Iou3D(MakeBox(0, 0, 0, 2, 4, 2, std::numbers::pi / 2), MakeBox(0, 0, 0, 4, 2, 2, 0)), 1.0,
        1e-9);
    // A 2x4 box crossed by the same box turned 90 degrees: the overlap is a 2x2 square.
    EXPECT_NEAR(BevIou(a, MakeBox(0, 0, 0, 2, 4, 2, std::numbers::pi / 2)), 4.0 / 12.0, 1e-9);
    // Front and back are the same box: yaw + pi gives IoU 1.
    EXPECT_NEAR(Iou3D(ra, MakeBox(0, 0, 0, 2, 4, 2, t + std::numbers::pi)), 1.0, 1e-9);
}

TEST(Box3D, AgreesWithMonteCarloOnRandomPairs) {
    std::mt19937_64 rng(2021);
    std::uniform_real_distribution<double> offset(-2.5, 2.5), zoff(-1.0, 1.0), width(0.5, 3.0),
        length(1.0, 6.0), height(0.5, 3.0), yaw(-std::numbers::pi, std::numbers::pi),
        unit(-0.5, 0.5);
    constexpr int kPairs = 1000;
    constexpr int kSamples = 100000;
    double worst = 0.0;
    int overlapping = 0;
    for (int pair = 0; pair < kPairs; ++pair) {
        const Box3D a = MakeBox(0, 0, 0, width(rng), length(rng), height(rng), yaw(rng));
        const Box3D b = MakeBox(offset(rng), offset(rng), zoff(rng), width(rng), length(rng),
                                height(rng), yaw(rng));
        // Sample uniformly inside a; the share inside b estimates intersection / volume(a).
        const double c = std::cos(a.yaw), s = std::sin(a.yaw);
        int inside = 0;
        for (int i = 0; i < kSamples; ++i) {
            const double lx = unit(rng) * a.l, ly = unit(rng) * a.w, lz = unit(rng) * a.h;
            const Eigen::Vector3d p(c * lx - s * ly, s * lx + c * ly, lz);
            inside += BoxContains(b, p);
        }
        const double inter = a.Volume() * inside / kSamples;
        const double estimate = inter / (a.Volume() + b.Volume() - inter);
        const double exact = Iou3D(a, b);
        worst = std::max(worst, std::abs(exact - estimate));
        overlapping += exact > 0.0;
        ASSERT_LT(std::abs(exact - estimate), 0.01) << "pair " << pair;
    }
    EXPECT_GT(overlapping, kPairs / 2);  // the test must exercise overlaps, not only zeros
    RecordProperty("worst_abs_difference", std::to_string(worst));
}

TEST(Box3D, AlignedSizeIouIsNuScenesScaleIou) {
    const Box3D a = MakeBox(0, 0, 0, 1, 2, 3, 0.0);
    const Box3D b = MakeBox(50, -3, 2, 2, 2, 3, 2.0);  // position and heading are ignored
    EXPECT_NEAR(AlignedSizeIou(a, b), 0.5, 1e-12);
    EXPECT_NEAR(1.0 - AlignedSizeIou(a, a), 0.0, 1e-12);
}

TEST(Box3D, HeadingDifferenceIsWrapped) {
    EXPECT_NEAR(HeadingDifference(3.1, -3.1), 2 * std::numbers::pi - 6.2, 1e-12);
    EXPECT_NEAR(HeadingDifference(0.0, std::numbers::pi), std::numbers::pi, 1e-12);
    EXPECT_NEAR(HeadingDifference(0.25, 0.25 + 4 * std::numbers::pi), 0.0, 1e-12);
    EXPECT_NEAR(HeadingDifferenceModPi(0.0, std::numbers::pi - 0.1), 0.1, 1e-12);
    EXPECT_NEAR(HeadingDifferenceModPi(0.0, 0.3), 0.3, 1e-12);
}

TEST(Box3D, DegenerateBoxes) {
    const Box3D flat = MakeBox(0, 0, 0, 2, 4, 0, 0);
    EXPECT_FALSE(IsValidBox(flat));
    EXPECT_EQ(Iou3D(flat, MakeBox(0, 0, 0, 2, 4, 2, 0)), 0.0);
    EXPECT_EQ(Iou3D(flat, flat), 0.0);
    Box3D nan_box = MakeBox(0, 0, 0, 1, 1, 1, 0);
    nan_box.center.x() = std::nan("");
    EXPECT_FALSE(IsValidBox(nan_box));
    EXPECT_TRUE(IsValidBox(MakeBox(0, 0, 0, 1, 1, 1, 0)));
    EXPECT_TRUE(ClipConvexPolygon({}, {{0, 0}, {1, 0}, {1, 1}}).empty());
}

}  // namespace
}  // namespace frustum3d
