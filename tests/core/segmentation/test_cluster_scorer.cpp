// The learned cluster choice: candidates from DBSCAN labels, their cues on hand-built frustums
// whose values are known, the right candidate from a true box, and a scorer that learns a rule
// the fixed rules cannot express.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "frustum3d/core/segmentation/cluster_scorer.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

using testing::ForwardCamera;  // 1600x900, f = 1000, at the origin

// Points on a regular grid filling an axis-aligned box [lo, hi].
Points GridBox(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double step) {
    std::vector<Eigen::Vector3f> list;
    for (double x = lo.x(); x <= hi.x() + 1e-9; x += step)
        for (double y = lo.y(); y <= hi.y() + 1e-9; y += step)
            for (double z = lo.z(); z <= hi.z() + 1e-9; z += step)
                list.push_back(Eigen::Vector3d(x, y, z).cast<float>());
    Points points(3, Eigen::Index(list.size()));
    for (size_t i = 0; i < list.size(); ++i) points.col(Eigen::Index(i)) = list[i];
    return points;
}

ClusterCandidate CandidateOf(Points points, int label) {
    ClusterCandidate c;
    c.label = label;
    c.centroid = points.cast<double>().rowwise().mean();
    c.points = std::move(points);
    return c;
}

GroundPlane PlaneAt(double z) {
    GroundPlane plane;
    plane.valid = true;
    plane.offset = -z;  // height = z_point - z
    return plane;
}

TEST(ClusterScorer, CollectCandidatesKeepsTheLargestClustersInOrder) {
    // Five points in the cloud; labels of the subset {4, 0, 3, 1, 2} (input order).
    Points points(3, 5);
    for (int i = 0; i < 5; ++i) points.col(i) = Eigen::Vector3f(float(i), 0.f, 0.f);
    const std::vector<int> indices = {4, 0, 3, 1, 2};
    const std::vector<int> labels = {1, 0, 1, -1, 1};  // cluster 1: points 4, 3, 2; cluster 0: 0
    ClusterScorerConfig config;
    std::vector<ClusterCandidate> candidates;
    CollectCandidates(points, indices, labels, 2, config, &candidates);
    ASSERT_EQ(candidates.size(), 2u);
    EXPECT_EQ(candidates[0].label, 1);
    EXPECT_EQ(candidates[0].indices, (std::vector<int>{4, 3, 2}));
    EXPECT_EQ(candidates[0].points.cols(), 3);
    EXPECT_NEAR(candidates[0].centroid.x(), 3.0, 1e-12);
    EXPECT_EQ(candidates[1].label, 0);
    EXPECT_TRUE(candidates[0].cues.size() == 0);  // cues come from ComputeClusterCues

    config.max_candidates = 1;
    CollectCandidates(points, indices, labels, 2, config, &candidates);
    EXPECT_EQ(candidates.size(), 1u);
    config.max_candidates = 5;
    config.min_candidate_share = 0.5;  // cluster 0 has a third of the largest
    CollectCandidates(points, indices, labels, 2, config, &candidates);
    EXPECT_EQ(candidates.size(), 1u);
    // No cluster at all, and inconsistent input.
    CollectCandidates(points, indices, {-1, -1, -1, -1, -1}, 0, config, &candidates);
    EXPECT_TRUE(candidates.empty());
    EXPECT_THROW(CollectCandidates(points, indices, {0, 0}, 1, config, &candidates),
                 std::invalid_argument);
    EXPECT_THROW(CollectCandidates(points, indices, {0, 0, 0, 0, 3}, 1, config, &candidates),
                 std::invalid_argument);
}

