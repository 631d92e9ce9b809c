// DBSCAN: both neighbour searches against an O(n^2) reference (scikit-learn's expansion order),
// on random clouds, lattices with points exactly eps apart, frustum-like scenes, a real KITTI
// wedge, and the degenerate cases.
//
// Labels beside unit (tests/CMakeLists.txt; gtest patterns, ':' between):
// ctest-label real-data: Dbscan.RealKitti*

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <vector>

#include "frustum3d/core/segmentation/dbscan.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

using Algorithm = DbscanConfig::Algorithm;

double Dist2(const Points& p, Eigen::Index a, Eigen::Index b) {
    const double dx = double(p(0, a)) - double(p(0, b));
    const double dy = double(p(1, a)) - double(p(1, b));
    const double dz = double(p(2, a)) - double(p(2, b));
    return dx * dx + dy * dy + dz * dz;
}

struct Reference {
    std::vector<int> labels;
    std::vector<std::uint8_t> core;
    std::vector<std::vector<int>> neighbours;
    int clusters = 0;
};

// Textbook DBSCAN with full neighbour lists, expanded the way scikit-learn does it.
Reference BruteForce(const Points& p, double eps, int min_samples) {
    const int n = int(p.cols());
    Reference r;
    r.neighbours.resize(n);
    r.core.assign(n, 0);
    r.labels.assign(n, -1);
    const double eps2 = eps * eps;
    for (int i = 0; i < n; ++i) {
        if (!p.col(i).allFinite()) continue;
        for (int j = 0; j < n; ++j) {
            if (p.col(j).allFinite() && Dist2(p, i, j) <= eps2) r.neighbours[i].push_back(j);
        }
        r.core[i] = int(r.neighbours[i].size()) >= min_samples ? 1 : 0;
    }
    for (int i = 0; i < n; ++i) {
        if (!r.core[i] || r.labels[i] >= 0) continue;
        std::vector<int> stack = {i};
        r.labels[i] = r.clusters;
        while (!stack.empty()) {
            const int q = stack.back();
            stack.pop_back();
            for (const int v : r.neighbours[q]) {
                if (r.labels[v] >= 0) continue;
                r.labels[v] = r.clusters;
                if (r.core[v]) stack.push_back(v);
            }
        }
        ++r.clusters;
    }
    return r;
}

// Checks one run against the reference: core points, the partition of core points, each border
// point's cluster, noise, and (our stronger claim) identical labels.
void ExpectMatches(const Points& p, const DbscanConfig& config, const std::string& what) {
    SCOPED_TRACE(what);
    const Reference ref = BruteForce(p, config.eps, config.min_samples);
    std::vector<int> indices(p.cols());
    std::iota(indices.begin(), indices.end(), 0);
    std::vector<int> labels;
    std::vector<std::uint8_t> core;
    const int clusters = Dbscan(p, indices, config, &labels, nullptr, &core);
    ASSERT_EQ(labels.size(), std::size_t(p.cols()));
    ASSERT_EQ(core, ref.core);
    ASSERT_EQ(clusters, ref.clusters);

    // Core partition: a bijection between our labels and the reference's on core points.
    std::map<int, int> ours_to_ref, ref_to_ours;
    for (int i = 0; i < int(p.cols()); ++i) {
        if (!ref.core[i]) continue;
        ASSERT_GE(labels[i], 0);
        const auto [a, inserted_a] = ours_to_ref.emplace(labels[i], ref.labels[i]);
        const auto [b, inserted_b] = ref_to_ours.emplace(ref.labels[i], labels[i]);
        ASSERT_EQ(a->second, ref.labels[i]) << "point " << i;
        ASSERT_EQ(b->second, labels[i]) << "point " << i;
    }
    for (int i = 0; i < int(p.cols()); ++i) {
        if (ref.core[i]) continue;
        // Border: its cluster has a core point within eps; noise: no core point within eps.
        bool reaches_core = false, reaches_its_cluster = false;
        for (const int j : ref.neighbours[i]) {
            if (!ref.core[j]) continue;
            reaches_core = true;
            reaches_its_cluster |= labels[j] == labels[i];
        }
        if (reaches_core) {
            ASSERT_GE(labels[i], 0) << "border point " << i;
            ASSERT_TRUE(reaches_its_cluster) << "border point " << i;
        } else {
            ASSERT_EQ(labels[i], -1) << "noise point " << i;
        }
    }
    EXPECT_EQ(labels, ref.labels);
}

