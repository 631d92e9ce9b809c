// Cluster choice: the frustum axis from a camera and a 2D box, the largest and nearest-to-axis
// rules where they disagree, their tie-breaks, and the fallbacks.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "frustum3d/core/geometry/transform.hpp"
#include "frustum3d/core/segmentation/cluster_choice.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

using Rule = ClusterChoiceConfig::Rule;

// A 1600x900 camera looking along LiDAR +x from `centre`, turned by `yaw` about LiDAR z.
PinholeCamera ForwardCamera(const Eigen::Vector3d& centre = Eigen::Vector3d::Zero(),
                            double yaw = 0.0) {
    return testing::ForwardCamera(1000.0, 1600, 900, centre, yaw);
}

// A cloud of `clusters` blobs: `count` points within `spread` of each centre, labelled in order,
// and the indices 0..n-1 in a shuffled order (so input order differs from label order).
struct Scene {
    Points points;
    std::vector<int> indices;
    std::vector<int> labels;
};

Scene Blobs(const std::vector<std::pair<Eigen::Vector3f, int>>& blobs, std::vector<int> blob_labels,
            float spread, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> unit(-1.f, 1.f);
    int n = 0;
    for (const auto& b : blobs) n += b.second;
    Scene s;
    s.points.resize(3, n + 7);  // 7 unused columns: indices need not cover the cloud
    s.points.setConstant(1000.f);
    std::vector<std::pair<int, int>> items;  // (column, label)
    int col = 3;
    for (std::size_t b = 0; b < blobs.size(); ++b) {
        for (int k = 0; k < blobs[b].second; ++k, ++col) {
            s.points.col(col) =
                blobs[b].first + spread * Eigen::Vector3f(unit(rng), unit(rng), unit(rng));
            items.emplace_back(col, blob_labels[b]);
        }
    }
    std::shuffle(items.begin(), items.end(), rng);
    for (const auto& [c, l] : items) {
        s.indices.push_back(c);
        s.labels.push_back(l);
    }
    return s;
}

std::vector<int> Expected(const Scene& s, int label) {
    std::vector<int> out;
    for (std::size_t i = 0; i < s.indices.size(); ++i) {
        if (s.labels[i] == label) out.push_back(s.indices[i]);
    }
    return out;
}

ClusterChoice Choose(const Scene& s, const ClusterChoiceConfig& config, std::vector<int>* chosen,
                     const FrustumAxis& axis = FrustumAxis{}) {
    return ChooseCluster(s.points, s.indices, s.labels, axis, config, chosen);
}

TEST(FrustumAxis, CentreRayProjectsToTheBoxCentre) {
    const PinholeCamera straight = ForwardCamera();
    const FrustumAxis centred = FrustumAxisOf(straight, {700, 350, 900, 550});
    EXPECT_TRUE(centred.origin.isZero(1e-12));
    EXPECT_TRUE(centred.direction.isApprox(Eigen::Vector3d::UnitX(), 1e-12));
    // A box right of the principal point looks towards LiDAR -y.
    const FrustumAxis right = FrustumAxisOf(straight, {1100, 400, 1300, 500});
    EXPECT_NEAR(right.direction.norm(), 1.0, 1e-12);
    EXPECT_LT(right.direction.y(), -0.3);
    EXPECT_NEAR(std::atan2(-right.direction.y(), right.direction.x()), std::atan(0.4), 1e-12);

    const Eigen::Vector3d centre(1.2, -0.4, 1.6);
    const PinholeCamera turned = ForwardCamera(centre, 0.7);
    const Box2D box{200, 100, 420, 260};
    const FrustumAxis axis = FrustumAxisOf(turned, box);
    EXPECT_TRUE(axis.origin.isApprox(centre, 1e-12));
    for (const double t : {2.0, 15.0, 60.0}) {
        const Eigen::Vector2d uv =
            ProjectCameraPoint(turned.K, turned.T_cam_lidar * (axis.origin + t * axis.direction));
        EXPECT_NEAR(uv.x(), 310.0, 1e-9);
        EXPECT_NEAR(uv.y(), 180.0, 1e-9);
    }
    PinholeCamera broken = straight;
    broken.K.setZero();
    EXPECT_THROW(FrustumAxisOf(broken, box), std::invalid_argument);
}

TEST(ClusterChoice, LargestOffAxisVersusSmallerOnAxis) {
    // Label 0: 300 points 4 m off the axis; label 1: 100 points on it (a third of the largest).
    const Scene s = Blobs({{{20.f, 4.f, 0.f}, 300}, {{15.f, 0.1f, 0.f}, 100}}, {0, 1}, 0.8f, 1);
    std::vector<int> chosen;
    ClusterChoiceConfig config;
    EXPECT_EQ(config.rule, Rule::kLearned);  // the default; ChooseCluster applies kNearestToAxis
    EXPECT_EQ(Choose(s, config, &chosen).label, 1);
    config.rule = Rule::kLargest;
    ClusterChoice c = Choose(s, config, &chosen);
    EXPECT_EQ(c.label, 0);
    EXPECT_FALSE(c.fallback);
    EXPECT_FALSE(c.empty);
    EXPECT_EQ(c.num_clusters, 2);
    EXPECT_EQ(c.size, 300);
    EXPECT_EQ(chosen, Expected(s, 0));

    config.rule = Rule::kNearestToAxis;
    c = Choose(s, config, &chosen);
    EXPECT_EQ(c.label, 1);
    EXPECT_EQ(c.size, 100);
    EXPECT_EQ(chosen, Expected(s, 1));
    // Too small a share: the on-axis cluster is not a candidate.
    config.min_cluster_share = 0.5;
    EXPECT_EQ(Choose(s, config, &chosen).label, 0);
    EXPECT_EQ(chosen, Expected(s, 0));
}