TEST(ClusterScorer, CuesOfHandBuiltClustersHaveTheirAnalyticValues) {
    const PinholeCamera camera = ForwardCamera();
    // A car-like block 20-24 m ahead on the axis, 1.6 m wide, from 0.2 to 1.6 m above a ground
    // at z = -1.8; a small block 10 m ahead, 2 m to the left.
    std::vector<ClusterCandidate> candidates;
    candidates.push_back(CandidateOf(GridBox({20.0, -0.8, -1.6}, {24.0, 0.8, -0.2}, 0.2), 0));
    candidates.push_back(CandidateOf(GridBox({10.0, 1.8, -1.0}, {10.4, 2.2, -0.6}, 0.2), 1));
    // The proposal: the projection of the car block's near face (x = 20).
    const Box2D box{800.0 - 0.8 / 20.0 * 1000.0, 450.0 + 0.2 / 20.0 * 1000.0,
                    800.0 + 0.8 / 20.0 * 1000.0, 450.0 + 1.6 / 20.0 * 1000.0};
    CueContext context{&camera, box, FrustumAxisOf(camera, box), PlaneAt(-1.8)};
    ComputeClusterCues(context, &candidates);
    const std::vector<std::string>& names = ClusterCueNames();
    ASSERT_EQ(names.size(), size_t(kNumClusterCues));
    auto cue = [&](int k, const std::string& name) {
        const auto at = std::find(names.begin(), names.end(), name);
        EXPECT_NE(at, names.end()) << name;
        return candidates[size_t(k)].cues[at - names.begin()];
    };
    const Eigen::Index n0 = candidates[0].points.cols(), n1 = candidates[1].points.cols();
    EXPECT_NEAR(cue(0, "log_points"), std::log1p(double(n0)), 1e-12);
    EXPECT_NEAR(cue(0, "share_of_largest"), 1.0, 1e-12);
    EXPECT_NEAR(cue(1, "share_of_largest"), double(n1) / double(n0), 1e-12);
    // The axis passes 0.7 m below the car block's centre height: offset / depth.
    const Eigen::Vector3d axis = context.axis.direction;
    const double depth0 = candidates[0].centroid.dot(axis);
    EXPECT_NEAR(cue(0, "log_depth"), std::log(depth0), 1e-12);
    EXPECT_NEAR(cue(0, "ray_offset"), (candidates[0].centroid - depth0 * axis).norm() / depth0,
                1e-12);
    EXPECT_GT(cue(1, "ray_offset"), 0.15);  // 2 m off the axis at 10 m
    // Implied size: depth x box size / focal length (box 80 x 70 px, f = 1000).
    EXPECT_NEAR(cue(0, "implied_width_m"), depth0 * box.Width() / 1000.0, 1e-9);
    EXPECT_NEAR(cue(0, "implied_height_m"), depth0 * box.Height() / 1000.0, 1e-9);
    // The near face projects onto the box; the far face's top (x = 24) reaches 1.67 px higher,
    // nearer the horizon: rows [458.33, 530] against [460, 530].
    EXPECT_NEAR(cue(0, "image_iou"), 70.0 / (70.0 + 10.0 - 200.0 / 24.0), 1e-6);
    EXPECT_NEAR(cue(1, "image_iou"), 0.0, 1e-12);  // left of the box
    EXPECT_NEAR(cue(0, "top_above_ground_m"), 1.6, 1e-5);
    EXPECT_NEAR(cue(0, "bottom_above_ground_m"), 0.2, 1e-5);
    EXPECT_NEAR(cue(0, "bev_extent_m"), std::hypot(4.0, 1.6), 1e-5);
    EXPECT_NEAR(cue(0, "depth_rank"), 1.0, 1e-12);  // the other one is nearer
    EXPECT_NEAR(cue(1, "depth_rank"), 0.0, 1e-12);
    EXPECT_GT(cue(0, "depth_extent_m"), 3.9);
    EXPECT_LT(cue(0, "depth_extent_m"), 4.1);
    for (const ClusterCandidate& c : candidates) EXPECT_TRUE(c.cues.allFinite());

    // Without a ground plane heights count from the sensor.
    context.plane.valid = false;
    ComputeClusterCues(context, &candidates);
    EXPECT_NEAR(cue(0, "bottom_above_ground_m"), -1.6, 1e-5);
    EXPECT_THROW(ComputeClusterCues(CueContext{}, &candidates), std::invalid_argument);
}