void ExpectBothMatch(const Points& p, double eps, int min_samples, const std::string& what) {
    for (const Algorithm algorithm : {Algorithm::kGrid, Algorithm::kKdTree}) {
        DbscanConfig config;
        config.eps = eps;
        config.min_samples = min_samples;
        config.algorithm = algorithm;
        ExpectMatches(p, config, what + (algorithm == Algorithm::kGrid ? " grid" : " kdtree"));
    }
}

Points UniformCloud(int n, const Eigen::Vector3f& size, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    Points p(3, n);
    for (int i = 0; i < n; ++i) {
        p.col(i) = Eigen::Vector3f(unit(rng), unit(rng), unit(rng)).cwiseProduct(size);
    }
    return p;
}

// Points on the visible faces of axis-aligned boxes (car-like surfaces) plus uniform clutter.
Points FrustumScene(int n, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    struct Box {
        Eigen::Vector3f lo, size;
        float share;
    };
    const std::vector<Box> boxes = {{{10.f, -1.f, -1.7f}, {4.5f, 1.8f, 1.5f}, 0.5f},
                                    {{16.f, 1.2f, -1.7f}, {0.6f, 0.6f, 1.7f}, 0.1f},
                                    {{25.f, 1.5f, -1.7f}, {4.0f, 1.7f, 1.4f}, 0.2f},
                                    {{12.f, 1.0f, -1.7f}, {0.5f, 0.5f, 1.7f}, 0.05f}};
    Points p(3, n);
    int i = 0;
    for (const Box& box : boxes) {
        const int count = int(box.share * float(n));
        for (int k = 0; k < count && i < n; ++k, ++i) {
            Eigen::Vector3f q(unit(rng), unit(rng), unit(rng));
            const int face = int(unit(rng) * 3.0f) % 3;  // near face, side, top
            if (face == 0) q.x() = 0.0f;
            if (face == 1) q.y() = 0.0f;
            if (face == 2) q.z() = 1.0f;
            p.col(i) = box.lo + q.cwiseProduct(box.size);
        }
    }
    for (; i < n; ++i) {
        p.col(i) = Eigen::Vector3f(5.f + 40.f * unit(rng), -8.f + 16.f * unit(rng),
                                   -1.6f + 3.f * unit(rng));
    }
    return p;
}

// Integer lattice scaled by `spacing` (a power of two): many pairs exactly at eps.
Points Lattice(int nx, int ny, int nz, float spacing, const Eigen::Vector3f& origin) {
    Points p(3, nx * ny * nz);
    int i = 0;
    for (int z = 0; z < nz; ++z) {
        for (int y = 0; y < ny; ++y) {
            for (int x = 0; x < nx; ++x) {
                p.col(i++) = origin + spacing * Eigen::Vector3f(float(x), float(y), float(z));
            }
        }
    }
    return p;
}

TEST(Dbscan, RandomCloudsMatchBruteForce) {
    struct Case {
        int n;
        Eigen::Vector3f size;
        double eps;
        int min_samples;
    };
    const std::vector<Case> cases = {
        {50, {10.f, 10.f, 10.f}, 1.75, 2},   {300, {20.f, 20.f, 3.f}, 1.75, 5},
        {1500, {30.f, 10.f, 3.f}, 1.75, 20}, {1500, {30.f, 10.f, 3.f}, 0.5, 4},
        {4000, {8.f, 8.f, 8.f}, 0.6, 20},    {2000, {100.f, 100.f, 100.f}, 1.75, 2},
        {800, {3.f, 3.f, 3.f}, 1.75, 200},   {1000, {40.f, 40.f, 0.f}, 1.2, 6},
    };
    std::uint64_t seed = 1;
    for (const Case& c : cases) {
        const Points p = UniformCloud(c.n, c.size, seed++);
        ExpectBothMatch(p, c.eps, c.min_samples,
                        "n=" + std::to_string(c.n) + " eps=" + std::to_string(c.eps) +
                            " min_samples=" + std::to_string(c.min_samples));
    }
}

