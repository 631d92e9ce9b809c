// Paper metrics: R^2 (scikit-learn's definition), MAE, IoU summaries, ATE / ASE / AOE, and the
// heading's axis against the best constant axis (a brute-force search as the reference).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "frustum3d/core/geometry/transform.hpp"
#include "frustum3d/eval/paper_metrics.hpp"

namespace frustum3d {
namespace {

constexpr double kPi = std::numbers::pi;

Box3D MakeBox(double x, double y, double yaw) {
    Box3D box;
    box.center = {x, y, 0};
    box.w = 2;
    box.l = 4;
    box.h = 2;
    box.yaw = yaw;
    return box;
}

TEST(PaperMetrics, RSquaredByHand) {
    // truth 1, 2, 3 (mean 2, SS_tot 2); prediction 1, 2, 4 (SS_res 1): R^2 = 0.5.
    EXPECT_NEAR(RSquared({1, 2, 3}, {1, 2, 4}), 0.5, 1e-15);
    EXPECT_NEAR(RSquared({1, 2, 3}, {1, 2, 3}), 1.0, 1e-15);
    EXPECT_NEAR(RSquared({1, 2, 3}, {2, 2, 2}), 0.0, 1e-15);  // predicting the mean
    EXPECT_LT(RSquared({1, 2, 3}, {3, 2, 1}), 0.0);           // worse than the mean
    EXPECT_EQ(RSquared({5, 5}, {5, 5}), 1.0);
    EXPECT_EQ(RSquared({5, 5}, {5, 6}), 0.0);
    EXPECT_TRUE(std::isnan(RSquared({}, {})));
    EXPECT_NEAR(MeanAbsoluteError({1, 2, 3}, {2, 2, 5}), 1.0, 1e-15);
}

TEST(PaperMetrics, PerfectPredictionsAndKnownErrors) {
    const std::vector<Box3D> truth = {MakeBox(10, 0, 0.1), MakeBox(20, 5, -3.0),
                                      MakeBox(5, -5, 1.5)};
    const BoxMetrics perfect = ComputeBoxMetrics(truth, truth);
    EXPECT_EQ(perfect.instances, 3);
    EXPECT_NEAR(perfect.iou3d_mean, 1.0, 1e-9);
    EXPECT_NEAR(perfect.r2_mean, 1.0, 1e-12);
    EXPECT_EQ(perfect.iou3d_ge_07, 1.0);
    EXPECT_NEAR(perfect.ate + perfect.ase + perfect.aoe, 0.0, 1e-12);

    // Shift every box 1 m along its heading and turn it across the +-pi seam.
    std::vector<Box3D> predicted = truth;
    for (Box3D& box : predicted) box.center.x() += 1.0;
    predicted[1].yaw = 3.0;  // |3.0 - (-3.0)| wraps to 2 pi - 6
    const BoxMetrics m = ComputeBoxMetrics(truth, predicted);
    EXPECT_NEAR(m.ate, 1.0, 1e-12);
    EXPECT_NEAR(m.ase, 0.0, 1e-12);
    EXPECT_NEAR(m.aoe, (2 * std::numbers::pi - 6.0) / 3.0, 1e-12);
    EXPECT_NEAR(m.mae[6], m.aoe, 1e-15);  // the yaw MAE is wrapped
    EXPECT_NEAR(m.mae[0], 1.0, 1e-12);
    EXPECT_LT(m.r2[6], 0.9);  // the raw-angle R^2 punishes the seam, as in the paper
    ASSERT_EQ(m.iou3d.size(), 3u);
    EXPECT_NEAR(m.iou3d[0], Iou3D(truth[0], predicted[0]), 1e-15);
    EXPECT_THROW(ComputeBoxMetrics(truth, {}), std::invalid_argument);
    EXPECT_TRUE(std::isnan(ComputeBoxMetrics({}, {}).iou3d_mean));
    EXPECT_TRUE(std::isnan(ComputeBoxMetrics({}, {}).ate_median));
    // The median centre error: centre errors 1, 1 and 7 m give median 1, mean 3.
    predicted[2].center.x() += 6.0;
    const BoxMetrics far = ComputeBoxMetrics(truth, predicted);
    EXPECT_NEAR(far.ate, 3.0, 1e-12);
    EXPECT_NEAR(far.ate_median, 1.0, 1e-12);
}

// ---- The heading's axis against the best constant axis ----

std::vector<Box3D> BoxesWithYaws(const std::vector<double>& yaws) {
    std::vector<Box3D> boxes;
    for (size_t i = 0; i < yaws.size(); ++i) boxes.push_back(MakeBox(double(i), 0.0, yaws[i]));
    return boxes;
}

// The truths whose axis lies within `tolerance` of `axis` (mod pi), counted one by one.
int CountNear(const std::vector<Box3D>& truth, double axis, double tolerance) {
    int count = 0;
    for (const Box3D& box : truth) count += HeadingDifferenceModPi(box.yaw, axis) <= tolerance;
    return count;
}

// Random yaws in (-pi, pi]: a uniform share, and clusters near 0, near +-pi (the two ends of the
// range, one axis) and near pi / 2.
std::vector<double> RandomYaws(int n, std::mt19937_64* rng) {
    std::uniform_real_distribution<double> uniform(-kPi, kPi);
    std::uniform_int_distribution<int> kind(0, 4);
    std::normal_distribution<double> spread(0.0, 0.15);
    std::vector<double> yaws;
    for (int i = 0; i < n; ++i) {
        switch (kind(*rng)) {
            case 0:
                yaws.push_back(uniform(*rng));
                break;
            case 1:
                yaws.push_back(spread(*rng));  // near 0, both signs
                break;
            case 2:
                yaws.push_back(kPi - std::abs(spread(*rng)));  // just below pi
                break;
            case 3:
                yaws.push_back(-kPi + std::abs(spread(*rng)));  // just above -pi
                break;
            default:
                yaws.push_back(0.5 * kPi + spread(*rng));
                break;
        }
    }
    return yaws;
}

TEST(HeadingAxisMetrics, ShareRightIsADirectCount) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> uniform(-kPi, kPi);
    std::normal_distribution<double> error(0.0, 0.4);
    std::bernoulli_distribution flip(0.3);
    for (const int n : {1, 7, 250}) {
        std::vector<Box3D> truth, predicted;
        int right = 0;
        for (int i = 0; i < n; ++i) {
            const double yaw = uniform(rng);
            const double guess = WrapAngle(yaw + error(rng) + (flip(rng) ? kPi : 0.0));
            truth.push_back(MakeBox(i, 0, yaw));
            predicted.push_back(MakeBox(i, 1, guess));
            // The axis error by hand: |difference| folded into [0, pi/2].
            double d = std::fmod(std::abs(yaw - guess), kPi);
            d = std::min(d, kPi - d);
            right += d <= kHeadingAxisTolerance;
        }
        const HeadingAxisMetrics m = ComputeHeadingAxisMetrics(truth, predicted);
        EXPECT_EQ(m.objects, n);
        EXPECT_DOUBLE_EQ(m.share_right, double(right) / n) << n;
        // Another tolerance counts again.
        int right_wide = 0;
        for (int i = 0; i < n; ++i)
            right_wide +=
                HeadingDifferenceModPi(truth[size_t(i)].yaw, predicted[size_t(i)].yaw) <= 0.7;
        EXPECT_DOUBLE_EQ(ComputeHeadingAxisMetrics(truth, predicted, 0.7).share_right,
                         double(right_wide) / n);
    }
    // A reversed heading is the same axis; a quarter turn is the worst.
    const std::vector<Box3D> truth = BoxesWithYaws({0.2, 0.2, 0.2, 0.2});
    const std::vector<Box3D> predicted = BoxesWithYaws({0.2, 0.2 - kPi, 0.2 + 0.5 * kPi, 0.45});
    EXPECT_DOUBLE_EQ(ComputeHeadingAxisMetrics(truth, predicted).share_right, 0.75);
}

// The best constant axis against a brute-force search over 3600 axes in [0, pi): the function is
// exact, so it holds at least as many truths as the best grid axis, and no more than the best
// grid axis with the tolerance widened by half a grid step (every axis lies within half a step of
// a grid one). The returned axis holds the returned share when recounted (with 1e-9 of slack:
// the arc's ends lie on truths, at exactly the tolerance), and the share equals an O(n^2) search
// over every arc that starts at a truth's axis.
TEST(HeadingAxisMetrics, BestConstantAxisMatchesABruteForceSearch) {
    constexpr int kGrid = 3600;
    const double step = kPi / kGrid;
    std::mt19937_64 rng(12);
    int cases = 0, grid_lower = 0;
    for (const double tolerance : {0.3, 0.05, 1.0}) {
        for (const int n : {1, 2, 5, 20, 60, 200}) {
            for (int repeat = 0; repeat < 4; ++repeat) {
                const std::vector<Box3D> truth = BoxesWithYaws(RandomYaws(n, &rng));
                std::vector<Box3D> predicted = truth;
                for (Box3D& box : predicted) box.yaw = WrapAngle(box.yaw + 1.0);
                const HeadingAxisMetrics m = ComputeHeadingAxisMetrics(truth, predicted, tolerance);
                const std::string where = "tolerance " + std::to_string(tolerance) + " n " +
                                          std::to_string(n) + " repeat " + std::to_string(repeat);
                ASSERT_EQ(m.objects, n) << where;
                const int held = int(std::lround(m.constant_share * n));
                EXPECT_NEAR(m.constant_share * n, held, 1e-9) << where;
                EXPECT_GE(m.constant_axis, 0.0) << where;
                EXPECT_LT(m.constant_axis, kPi) << where;
                EXPECT_EQ(CountNear(truth, m.constant_axis, tolerance + 1e-9), held) << where;

                int grid_best = 0, grid_wide = 0;
                for (int g = 0; g < kGrid; ++g) {
                    grid_best = std::max(grid_best, CountNear(truth, g * step, tolerance));
                    grid_wide =
                        std::max(grid_wide, CountNear(truth, g * step, tolerance + 0.5 * step));
                }
                EXPECT_GE(held, grid_best) << where;
                EXPECT_LE(held, grid_wide) << where;
                grid_lower += grid_best < held;

                int exact = 0;
                for (const Box3D& box : truth)
                    exact =
                        std::max(exact, CountNear(truth, box.yaw + tolerance, tolerance + 1e-9));
                EXPECT_EQ(held, exact) << where;
                ++cases;
            }
        }
    }
    EXPECT_EQ(cases, 72);
    std::printf(
        "[ measured ] the 3600-axis grid held fewer truths than the exact axis in %d of %d "
        "sets\n",
        grid_lower, cases);
}

// Axes near 0 and near +-pi are one cluster across the wrap.
TEST(HeadingAxisMetrics, TheBestArcCrossesTheWrap) {
    const std::vector<Box3D> truth =
        BoxesWithYaws({0.02, -0.03, kPi - 0.01, -kPi + 0.04, 0.1, 3.1, -3.12, 1.5, 1.6});
    const HeadingAxisMetrics m = ComputeHeadingAxisMetrics(truth, truth);
    EXPECT_EQ(m.objects, 9);
    EXPECT_DOUBLE_EQ(m.share_right, 1.0);
    EXPECT_DOUBLE_EQ(m.constant_share, 7.0 / 9.0);
    EXPECT_LE(HeadingDifferenceModPi(m.constant_axis, 0.0), kHeadingAxisTolerance);
    EXPECT_EQ(CountNear(truth, m.constant_axis, kHeadingAxisTolerance + 1e-9), 7);
    // A tolerance too small for the cluster's spread (0.1 to -0.04, 0.14 wide) holds fewer.
    EXPECT_LT(ComputeHeadingAxisMetrics(truth, truth, 0.05).constant_share, 7.0 / 9.0);
    // A tolerance of a quarter turn holds every axis.
    EXPECT_DOUBLE_EQ(ComputeHeadingAxisMetrics(truth, truth, 0.5 * kPi).constant_share, 1.0);
}

// Parallel truths, whichever way they face, share one axis: a constant is right for all of them.
TEST(HeadingAxisMetrics, ParallelTruthsGiveConstantShareOne) {
    std::mt19937_64 rng(13);
    std::bernoulli_distribution reverse(0.5);
    for (const double axis : {0.0, 0.8, 0.5 * kPi, kPi - 1e-3, -2.5}) {
        std::vector<double> yaws;
        for (int i = 0; i < 40; ++i) yaws.push_back(WrapAngle(axis + (reverse(rng) ? kPi : 0.0)));
        yaws.push_back(axis + kPi);  // unwrapped, beyond pi
        yaws.push_back(axis - kPi);
        const std::vector<Box3D> truth = BoxesWithYaws(yaws);
        std::vector<Box3D> predicted = truth;
        for (Box3D& box : predicted) box.yaw += 0.5 * kPi;  // every one wrong
        const HeadingAxisMetrics m = ComputeHeadingAxisMetrics(truth, predicted);
        EXPECT_EQ(m.objects, 42);
        EXPECT_DOUBLE_EQ(m.constant_share, 1.0) << axis;
        EXPECT_DOUBLE_EQ(m.share_right, 0.0) << axis;
        EXPECT_LE(HeadingDifferenceModPi(m.constant_axis, axis), kHeadingAxisTolerance + 1e-9)
            << axis;
    }
}

TEST(HeadingAxisMetrics, EmptyMismatchedAndBadTolerance) {
    const HeadingAxisMetrics empty = ComputeHeadingAxisMetrics({}, {});
    EXPECT_EQ(empty.objects, 0);
    EXPECT_TRUE(std::isnan(empty.share_right));
    EXPECT_TRUE(std::isnan(empty.constant_share));
    EXPECT_TRUE(std::isnan(empty.constant_axis));
    const std::vector<Box3D> two = BoxesWithYaws({0.1, 0.2});
    EXPECT_THROW(ComputeHeadingAxisMetrics(two, BoxesWithYaws({0.1})), std::invalid_argument);
    EXPECT_THROW(ComputeHeadingAxisMetrics({}, two), std::invalid_argument);
    EXPECT_THROW(ComputeHeadingAxisMetrics(two, two, -0.1), std::invalid_argument);
    EXPECT_THROW(ComputeHeadingAxisMetrics(two, two, std::numeric_limits<double>::quiet_NaN()),
                 std::invalid_argument);
    // One object: it is its own best constant.
    const HeadingAxisMetrics one =
        ComputeHeadingAxisMetrics({MakeBox(0, 0, -2.0)}, {MakeBox(0, 0, 0.0)});
    EXPECT_EQ(one.objects, 1);
    EXPECT_DOUBLE_EQ(one.share_right, 0.0);  // 2 rad apart: pi - 2 = 1.14 mod pi
    EXPECT_DOUBLE_EQ(one.constant_share, 1.0);
    EXPECT_LE(HeadingDifferenceModPi(one.constant_axis, -2.0), kHeadingAxisTolerance + 1e-9);
    // 3 rad apart is 0.14 mod pi: right.
    EXPECT_DOUBLE_EQ(
        ComputeHeadingAxisMetrics({MakeBox(0, 0, -2.0)}, {MakeBox(0, 0, 1.0)}).share_right, 1.0);
}

TEST(HeadingAxisMetrics, BoxMetricsCarryThem) {
    std::mt19937_64 rng(14);
    const std::vector<Box3D> truth = BoxesWithYaws(RandomYaws(80, &rng));
    std::vector<Box3D> predicted = truth;
    std::normal_distribution<double> error(0.0, 0.5);
    for (Box3D& box : predicted) box.yaw = WrapAngle(box.yaw + error(rng));
    const HeadingAxisMetrics direct = ComputeHeadingAxisMetrics(truth, predicted);
    const BoxMetrics m = ComputeBoxMetrics(truth, predicted);
    EXPECT_EQ(m.heading.objects, 80);
    EXPECT_EQ(m.heading.share_right, direct.share_right);
    EXPECT_EQ(m.heading.constant_share, direct.constant_share);
    EXPECT_EQ(m.heading.constant_axis, direct.constant_axis);
    EXPECT_GT(m.heading.share_right, 0.0);
    EXPECT_LT(m.heading.share_right, 1.0);
    EXPECT_GT(m.heading.constant_share, 0.0);
    EXPECT_LT(m.heading.constant_share, 1.0);
    const BoxMetrics none = ComputeBoxMetrics({}, {});
    EXPECT_EQ(none.heading.objects, 0);
    EXPECT_TRUE(std::isnan(none.heading.share_right));
    EXPECT_TRUE(std::isnan(none.heading.constant_share));
}

}  // namespace
}  // namespace frustum3d
