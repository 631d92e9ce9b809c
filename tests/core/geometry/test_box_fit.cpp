// Step 4's box fit: a box moved along its viewing ray until it holds a share of its cluster's
// points. Known answers on hand-built boxes, and the smallest shift against a brute-force scan.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "frustum3d/core/geometry/box_fit.hpp"

namespace frustum3d {
namespace {

Box3D CarAt(double x, double y, double yaw) {
    Box3D box;
    box.center = {x, y, -0.8};
    box.l = 4.0;
    box.w = 2.0;
    box.h = 1.5;
    box.yaw = yaw;
    return box;
}

BevFootprint FootprintFrom(const std::vector<Eigen::Vector2d>& points) {
    BevFootprint footprint(2, Eigen::Index(points.size()));
    for (size_t i = 0; i < points.size(); ++i)
        footprint.col(Eigen::Index(i)) = points[i].cast<float>();
    return footprint;
}

// Points of `footprint` inside the BEV rectangle of `box`, the plain way.
int Inside(const Box3D& box, const BevFootprint& footprint) {
    const Eigen::Vector2d along(std::cos(box.yaw), std::sin(box.yaw));
    const Eigen::Vector2d across(-along.y(), along.x());
    int count = 0;
    for (Eigen::Index i = 0; i < footprint.cols(); ++i) {
        const Eigen::Vector2d d = footprint.col(i).cast<double>() - box.center.head<2>();
        if (std::abs(d.dot(along)) <= 0.5 * box.l + 1e-9 &&
            std::abs(d.dot(across)) <= 0.5 * box.w + 1e-9)
            ++count;
    }
    return count;
}

// The near face of a car seen head-on at (x, 0): points across y at depth x - 2.
BevFootprint NearFace(double x, int points) {
    std::vector<Eigen::Vector2d> list;
    for (int i = 0; i < points; ++i) list.emplace_back(x - 2.0, -0.9 + 1.8 * i / (points - 1));
    return FootprintFrom(list);
}

TEST(BoxFit, BoxHoldingItsPointsStaysExactly) {
    const Box3D box = CarAt(20.0, 0.0, 0.0);
    const Box3D out = FitBoxToFootprint(box, NearFace(20.0, 30), BoxFitConfig{});
    EXPECT_EQ(out.center, box.center);
    EXPECT_EQ(out.yaw, box.yaw);
}

TEST(BoxFit, TooDeepBoxComesBackToPutTheFaceOnItsNearSide) {
    // The learners put the car 5 m too deep: the face at x = 18 is outside [23, 27].
    const Box3D box = CarAt(25.0, 0.0, 0.0);
    const Box3D out = FitBoxToFootprint(box, NearFace(20.0, 30), BoxFitConfig{});
    // The smallest shift puts the face on the box's near edge: centre at 18 + 2.
    EXPECT_NEAR(out.center.x(), 20.0, 1e-6);
    EXPECT_NEAR(out.center.y(), 0.0, 1e-9);
    EXPECT_EQ(out.center.z(), box.center.z());
    EXPECT_EQ(out.l, box.l);
    EXPECT_EQ(out.w, box.w);
    EXPECT_EQ(out.h, box.h);
    EXPECT_EQ(out.yaw, box.yaw);
}

TEST(BoxFit, TooShallowBoxGoesDeeperAlongItsOwnRay) {
    // A box on a ray at 45 degrees, 4 m short of a cluster around (20, 20) rotated with it.
    const double bearing = std::numbers::pi / 4.0;
    const Eigen::Vector2d ray(std::cos(bearing), std::sin(bearing));
    const Eigen::Vector2d cluster_centre = 28.0 * ray;
    std::vector<Eigen::Vector2d> list;
    for (int i = 0; i < 20; ++i) {
        list.push_back(cluster_centre + Eigen::Vector2d(-ray.y(), ray.x()) * (-0.8 + 0.08 * i));
    }
    const Box3D box = CarAt(24.0 * ray.x(), 24.0 * ray.y(), bearing);
    const Box3D out = FitBoxToFootprint(box, FootprintFrom(list), BoxFitConfig{});
    // The far edge reaches the points: 28 - 2 along the ray.
    EXPECT_NEAR(out.center.head<2>().dot(ray), 26.0, 1e-6);
    EXPECT_NEAR(out.center.head<2>().dot(Eigen::Vector2d(-ray.y(), ray.x())), 0.0, 1e-9);
}

TEST(BoxFit, ShareDecidesHowManyOutliersMayStayOut) {
    // 18 points on the face, 2 stray points 10 m behind it.
    std::vector<Eigen::Vector2d> list;
    for (int i = 0; i < 18; ++i) list.emplace_back(18.0, -0.9 + 0.1 * i);
    list.emplace_back(28.0, 0.0);
    list.emplace_back(28.5, 0.0);
    const BevFootprint footprint = FootprintFrom(list);
    const Box3D box = CarAt(25.0, 0.0, 0.0);
    BoxFitConfig config;
    config.min_share = 0.9;  // 18 of 20: the face alone
    EXPECT_NEAR(FitBoxToFootprint(box, footprint, config).center.x(), 20.0, 1e-6);
    config.min_share = 1.0;  // the box cannot hold the face and the strays: unchanged
    EXPECT_EQ(FitBoxToFootprint(box, footprint, config).center, box.center);
}

TEST(BoxFit, MarginGrowsTheTestedRectangle) {
    const Box3D box = CarAt(25.0, 0.0, 0.0);
    BoxFitConfig config;
    config.margin = 0.5;
    EXPECT_NEAR(FitBoxToFootprint(box, NearFace(20.0, 30), config).center.x(), 20.5, 1e-6);
}

TEST(BoxFit, DegenerateInputLeavesTheBox) {
    const Box3D box = CarAt(25.0, 0.0, 0.0);
    BoxFitConfig off;
    off.min_share = 0.0;
    EXPECT_EQ(FitBoxToFootprint(box, NearFace(20.0, 30), off).center, box.center);
    EXPECT_EQ(FitBoxToFootprint(box, BevFootprint(2, 0), BoxFitConfig{}).center, box.center);
    // A box on the sensor has no viewing ray.
    const Box3D at_sensor = CarAt(0.0, 0.0, 0.0);
    EXPECT_EQ(FitBoxToFootprint(at_sensor, NearFace(20.0, 30), BoxFitConfig{}).center,
              at_sensor.center);
    // A footprint wider than the box: no shift holds it.
    std::vector<Eigen::Vector2d> wide;
    for (int i = 0; i < 10; ++i) wide.emplace_back(18.0, -5.0 + i);
    EXPECT_EQ(FitBoxToFootprint(box, FootprintFrom(wide), BoxFitConfig{}).center, box.center);
    // A share above 1 counts as 1; a NaN share as off.
    BoxFitConfig above;
    above.min_share = 3.0;
    EXPECT_NEAR(FitBoxToFootprint(box, NearFace(20.0, 30), above).center.x(), 20.0, 1e-6);
    BoxFitConfig nan;
    nan.min_share = std::nan("");
    EXPECT_EQ(FitBoxToFootprint(box, NearFace(20.0, 30), nan).center, box.center);
}

TEST(BoxFit, SmallestShiftMatchesABruteForceScan) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    int moved = 0;
    for (int trial = 0; trial < 300; ++trial) {
        const double bearing = 2.0 * std::numbers::pi * unit(rng);
        const double range = 5.0 + 60.0 * unit(rng);
        const Eigen::Vector2d ray(std::cos(bearing), std::sin(bearing));
        const double yaw = 2.0 * std::numbers::pi * unit(rng);
        Box3D box = CarAt(range * ray.x(), range * ray.y(), yaw);
        // A cluster around a point near the box, up to 6 m off along the ray and 1 m across.
        const Eigen::Vector2d centre = (range + 12.0 * unit(rng) - 6.0) * ray +
                                       (2.0 * unit(rng) - 1.0) * Eigen::Vector2d(-ray.y(), ray.x());
        std::vector<Eigen::Vector2d> list;
        const int n = 3 + int(40 * unit(rng));
        for (int i = 0; i < n; ++i) {
            list.push_back(centre + Eigen::Vector2d(3.0 * unit(rng) - 1.5, 1.6 * unit(rng) - 0.8));
        }
        const BevFootprint footprint = FootprintFrom(list);
        BoxFitConfig config;
        config.min_share = 0.5 + 0.5 * unit(rng);
        const int needed = int(std::ceil(config.min_share * n - 1e-9));
        const Box3D out = FitBoxToFootprint(box, footprint, config);
        const Eigen::Vector2d shift = out.center.head<2>() - box.center.head<2>();
        const double t = shift.dot(ray);
        EXPECT_NEAR((shift - t * ray).norm(), 0.0, 1e-9) << "trial " << trial;
        // The brute-force answer: the smallest |t| on a 1 mm grid that holds enough points.
        double best = std::nan("");
        for (int k = 0; k <= 40000; ++k) {
            const double candidate = (k % 2 == 0 ? 1 : -1) * 0.001 * ((k + 1) / 2);
            Box3D moved_box = box;
            moved_box.center.head<2>() += candidate * ray;
            if (Inside(moved_box, footprint) >= needed) {
                best = candidate;
                break;
            }
        }
        if (std::isnan(best)) {
            EXPECT_EQ(out.center, box.center) << "trial " << trial;
            continue;
        }
        if (best != 0.0) ++moved;
        EXPECT_GE(Inside(out, footprint), needed) << "trial " << trial;
        // Exact endpoints: never a larger shift than the grid's, and at most a grid step less.
        EXPECT_LE(std::abs(t), std::abs(best) + 1e-6) << "trial " << trial;
        EXPECT_GE(std::abs(t), std::abs(best) - 0.001 - 1e-6) << "trial " << trial;
    }
    EXPECT_GT(moved, 50);  // the cases exercise the shift, not only boxes that hold already
}

TEST(BoxFit, FootprintKeepsAnEvenSubsampleOfLargeClusters) {
    Points cluster(3, 1000);
    for (Eigen::Index i = 0; i < cluster.cols(); ++i) cluster.col(i) << float(i), -float(i), 1.0f;
    BevFootprint footprint;
    FootprintOf(cluster, &footprint);
    ASSERT_EQ(footprint.cols(), kMaxFootprintPoints);
    EXPECT_EQ(footprint(0, 0), 0.0f);
    EXPECT_EQ(footprint(1, 0), 0.0f);
    // Column k is point floor(k * 1000 / 256): spread over the whole cluster.
    EXPECT_EQ(footprint(0, 255), float(255 * 1000 / 256));
    EXPECT_EQ(footprint(1, 255), -float(255 * 1000 / 256));
    Points small(3, 5);
    small.setRandom();
    FootprintOf(small, &footprint);
    ASSERT_EQ(footprint.cols(), 5);
    EXPECT_EQ(footprint, small.topRows<2>());
    FootprintOf(Points(3, 0), &footprint);
    EXPECT_EQ(footprint.cols(), 0);
}

}  // namespace
}  // namespace frustum3d