TEST(Dbscan, PointsExactlyEpsApartAreNeighbours) {
    // Two points exactly eps apart along each axis and on a 3-4-5 diagonal: with min_samples 2
    // they are core only if the bound is inclusive.
    for (const Eigen::Vector3f& offset :
         {Eigen::Vector3f(1.75f, 0.f, 0.f), Eigen::Vector3f(0.f, -1.75f, 0.f),
          Eigen::Vector3f(0.f, 0.f, 1.75f)}) {
        Points p(3, 2);
        p.col(0) = Eigen::Vector3f(3.f, -2.f, 1.f);
        p.col(1) = p.col(0) + offset;
        for (const Algorithm algorithm : {Algorithm::kGrid, Algorithm::kKdTree}) {
            DbscanConfig config;
            config.min_samples = 2;
            config.algorithm = algorithm;
            EXPECT_EQ(Dbscan(p, config), (std::vector<int>{0, 0}));
            // Just beyond eps: both noise.
            Points q = p;
            q.col(1) += offset.normalized() * 1e-5f;
            EXPECT_EQ(Dbscan(q, config), (std::vector<int>{-1, -1}));
        }
    }
    Points p(3, 3);
    p << 0.f, 3.f, 3.f,  //
        0.f, 4.f, 4.f,   //
        0.f, 0.f, 5.f;
    // |p0 p1| = 5 and |p1 p2| = 5 exactly; |p0 p2| = sqrt(50) > 5.
    DbscanConfig config;
    config.eps = 5.0;
    config.min_samples = 3;
    EXPECT_EQ(Dbscan(p, config), (std::vector<int>{0, 0, 0}));  // p1 core, the others border
    ExpectBothMatch(p, 5.0, 3, "3-4-5");
}

TEST(Dbscan, IsolatedPairsJustInsideAndOutsideEps) {
    // Pairs 20 m apart from each other, at distances within 10 % of eps, along axes, near cell
    // diagonals and in random directions. With min_samples 2 exactly the pairs closer than eps
    // form clusters. Catches a grid whose cells are much too large (same cell taken for
    // neighbours) or whose neighbour reach is too short, wherever the grid's origin falls.
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::normal_distribution<double> gauss(0.0, 1.0);
    const int pairs = 6000;
    const double eps = 1.75;
    Points p(3, 2 * pairs);
    std::vector<int> expected(2 * pairs, -1);
    int clusters = 0;
    for (int k = 0; k < pairs; ++k) {
        const Eigen::Vector3d a(20.0 * (k % 80) + unit(rng), 20.0 * (k / 80) + unit(rng),
                                unit(rng));
        Eigen::Vector3d dir(gauss(rng), gauss(rng), gauss(rng));
        if (k % 3 == 0) {  // along an axis
            dir = Eigen::Vector3d::Unit(k / 3 % 3) * (unit(rng) < 0.5 ? -1.0 : 1.0);
        } else if (k % 3 == 1) {  // near a diagonal
            dir = dir.cwiseSign() + 0.05 * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
        }
        const double distance = eps * (0.9 + 0.2 * unit(rng));
        p.col(2 * k) = a.cast<float>();
        p.col(2 * k + 1) = (a + distance * dir.normalized()).cast<float>();
        if (Dist2(p, 2 * k, 2 * k + 1) <= eps * eps) {
            expected[2 * k] = expected[2 * k + 1] = clusters++;
        }
    }
    ASSERT_GT(clusters, pairs / 4);
    ASSERT_LT(clusters, 3 * pairs / 4);
    for (const Algorithm algorithm : {Algorithm::kGrid, Algorithm::kKdTree}) {
        DbscanConfig config;
        config.eps = eps;
        config.min_samples = 2;
        config.algorithm = algorithm;
        EXPECT_EQ(Dbscan(p, config), expected);
    }
}

TEST(Dbscan, DenseSurfacesJustBeyondAndWithinEps) {
    // Two dense parallel walls: 1.76 m apart they are two clusters, 1.74 m apart one (a car beside
    // a wall). The grid must neither join them through its cell boxes nor miss the join.
    for (const float gap : {1.76f, 1.74f}) {
        std::mt19937_64 rng(23);
        std::uniform_real_distribution<float> unit(0.f, 1.f);
        Points p(3, 3000);
        for (int i = 0; i < 3000; ++i) {
            p.col(i) = Eigen::Vector3f(i % 2 ? 10.f : 10.f + gap, 8.f * unit(rng), 3.f * unit(rng));
        }
        ExpectBothMatch(p, 1.75, 20, "walls " + std::to_string(gap));
        const std::vector<int> labels = Dbscan(p, DbscanConfig{});
        EXPECT_EQ(*std::max_element(labels.begin(), labels.end()), gap > 1.75f ? 1 : 0);
    }
}