TEST(ClusterScorer, RightCandidateHoldsMostOfTheTrueBox) {
    std::vector<ClusterCandidate> candidates;
    candidates.push_back(CandidateOf(GridBox({0, 0, 0}, {1, 1, 1}, 0.5), 0));      // 27 points
    candidates.push_back(CandidateOf(GridBox({10, 0, 0}, {11, 0.5, 1}, 0.5), 1));  // 18 points
    Box3D truth;
    truth.center = {10.5, 0.25, 0.5};
    truth.l = 1.0;
    truth.w = 0.5;
    truth.h = 1.0;
    EXPECT_EQ(RightCandidate(candidates, truth), 1);
    truth.center = {50.0, 0.0, 0.0};
    EXPECT_EQ(RightCandidate(candidates, truth), -1);
    EXPECT_EQ(RightCandidate({}, truth), -1);
}

// Frustums of three candidates where the object is the one whose image covers the box (image
// IoU near 1) whatever its size or offset: a rule the fixed rules cannot express.
void MakeProblem(std::mt19937_64* rng, int frustums, Eigen::MatrixXd* cues, Eigen::VectorXd* y) {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    cues->resize(3 * frustums, kNumClusterCues);
    y->resize(3 * frustums);
    for (int f = 0; f < frustums; ++f) {
        const int right = int(unit(*rng) * 3) % 3;
        for (int k = 0; k < 3; ++k) {
            Eigen::VectorXd c(kNumClusterCues);
            for (int i = 0; i < kNumClusterCues; ++i) c[i] = unit(*rng);
            c[6] = k == right ? 0.8 + 0.2 * unit(*rng) : 0.5 * unit(*rng);  // image_iou
            cues->row(3 * f + k) = c.transpose();
            (*y)[3 * f + k] = k == right;
        }
    }
}

TEST(ClusterScorer, LearnsToPickTheRightCandidateAndRoundTrips) {
    std::mt19937_64 rng(7);
    Eigen::MatrixXd train_cues, test_cues;
    Eigen::VectorXd train_y, test_y;
    MakeProblem(&rng, 150, &train_cues, &train_y);
    MakeProblem(&rng, 100, &test_cues, &test_y);
    ClusterScorer scorer;
    EXPECT_FALSE(scorer.fitted());
    EXPECT_THROW(scorer.Choose({}), std::logic_error);
    scorer.Fit(train_cues, train_y, ClusterScorerConfig::DefaultLearner());
    ASSERT_TRUE(scorer.fitted());

    const ClusterScorer loaded =
        ClusterScorer::FromParameters(scorer.SaveScaler(), scorer.learner());
    int right = 0;
    for (int f = 0; f < 100; ++f) {
        std::vector<ClusterCandidate> candidates(3);
        int truth = -1;
        for (int k = 0; k < 3; ++k) {
            candidates[size_t(k)].cues = test_cues.row(3 * f + k).transpose();
            if (test_y[3 * f + k] == 1.0) truth = k;
            EXPECT_EQ(scorer.Score(candidates[size_t(k)].cues),
                      loaded.Score(candidates[size_t(k)].cues));
        }
        right += scorer.Choose(candidates) == truth;
    }
    EXPECT_GE(right, 90);  // chance is 33
    EXPECT_EQ(scorer.Choose({}), -1);

    EXPECT_THROW(scorer.Fit(train_cues, Eigen::VectorXd::Zero(train_cues.rows()),
                            ClusterScorerConfig::DefaultLearner()),
                 std::invalid_argument);  // one kind of label
    EXPECT_THROW(scorer.Fit(train_cues.topRows(5), train_y, ClusterScorerConfig::DefaultLearner()),
                 std::invalid_argument);
    EXPECT_THROW(scorer.Fit(train_cues.leftCols(3), train_y, ClusterScorerConfig::DefaultLearner()),
                 std::invalid_argument);
    Parameters wrong = scorer.SaveScaler();
    wrong.vectors["mean"] = Eigen::VectorXd::Zero(3);
    wrong.vectors["scale"] = Eigen::VectorXd::Ones(3);
    EXPECT_THROW(ClusterScorer::FromParameters(wrong, scorer.learner()), std::invalid_argument);
    EXPECT_THROW(ClusterScorer::FromParameters(scorer.SaveScaler(), nullptr),
                 std::invalid_argument);
}

}  // namespace
}  // namespace frustum3d
