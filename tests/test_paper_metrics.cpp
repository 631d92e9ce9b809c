// Paper metrics: R^2 (scikit-learn's definition), MAE, IoU summaries, ATE / ASE / AOE.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "frustum3d/eval/paper_metrics.hpp"

namespace frustum3d {
namespace {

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

}  // namespace
}  // namespace frustum3d