TEST(Dbscan, LatticesWithTiesMatchBruteForce) {
    // Spacing 0.25 and eps 0.5: a point's neighbours are the offsets with x^2+y^2+z^2 <= 4,
    // including 6 exactly on the sphere. Counts near min_samples make the inclusive test decisive.
    const Points lattice = Lattice(9, 7, 5, 0.25f, {-3.f, 7.f, -1.5f});
    for (const int min_samples : {7, 19, 27, 33, 34}) {
        ExpectBothMatch(lattice, 0.5, min_samples,
                        "lattice min_samples " + std::to_string(min_samples));
    }
    // Unit lattice, eps 1: interior points have exactly 7 neighbours.
    const Points unit = Lattice(6, 6, 6, 1.0f, {0.f, 0.f, 0.f});
    ExpectBothMatch(unit, 1.0, 7, "unit lattice");
    std::vector<int> labels = Dbscan(unit, DbscanConfig{1.0, 8});
    EXPECT_EQ(std::count(labels.begin(), labels.end(), -1), 6 * 6 * 6);
    // Random points snapped to a 1/8 grid: duplicates and exact ties everywhere.
    Points snapped = UniformCloud(1200, {6.f, 6.f, 2.f}, 99);
    snapped = (snapped * 8.0f).array().round().matrix() / 8.0f;
    for (const double eps : {0.25, 0.5, 1.0}) {
        ExpectBothMatch(snapped, eps, 6, "snapped eps " + std::to_string(eps));
    }
}

TEST(Dbscan, FrustumScenesMatchBruteForce) {
    for (const int n : {200, 1000, 3000}) {
        const Points p = FrustumScene(n, 7 + n);
        ExpectBothMatch(p, 1.75, 20, "frustum n=" + std::to_string(n));
        ExpectBothMatch(p, 0.4, 10, "frustum small eps n=" + std::to_string(n));
    }
    // The scene has at least the two cars as clusters with the default configuration.
    const std::vector<int> labels = Dbscan(FrustumScene(3000, 3007), DbscanConfig{});
    EXPECT_GE(*std::max_element(labels.begin(), labels.end()), 1);
}

TEST(Dbscan, EmptyInputAndSinglePoint) {
    EXPECT_TRUE(Dbscan(Points(3, 0), DbscanConfig{}).empty());
    std::vector<int> labels = {5, 5};
    std::vector<std::uint8_t> core = {1};
    EXPECT_EQ(Dbscan(Points(3, 4), {}, DbscanConfig{}, &labels, nullptr, &core), 0);
    EXPECT_TRUE(labels.empty());
    EXPECT_TRUE(core.empty());

    Points one(3, 1);
    one << 1.f, 2.f, 3.f;
    EXPECT_EQ(Dbscan(one, DbscanConfig{}), (std::vector<int>{-1}));
    EXPECT_EQ(Dbscan(one, DbscanConfig{1.75, 2}), (std::vector<int>{-1}));
    EXPECT_EQ(Dbscan(one, DbscanConfig{1.75, 1}), (std::vector<int>{0}));
}

TEST(Dbscan, AllNoise) {
    // 10 m apart: nobody has a neighbour.
    const Points p = Lattice(5, 4, 3, 10.0f, {-20.f, -20.f, -2.f});
    for (const Algorithm algorithm : {Algorithm::kGrid, Algorithm::kKdTree}) {
        DbscanConfig config;
        config.min_samples = 2;
        config.algorithm = algorithm;
        std::vector<int> indices(p.cols());
        std::iota(indices.begin(), indices.end(), 0);
        std::vector<int> labels;
        EXPECT_EQ(Dbscan(p, indices, config, &labels), 0);
        EXPECT_EQ(labels, std::vector<int>(p.cols(), -1));
    }
}

TEST(Dbscan, MinSamplesOneMakesEveryPointCore) {
    const Points p = UniformCloud(600, {40.f, 40.f, 4.f}, 5);
    for (const Algorithm algorithm : {Algorithm::kGrid, Algorithm::kKdTree}) {
        DbscanConfig config;
        config.min_samples = 1;
        config.algorithm = algorithm;
        std::vector<int> indices(p.cols());
        std::iota(indices.begin(), indices.end(), 0);
        std::vector<int> labels;
        std::vector<std::uint8_t> core;
        Dbscan(p, indices, config, &labels, nullptr, &core);
        EXPECT_EQ(core, std::vector<std::uint8_t>(p.cols(), 1));
        EXPECT_EQ(std::count(labels.begin(), labels.end(), -1), 0);
    }
    ExpectBothMatch(p, 1.75, 1, "min_samples 1");
}

