// The cluster split (step 2, after DBSCAN): analytic extents, two parked cars that one DBSCAN
// radius joins and the second pass parts, clusters that must stay whole, and bad input.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <vector>

#include "frustum3d/core/segmentation/cluster_split.hpp"
#include "frustum3d/core/segmentation/dbscan.hpp"

namespace frustum3d {
namespace {

// The sides of an upright box (a car's body as the LiDAR samples it): points every `step` metres
// on its four vertical faces, centred at (x, y), turned by yaw.
void AddBoxSides(double x, double y, double yaw, double length, double width, double step,
                 std::vector<Eigen::Vector3f>* out) {
    const double c = std::cos(yaw), s = std::sin(yaw);
    auto add = [&](double u, double v, double z) {
        out->emplace_back(float(x + c * u - s * v), float(y + s * u + c * v), float(z));
    };
    for (double z = 0.2; z <= 1.5; z += step) {
        for (double u = -length / 2; u <= length / 2 + 1e-9; u += step) {
            add(u, -width / 2, z);
            add(u, width / 2, z);
        }
        for (double v = -width / 2 + step; v < width / 2 - 1e-9; v += step) {
            add(-length / 2, v, z);
            add(length / 2, v, z);
        }
    }
}

Points ToPoints(const std::vector<Eigen::Vector3f>& v) {
    Points p(3, Eigen::Index(v.size()));
    for (size_t i = 0; i < v.size(); ++i) p.col(Eigen::Index(i)) = v[i];
    return p;
}

std::vector<int> AllIndices(const Points& p) {
    std::vector<int> indices(size_t(p.cols()));
    std::iota(indices.begin(), indices.end(), 0);
    return indices;
}

DbscanConfig Paper() {
    DbscanConfig dbscan;
    dbscan.eps = 1.75;
    dbscan.min_samples = 5;
    return dbscan;
}

TEST(ClusterSplit, PrincipalExtentsOfATurnedRectangle) {
    std::vector<Eigen::Vector3f> v;
    AddBoxSides(3.0, -2.0, 0.7, 4.5, 1.9, 0.1, &v);
    const Points p = ToPoints(v);
    const std::vector<int> indices = AllIndices(p);
    const auto [along, across] = PrincipalExtents(p, indices, indices.data(), int(indices.size()));
    EXPECT_NEAR(along, 4.5, 0.11);
    EXPECT_NEAR(across, 1.9, 0.11);
    // Fewer than two points have no extent.
    EXPECT_EQ(PrincipalExtents(p, indices, indices.data(), 1), std::make_pair(0.0, 0.0));
}

TEST(ClusterSplit, PartsTwoCarsParkedSideBySide) {
    // Two cars in neighbouring bays, 0.8 m apart: one DBSCAN radius of 1.75 m joins them.
    std::vector<Eigen::Vector3f> v;
    AddBoxSides(0.0, 0.0, 1.5, 4.5, 1.9, 0.1, &v);
    const size_t first_car = v.size();
    AddBoxSides(2.7, 0.0, 1.5, 4.5, 1.9, 0.1, &v);
    const Points p = ToPoints(v);
    const std::vector<int> indices = AllIndices(p);
    std::vector<int> labels;
    const int clusters = Dbscan(p, indices, Paper(), &labels);
    ASSERT_EQ(clusters, 1);

    ClusterSplitWorkspace workspace;
    const int split = SplitOversizedClusters(p, indices, Paper(), ClusterSplitConfig{}, 4.5, 1.9,
                                             clusters, &labels, &workspace);
    ASSERT_EQ(split, 2);
    // Each car is one part, the first keeps label 0, and no point is lost.
    for (size_t i = 0; i < labels.size(); ++i) {
        EXPECT_EQ(labels[i], i < first_car ? 0 : 1) << i;
    }
}

TEST(ClusterSplit, LeavesWholeWhatFitsOrDoesNotFallApart) {
    std::vector<Eigen::Vector3f> v;
    AddBoxSides(0.0, 0.0, 0.0, 4.5, 1.9, 0.1, &v);  // a car: not oversized
    const size_t car = v.size();
    AddBoxSides(0.0, 12.0, 0.0, 11.0, 2.6, 0.1, &v);  // a bus: too long, but one dense body
    const Points p = ToPoints(v);
    const std::vector<int> indices = AllIndices(p);
    std::vector<int> labels;
    const int clusters = Dbscan(p, indices, Paper(), &labels);
    ASSERT_EQ(clusters, 2);
    const std::vector<int> before = labels;
    ClusterSplitWorkspace workspace;
    EXPECT_EQ(SplitOversizedClusters(p, indices, Paper(), ClusterSplitConfig{}, 4.5, 1.9, clusters,
                                     &labels, &workspace),
              2);
    EXPECT_EQ(labels, before);
    EXPECT_EQ(labels[0], 0);
    EXPECT_EQ(labels[car], 1);

    // A barrier of two panels 0.4 m apart: its typical width (2.49 m, across its heading) is
    // its long side, so at 2.4 m long it fits, though the second pass would part the panels.
    std::vector<Eigen::Vector3f> barrier;
    AddBoxSides(0.0, 0.0, 0.3, 1.0, 0.45, 0.05, &barrier);
    AddBoxSides(1.4 * std::cos(0.3), 1.4 * std::sin(0.3), 0.3, 1.0, 0.45, 0.05, &barrier);
    const Points b = ToPoints(barrier);
    const std::vector<int> panels = AllIndices(b);
    DbscanConfig barrier_dbscan = Paper();
    barrier_dbscan.eps = 0.8;
    ASSERT_EQ(Dbscan(b, panels, barrier_dbscan, &labels), 1);
    EXPECT_EQ(SplitOversizedClusters(b, panels, barrier_dbscan, ClusterSplitConfig{}, 0.49, 2.49, 1,
                                     &labels, &workspace),
              1);
    // Read the other way round (a 2.49 m long object 0.49 m wide) it fits too; one half as long
    // does not, and falls into its two panels.
    EXPECT_EQ(SplitOversizedClusters(b, panels, barrier_dbscan, ClusterSplitConfig{}, 2.49, 0.49, 1,
                                     &labels, &workspace),
              1);
    EXPECT_EQ(SplitOversizedClusters(b, panels, barrier_dbscan, ClusterSplitConfig{}, 1.2, 0.49, 1,
                                     &labels, &workspace),
              2);

    // Off: nothing changes even for the merged pair.
    std::vector<Eigen::Vector3f> pair;
    AddBoxSides(0.0, 0.0, 1.5, 4.5, 1.9, 0.1, &pair);
    AddBoxSides(2.7, 0.0, 1.5, 4.5, 1.9, 0.1, &pair);
    const Points q = ToPoints(pair);
    const std::vector<int> all = AllIndices(q);
    ASSERT_EQ(Dbscan(q, all, Paper(), &labels), 1);
    ClusterSplitConfig off;
    off.eps_ratio = 0.0;
    EXPECT_EQ(SplitOversizedClusters(q, all, Paper(), off, 4.5, 1.9, 1, &labels, &workspace), 1);
    EXPECT_EQ(labels, std::vector<int>(all.size(), 0));
}

TEST(ClusterSplit, NewLabelsFollowTheOthersAndStrayPointsBecomeNoise) {
    std::vector<Eigen::Vector3f> v;
    AddBoxSides(0.0, 30.0, 0.0, 4.5, 1.9, 0.1, &v);  // cluster 0: a car far from the rest
    const size_t lone = v.size();
    AddBoxSides(0.0, 0.0, 1.5, 4.5, 1.9, 0.1, &v);
    const size_t first = v.size();
    AddBoxSides(2.7, 0.0, 1.5, 4.5, 1.9, 0.1, &v);
    const size_t second = v.size();
    // A stray return between the two cars' bodies, 0.4 m from each: the first pass's border
    // point, the second pass's noise.
    v.emplace_back(1.35f, -3.0f, 0.8f);
    const Points p = ToPoints(v);
    // Only the subset the frustum kept: every point but the first.
    std::vector<int> indices(size_t(p.cols()) - 1);
    std::iota(indices.begin(), indices.end(), 1);
    std::vector<int> labels;
    const int clusters = Dbscan(p, indices, Paper(), &labels);
    ASSERT_EQ(clusters, 2);
    ASSERT_EQ(labels.back(), 1);  // the stray return belongs to the merged pair
    ClusterSplitWorkspace workspace;
    ASSERT_EQ(SplitOversizedClusters(p, indices, Paper(), ClusterSplitConfig{}, 4.5, 1.9, clusters,
                                     &labels, &workspace),
              3);
    // DBSCAN numbered the lone car 0 and the pair 1; the pair's first car keeps 1, the second
    // is the new cluster 2, and the stray return is noise.
    for (size_t i = 0; i < indices.size(); ++i) {
        const size_t point = size_t(indices[i]);
        const int expected = point < lone ? 0 : point < first ? 1 : point < second ? 2 : -1;
        EXPECT_EQ(labels[i], expected) << point;
    }
}

TEST(ClusterSplit, EmptyAndBadInput) {
    const Points p(3, 0);
    std::vector<int> labels;
    ClusterSplitWorkspace workspace;
    EXPECT_EQ(SplitOversizedClusters(p, {}, Paper(), ClusterSplitConfig{}, 4.5, 1.9, 0, &labels,
                                     &workspace),
              0);
    Points q(3, 2);
    q << 0, 9, 0, 0, 0, 0;
    labels = {0, 0};
    // One cluster of two points 9 m apart: oversized, but each alone is noise at the smaller
    // radius, so it stays whole.
    DbscanConfig loose = Paper();
    loose.min_samples = 1;
    EXPECT_EQ(SplitOversizedClusters(q, {0, 1}, Paper(), ClusterSplitConfig{}, 4.5, 1.9, 1, &labels,
                                     &workspace),
              1);
    EXPECT_EQ(labels, (std::vector<int>{0, 0}));
    // With a core-point count of one each point is its own part.
    EXPECT_EQ(SplitOversizedClusters(q, {0, 1}, loose, ClusterSplitConfig{}, 4.5, 1.9, 1, &labels,
                                     &workspace),
              2);
    EXPECT_EQ(labels, (std::vector<int>{0, 1}));

    for (const double ratio : {1.0, -0.1, std::numeric_limits<double>::quiet_NaN()}) {
        ClusterSplitConfig bad;
        bad.eps_ratio = ratio;
        EXPECT_THROW(
            SplitOversizedClusters(q, {0, 1}, Paper(), bad, 4.5, 1.9, 2, &labels, &workspace),
            std::invalid_argument);
    }
    ClusterSplitConfig bad;
    bad.max_growth = 0.0;
    EXPECT_THROW(SplitOversizedClusters(q, {0, 1}, Paper(), bad, 4.5, 1.9, 2, &labels, &workspace),
                 std::invalid_argument);
    for (const double size : {0.0, -1.0, std::numeric_limits<double>::infinity(),
                              std::numeric_limits<double>::quiet_NaN()}) {
        EXPECT_THROW(SplitOversizedClusters(q, {0, 1}, Paper(), ClusterSplitConfig{}, size, 1.9, 1,
                                            &labels, &workspace),
                     std::invalid_argument);
        EXPECT_THROW(SplitOversizedClusters(q, {0, 1}, Paper(), ClusterSplitConfig{}, 4.5, size, 1,
                                            &labels, &workspace),
                     std::invalid_argument);
    }
    labels = {0, 5};  // a label beyond the cluster count
    EXPECT_THROW(SplitOversizedClusters(q, {0, 1}, Paper(), ClusterSplitConfig{}, 4.5, 1.9, 2,
                                        &labels, &workspace),
                 std::invalid_argument);
    labels = {0};  // fewer labels than indices
    EXPECT_THROW(SplitOversizedClusters(q, {0, 1}, Paper(), ClusterSplitConfig{}, 4.5, 1.9, 1,
                                        &labels, &workspace),
                 std::invalid_argument);
}

}  // namespace
}  // namespace frustum3d
