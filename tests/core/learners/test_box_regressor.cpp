// Box regression stage: target encodings and a regressor that recovers boxes from informative
// features.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "frustum3d/core/learners/box_regressor.hpp"

namespace frustum3d {
namespace {

Box3D RandomBox(std::mt19937_64* rng) {
    std::uniform_real_distribution<double> pos(-20, 20), size(1.5, 5), yaw(-3.1, 3.1);
    Box3D box;
    box.center = {pos(*rng), pos(*rng), -1.0};
    box.w = 0.4 * size(*rng);
    box.l = size(*rng);
    box.h = 0.35 * size(*rng);
    box.yaw = yaw(*rng);
    return box;
}

TEST(BoxRegressor, PaperKeepsItsTubeWhereTheDefaultWidensIt) {
    // The paper's scikit-learn settings must survive the default's cheaper tube.
    EXPECT_EQ(BoxRegressorConfig::Paper().learner.svr.epsilon, 0.01);
    EXPECT_EQ(BoxRegressorConfig::Paper().learner.svr.C, 10.0);
    EXPECT_EQ(BoxRegressorConfig{}.learner.svr.epsilon, 0.02);
    EXPECT_EQ(BoxRegressorConfig{}.learner.svr.C, 10.0);
    EXPECT_EQ(BoxRegressorConfig{}.learner.kind, "svr");
}

TEST(BoxRegressor, EncodingsRoundTrip) {
    std::mt19937_64 rng(1);
    const Eigen::Vector3d centroid(3, -2, 0.5);
    BoxRegressorConfig sin_cos;
    sin_cos.yaw = BoxRegressorConfig::Yaw::kSinCos;
    for (const auto& config : {BoxRegressorConfig{}, BoxRegressorConfig::Paper(), sin_cos}) {
        for (int i = 0; i < 50; ++i) {
            const Box3D box = RandomBox(&rng);
            const Box3D back =
                DecodeBoxTargets(EncodeBoxTargets(box, centroid, config), centroid, config);
            EXPECT_TRUE(back.center.isApprox(box.center, 1e-12));
            EXPECT_NEAR(back.w, box.w, 1e-12);
            EXPECT_NEAR(HeadingDifference(back.yaw, box.yaw), 0.0, 1e-12);
        }
    }
    EXPECT_EQ(RegressionTargetNames(BoxRegressorConfig::Paper()),
              (std::vector<std::string>{"x", "y", "z", "w", "l", "h", "yaw"}));
    EXPECT_EQ(RegressionTargetNames(BoxRegressorConfig{}),
              (std::vector<std::string>{"dx", "dy", "dz", "w", "l", "h", "yaw_sin", "yaw_cos",
                                        "axis_sin", "axis_cos"}));
    EXPECT_EQ(RegressionTargetNames(sin_cos).size(), 8u);
    // Negative regressed sizes are clamped.
    Eigen::VectorXd t = Eigen::VectorXd::Zero(7);
    t[3] = -1.0;
    const Box3D clamped = DecodeBoxTargets(t, centroid, BoxRegressorConfig::Paper());
    EXPECT_GT(clamped.w, 0.0);
    EXPECT_TRUE(IsValidBox(clamped));
}

// Front and back alike: the (sin, cos) learners average 170 deg and -10 deg readings toward a
// heading across the car; the axis learners agree on the axis, and (sin, cos) only picks its end.
TEST(BoxRegressor, AxisEncodingKeepsTheAxisWhereSinCosAverages) {
    const double truth = 170.0 * std::numbers::pi / 180.0;
    const double flipped = truth - std::numbers::pi;
    Eigen::VectorXd t = Eigen::VectorXd::Zero(10);
    t.segment<3>(3) << 1.8, 4.5, 1.6;
    // The mean of the two readings' (sin, cos): a short vector at 80 deg, across the car.
    t[6] = 0.5 * (std::sin(truth) + std::sin(flipped)) + 0.02;
    t[7] = 0.5 * (std::cos(truth) + std::cos(flipped)) + 0.01;
    t[8] = std::sin(2.0 * truth);  // both readings give the same axis
    t[9] = std::cos(2.0 * truth);
    const Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    BoxRegressorConfig sin_cos;
    sin_cos.yaw = BoxRegressorConfig::Yaw::kSinCos;
    const double across = DecodeBoxTargets(t.head(8), centroid, sin_cos).yaw;
    EXPECT_GT(std::abs(HeadingDifference(across, truth)), 1.2);  // about 90 deg off
    const Box3D box = DecodeBoxTargets(t, centroid, BoxRegressorConfig{});
    // (0.02, 0.01) points nearer -10 deg than 170 deg: that end of the axis.
    EXPECT_NEAR(HeadingDifference(box.yaw, flipped), 0.0, 1e-9);
    t[6] = -t[6];
    t[7] = -t[7];
    EXPECT_NEAR(HeadingDifference(DecodeBoxTargets(t, centroid, BoxRegressorConfig{}).yaw, truth),
                0.0, 1e-9);
}

TEST(BoxRegressor, RecoversBoxesFromInformativeFeatures) {
    std::mt19937_64 rng(2);
    std::normal_distribution<double> noise(0.0, 0.02);
    auto make = [&](int n, std::vector<Box3D>* boxes, std::vector<Eigen::Vector3d>* centroids,
                    Eigen::MatrixXd* X) {
        X->resize(n, 6);
        for (int i = 0; i < n; ++i) {
            const Box3D box = RandomBox(&rng);
            boxes->push_back(box);
            // The cluster centroid sits near the centre; features: offsets, sizes and heading.
            const Eigen::Vector3d centroid =
                box.center + Eigen::Vector3d(noise(rng), noise(rng), 0);
            centroids->push_back(centroid);
            X->row(i) << (box.center - centroid).x() * 10, box.w, box.l, box.h, std::sin(box.yaw),
                std::cos(box.yaw);
        }
    };
    std::vector<Box3D> train_boxes, test_boxes;
    std::vector<Eigen::Vector3d> train_centroids, test_centroids;
    Eigen::MatrixXd train_X, test_X;
    make(300, &train_boxes, &train_centroids, &train_X);
    make(100, &test_boxes, &test_centroids, &test_X);
    BoxRegressor regressor;
    regressor.Fit(train_X, train_boxes, train_centroids, BoxRegressorConfig{});
    ASSERT_EQ(regressor.NumTargets(), 10);
    Eigen::VectorXd scratch;
    double iou = 0.0;
    for (int i = 0; i < test_X.rows(); ++i) {
        const Box3D predicted =
            regressor.Predict(test_X.row(i).transpose(), test_centroids[i], &scratch);
        iou += Iou3D(predicted, test_boxes[i]);
    }
    EXPECT_GT(iou / test_X.rows(), 0.8);
    // Rebuilt from its models, it predicts the same.
    const BoxRegressor copy(regressor.config(), regressor.learners());
    Eigen::VectorXd scratch2;
    const Box3D a = regressor.Predict(test_X.row(0).transpose(), test_centroids[0], &scratch);
    const Box3D b = copy.Predict(test_X.row(0).transpose(), test_centroids[0], &scratch2);
    EXPECT_EQ(a.center, b.center);
    EXPECT_THROW(BoxRegressor(BoxRegressorConfig{}, {regressor.learners()[0]}),
                 std::invalid_argument);
    EXPECT_THROW(BoxRegressor(BoxRegressorConfig{}, std::vector<std::shared_ptr<const Learner>>(8)),
                 std::invalid_argument);
}

TEST(BoxRegressor, RejectsMismatchedInput) {
    BoxRegressor regressor;
    EXPECT_THROW(regressor.Fit(Eigen::MatrixXd(0, 3), {}, {}, {}), std::invalid_argument);
    std::mt19937_64 rng(3);
    EXPECT_THROW(regressor.Fit(Eigen::MatrixXd::Zero(2, 3), {RandomBox(&rng)}, {{0, 0, 0}}, {}),
                 std::invalid_argument);
}

}  // namespace
}  // namespace frustum3d