TEST(Dbscan, DuplicatePoints) {
    // Copies of one point, and one more point 1.7 m away (within eps). With min_samples 20 a point
    // counts itself: 20 copies alone are core, 19 are not; with the extra point, 19 copies are.
    for (const int copies : {18, 19, 20, 45}) {
        Points alone(3, copies);
        for (int i = 0; i < copies; ++i) alone.col(i) = Eigen::Vector3f(4.f, 5.f, -1.f);
        EXPECT_EQ(Dbscan(alone, DbscanConfig{}), std::vector<int>(copies, copies >= 20 ? 0 : -1))
            << copies << " copies";
        Points p(3, copies + 1);
        p << alone, Eigen::Vector3f(4.f, 5.f + 1.7f, -1.f);
        EXPECT_EQ(Dbscan(p, DbscanConfig{}), std::vector<int>(copies + 1, copies >= 19 ? 0 : -1))
            << copies << " copies and one more";
        ExpectBothMatch(p, 1.75, 20, std::to_string(copies) + " copies");
        ExpectBothMatch(p, 1.75, copies + 1, std::to_string(copies) + " copies, all needed");
    }
}

TEST(Dbscan, SubsetMatchesGatheredCloudAndWorkspaceIsReusable) {
    const Points p = FrustumScene(2500, 11);
    std::mt19937_64 rng(3);
    DbscanWorkspace workspace;
    std::vector<int> labels, fresh;
    for (int round = 0; round < 4; ++round) {
        // A shuffled subset of a varying size, some indices repeated.
        std::vector<int> indices;
        std::uniform_int_distribution<int> pick(0, int(p.cols()) - 1);
        const int n = 300 + 600 * round;
        for (int i = 0; i < n; ++i) indices.push_back(pick(rng));
        Points gathered(3, n);
        for (int i = 0; i < n; ++i) gathered.col(i) = p.col(indices[i]);
        DbscanConfig config;
        config.min_samples = 8;
        const int k = Dbscan(p, indices, config, &labels, &workspace);
        EXPECT_EQ(labels, Dbscan(gathered, config)) << "round " << round;
        Dbscan(p, indices, config, &fresh);
        EXPECT_EQ(labels, fresh);
        EXPECT_EQ(k, *std::max_element(labels.begin(), labels.end()) + 1);
    }
}

TEST(Dbscan, NonFinitePointsAreNoiseAndNobodysNeighbour) {
    Points p(3, 21);
    for (int i = 0; i < 20; ++i) p.col(i) = Eigen::Vector3f(0.01f * float(i), 0.f, 0.f);
    p.col(20) = Eigen::Vector3f(std::numeric_limits<float>::quiet_NaN(), 0.f, 0.f);
    std::vector<int> labels = Dbscan(p, DbscanConfig{});
    EXPECT_EQ(std::count(labels.begin(), labels.end(), 0), 20);
    EXPECT_EQ(labels[20], -1);
    // With the NaN point replacing one of the 20, the others are one short of core.
    p.col(0) = Eigen::Vector3f(0.f, std::numeric_limits<float>::infinity(), 0.f);
    labels = Dbscan(p, DbscanConfig{});
    EXPECT_EQ(labels, std::vector<int>(21, -1));
    ExpectBothMatch(p, 1.75, 19, "non-finite");
}

TEST(Dbscan, FarOutlierFallsBackToTheKdTreeAndStaysExact) {
    // 1e7 m needs more than 2^21 grid cells along x: the grid path hands over to the kd-tree.
    Points p = FrustumScene(800, 21);
    p.col(5) = Eigen::Vector3f(1e7f, 0.f, 0.f);
    p.col(6) = Eigen::Vector3f(1e7f, 1.f, 0.f);
    ExpectBothMatch(p, 1.75, 2, "far outlier");
    ExpectBothMatch(p, 1.75, 20, "far outlier");
}

TEST(Dbscan, RejectsBadConfigurationAndIndices) {
    const Points p = UniformCloud(10, {1.f, 1.f, 1.f}, 1);
    std::vector<int> labels;
    EXPECT_THROW(Dbscan(p, DbscanConfig{0.0, 5}), std::invalid_argument);
    EXPECT_THROW(Dbscan(p, DbscanConfig{-1.0, 5}), std::invalid_argument);
    EXPECT_THROW(Dbscan(p, DbscanConfig{std::nan(""), 5}), std::invalid_argument);
    EXPECT_THROW(Dbscan(p, DbscanConfig{1.0, 0}), std::invalid_argument);
    EXPECT_THROW(Dbscan(p, {0, 10}, DbscanConfig{}, &labels), std::invalid_argument);
    EXPECT_THROW(Dbscan(p, {-1}, DbscanConfig{}, &labels), std::invalid_argument);
    EXPECT_THROW(Dbscan(p, {0}, DbscanConfig{}, nullptr), std::invalid_argument);
}