TEST(ClusterChoice, DepthNormalisationComparesAngles) {
    // Near: 0.5 m off at 5 m (0.1 rad). Far: 1 m off at 30 m (0.033 rad). Same size.
    const Scene s = Blobs({{{5.f, 0.5f, 0.f}, 50}, {{30.f, 1.0f, 0.f}, 50}}, {0, 1}, 0.0f, 2);
    ClusterChoiceConfig config;
    config.rule = Rule::kNearestToAxis;
    std::vector<int> chosen;
    EXPECT_EQ(Choose(s, config, &chosen).label, 1);
    config.normalize_by_depth = false;
    EXPECT_EQ(Choose(s, config, &chosen).label, 0);
}

TEST(ClusterChoice, TieBreaks) {
    std::vector<int> chosen;
    ClusterChoiceConfig config;
    config.rule = Rule::kLargest;
    // Equal sizes: the lower label, though label 1 is listed first in the cloud.
    const Scene equal = Blobs({{{10.f, 2.f, 0.5f}, 40}, {{10.f, -2.f, 0.5f}, 40}}, {1, 0}, 0.f, 3);
    EXPECT_EQ(Choose(equal, config, &chosen).label, 0);
    // Nearest-to-axis with mirrored centroids (exactly equal distances) and equal sizes: the lower
    // label; with unequal sizes: the larger cluster.
    config.rule = Rule::kNearestToAxis;
    EXPECT_EQ(Choose(equal, config, &chosen).label, 0);
    const Scene unequal =
        Blobs({{{10.f, 2.f, 0.5f}, 40}, {{10.f, -2.f, 0.5f}, 60}}, {0, 1}, 0.f, 4);
    EXPECT_EQ(Choose(unequal, config, &chosen).label, 1);
    EXPECT_EQ(chosen, Expected(unequal, 1));
}

TEST(ClusterChoice, NonContiguousLabelsAndNoise) {
    Scene s = Blobs({{{10.f, 0.f, 0.f}, 30}, {{20.f, 5.f, 0.f}, 50}, {{12.f, 0.f, 0.f}, 20}},
                    {3, 0, -1}, 0.5f, 5);
    std::vector<int> chosen;
    ClusterChoiceConfig config;
    config.rule = Rule::kLargest;
    ClusterChoice c = Choose(s, config, &chosen);
    EXPECT_EQ(c.num_clusters, 2);
    EXPECT_EQ(c.label, 0);
    config.rule = Rule::kNearestToAxis;
    c = Choose(s, config, &chosen);
    EXPECT_EQ(c.label, 3);  // noise near the axis is never chosen
    EXPECT_EQ(chosen, Expected(s, 3));
}

TEST(ClusterChoice, AllNoiseFallsBackToAllPoints) {
    const Scene s = Blobs({{{10.f, 0.f, 0.f}, 5}, {{20.f, 5.f, 0.f}, 4}}, {-1, -1}, 0.5f, 6);
    for (const Rule rule : {Rule::kLargest, Rule::kNearestToAxis}) {
        ClusterChoiceConfig config;
        config.rule = rule;
        std::vector<int> chosen = {42};
        ClusterChoice c = Choose(s, config, &chosen);
        EXPECT_TRUE(c.fallback);
        EXPECT_FALSE(c.empty);
        EXPECT_EQ(c.label, -1);
        EXPECT_EQ(c.num_clusters, 0);
        EXPECT_EQ(c.size, 9);
        EXPECT_EQ(chosen, s.indices);
        // Too few points for a fallback: empty.
        config.min_fallback_points = 10;
        c = Choose(s, config, &chosen);
        EXPECT_TRUE(c.fallback);
        EXPECT_TRUE(c.empty);
        EXPECT_EQ(c.size, 0);
        EXPECT_TRUE(chosen.empty());
    }
}

TEST(ClusterChoice, EmptyInput) {
    const Points points(3, 4);
    std::vector<int> chosen = {1, 2};
    const ClusterChoice c =
        ChooseCluster(points, {}, {}, FrustumAxis{}, ClusterChoiceConfig{}, &chosen);
    EXPECT_TRUE(c.fallback);
    EXPECT_TRUE(c.empty);
    EXPECT_EQ(c.label, -1);
    EXPECT_TRUE(chosen.empty());
    ClusterChoiceConfig zero;
    zero.min_fallback_points = 0;  // still empty: there is nothing to fall back to
    EXPECT_TRUE(ChooseCluster(points, {}, {}, FrustumAxis{}, zero, &chosen).empty);
}

TEST(ClusterChoice, RejectsInconsistentInput) {
    const Points points = Points::Zero(3, 4);
    std::vector<int> chosen;
    const ClusterChoiceConfig config;
    EXPECT_THROW(ChooseCluster(points, {0, 1}, {0}, FrustumAxis{}, config, &chosen),
                 std::invalid_argument);
    EXPECT_THROW(ChooseCluster(points, {0, 9}, {0, 0}, FrustumAxis{}, config, &chosen),
                 std::invalid_argument);
    EXPECT_THROW(ChooseCluster(points, {0, 1}, {0, 2}, FrustumAxis{}, config, &chosen),
                 std::invalid_argument);
    EXPECT_THROW(ChooseCluster(points, {0}, {0}, FrustumAxis{}, config, nullptr),
                 std::invalid_argument);
}

}  // namespace
}  // namespace frustum3d