TEST(Dbscan, RangeAdaptationFollowsTheInverseSquareDownToTheFloor) {
    DbscanConfig config;
    config.min_samples = 20;
    config.reference_depth = 20.0;
    config.min_samples_far = 2;
    EXPECT_EQ(config.AtDepth(5.0).min_samples, 20);   // nearer than the reference: unchanged
    EXPECT_EQ(config.AtDepth(20.0).min_samples, 20);  // at the reference
    EXPECT_EQ(config.AtDepth(40.0).min_samples, 5);   // 20 * (20 / 40)^2
    EXPECT_EQ(config.AtDepth(60.0).min_samples, 2);   // round(2.22)
    EXPECT_EQ(config.AtDepth(200.0).min_samples, 2);  // the floor
    EXPECT_EQ(config.AtDepth(40.0).eps, config.eps);
    EXPECT_EQ(config.AtDepth(std::nan("")).min_samples, 20);  // no depth: no adaptation
    config.reference_depth = 0.0;
    EXPECT_EQ(config.AtDepth(200.0).min_samples, 20);  // off
    config.reference_depth = 20.0;
    config.min_samples_far = 0;  // a floor below 1 still leaves a valid min_samples
    EXPECT_EQ(config.AtDepth(1000.0).min_samples, 1);
}

TEST(Dbscan, SensorAdaptationScalesBySharePointsDownToTheFloor) {
    DbscanConfig config;
    config.min_samples = 20;
    config.reference_scan_points = 100000;
    config.min_samples_far = 2;
    EXPECT_EQ(config.AtScanPoints(106000).min_samples, 20);  // a 64-beam scan: unchanged
    EXPECT_EQ(config.AtScanPoints(100000).min_samples, 20);
    EXPECT_EQ(config.AtScanPoints(34000).min_samples, 7);  // nuScenes' 32 beams: round(6.8)
    EXPECT_EQ(config.AtScanPoints(1000).min_samples, 2);   // the floor
    EXPECT_EQ(config.AtScanPoints(0).min_samples, 2);
    EXPECT_EQ(config.AtScanPoints(-5).min_samples, 2);
    EXPECT_EQ(config.AtScanPoints(34000).eps, config.eps);
    // Then the range adaptation on top: 7 * (20 / 40)^2 = 1.75 -> the floor.
    EXPECT_EQ(config.AtScanPoints(34000).AtDepth(40.0).min_samples, 2);
    config.reference_scan_points = 0;
    EXPECT_EQ(config.AtScanPoints(1000).min_samples, 20);  // off
    config.reference_scan_points = 100000;
    config.min_samples_far = 0;  // a floor below 1 still leaves a valid min_samples
    EXPECT_EQ(config.AtScanPoints(10).min_samples, 1);
}

// A wedge of a real KITTI scan (above the road, 5-45 m ahead): real geometry, checked exactly.
TEST(Dbscan, RealKittiWedgeMatchesBruteForce) {
    FRUSTUM3D_REQUIRE_SHARED("data/kitti/training/velodyne/000001.bin");
    const Points scan =
        testing::ReadScanXyz(testing::SharedDir() / "data/kitti/training/velodyne/000001.bin", 4);
    std::vector<Eigen::Vector3f> kept;
    for (Eigen::Index i = 0; i < scan.cols(); ++i) {
        const Eigen::Vector3f q = scan.col(i);
        const float azimuth = std::atan2(q.y(), q.x());
        if (q.x() > 5.f && q.x() < 45.f && std::abs(azimuth) < 0.2f && q.z() > -1.4f) {
            kept.push_back(q);
        }
    }
    ASSERT_GT(kept.size(), 500u);
    Points p(3, Eigen::Index(kept.size()));
    for (std::size_t i = 0; i < kept.size(); ++i) p.col(Eigen::Index(i)) = kept[i];
    ExpectBothMatch(p, 1.75, 20, "kitti wedge");
    ExpectBothMatch(p, 0.5, 5, "kitti wedge small eps");
}

}  // namespace
}  // namespace frustum3d
