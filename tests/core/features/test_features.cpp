// The 22 statistics (hand-computed and brute-force references, degenerate clouds) and the
// feature-set composition (raw layout, fit on training rows only, single-sample transform,
// serialization, rank-deficient training sets), plus the no-allocation promise of the hot path.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "frustum3d/core/features/features.hpp"
#include "frustum3d/core/features/statistics_features.hpp"
#include "frustum3d/core/learners/pca.hpp"

// Counts heap allocations (operator new and Eigen both end in malloc) by interposing glibc's
// malloc; off under AddressSanitizer, which owns malloc itself.
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define FRUSTUM3D_NO_MALLOC_COUNT
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || !defined(__GLIBC__)
#define FRUSTUM3D_NO_MALLOC_COUNT
#endif
#ifndef FRUSTUM3D_NO_MALLOC_COUNT
namespace {
std::atomic<bool> g_count_allocations{false};
std::atomic<long> g_allocations{0};
}  // namespace
extern "C" void* __libc_malloc(size_t size);
extern "C" void* malloc(size_t size) noexcept {
    if (g_count_allocations.load(std::memory_order_relaxed)) ++g_allocations;
    return __libc_malloc(size);
}
#endif

namespace frustum3d {
namespace {

constexpr double kPi = std::numbers::pi;

Points RandomCloud(int n, uint32_t seed, Eigen::Vector3f scale = Eigen::Vector3f(4, 2, 1.5)) {
    std::mt19937 rng(seed);
    std::normal_distribution<float> normal;
    Points points(3, n);
    for (int i = 0; i < n; ++i) {
        points.col(i) = Eigen::Vector3f(normal(rng), normal(rng), normal(rng)).cwiseProduct(scale);
    }
    const Eigen::Matrix3f rotation =
        Eigen::AngleAxisf(float(seed) * 0.7f, Eigen::Vector3f::UnitZ()).toRotationMatrix();
    return (rotation * points).colwise() + Eigen::Vector3f(10.0f + float(seed), -3.0f, 0.5f);
}

// Random points on the surface of a yaw-rotated box of the given size, like a scanned object.
Points BoxSurface(int n, const Eigen::Vector3f& size, float yaw, uint32_t seed,
                  const Eigen::Vector3f& center = Eigen::Vector3f(8.0f, 2.0f, -0.8f)) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-0.5f, 0.5f);
    Points points(3, n);
    for (int i = 0; i < n; ++i) {
        Eigen::Vector3f p(u(rng), u(rng), u(rng));
        const int axis = int(rng() % 3);
        p[axis] = u(rng) < 0.0f ? -0.5f : 0.5f;
        points.col(i) = p.cwiseProduct(size);
    }
    const Eigen::Matrix3f rotation =
        Eigen::AngleAxisf(yaw, Eigen::Vector3f::UnitZ()).toRotationMatrix();
    return (rotation * points).colwise() + center;
}

// --- Statistics -------------------------------------------------------------------------------

TEST(Statistics, HandComputedSmallCloud) {
    Points points(3, 4);
    points << 0, 2, 0, 2,  //
        0, 0, 1, 1,        //
        0, 0, 0, 4;
    const Eigen::VectorXd s = ComputeStatistics(points);
    ASSERT_EQ(s.size(), kStatisticsSize);
    const Eigen::Vector3d mean(1.0, 0.5, 1.0);
    const Eigen::Vector3d median(1.0, 0.5, 0.0);  // even count: mean of the two middle values
    const Eigen::Vector3d mid(1.0, 0.5, 2.0);
    const Eigen::Vector3d extent(2.0, 1.0, 4.0);
    EXPECT_TRUE(s.segment<3>(kStatMeanX).isApprox(mean));
    EXPECT_TRUE(s.segment<3>(kStatMedianX).isApprox(median));
    EXPECT_TRUE(s.segment<3>(kStatMidRangeX).isApprox(mid));
    EXPECT_TRUE(s.segment<3>(kStatBoxCenterX).isApprox(mid));
    EXPECT_TRUE(s.segment<3>(kStatExtentX).isApprox(extent));
    EXPECT_DOUBLE_EQ(s[kStatVolume], 8.0);
    // Odd count: the middle value.
    const Eigen::VectorXd odd = ComputeStatistics(points.leftCols(3));
    EXPECT_DOUBLE_EQ(odd[kStatMedianX], 0.0);
    EXPECT_DOUBLE_EQ(odd[kStatMedianY], 0.0);
}

TEST(Statistics, PrincipalAxisAnglesOfKnownLines) {
    // A line along (1, 1, 0): 45 degrees to x and y, 90 to z; the negative axis the supplements.
    Points diagonal(3, 5);
    for (int i = 0; i < 5; ++i) diagonal.col(i) << float(i), float(i), 3.0f;
    const Eigen::VectorXd s = ComputeStatistics(diagonal);
    EXPECT_NEAR(s[kStatAxisAngleX], kPi / 4, 1e-6);
    EXPECT_NEAR(s[kStatAxisAngleY], kPi / 4, 1e-6);
    EXPECT_NEAR(s[kStatAxisAngleZ], kPi / 2, 1e-6);
    EXPECT_NEAR(s[kStatNegAxisAngleX], 3 * kPi / 4, 1e-6);
    EXPECT_NEAR(s[kStatNegAxisAngleY], 3 * kPi / 4, 1e-6);
    EXPECT_NEAR(s[kStatNegAxisAngleZ], kPi / 2, 1e-6);
    // Along (-1, 2, 0), given in either order: the axis is signed to x >= 0, i.e. (1, -2, 0).
    Points slanted(3, 3);
    slanted << 1, 0, -1,  //
        -2, 0, 2,         //
        0, 0, 0;
    const Eigen::VectorXd t = ComputeStatistics(slanted);
    EXPECT_NEAR(t[kStatAxisAngleX], std::acos(1.0 / std::sqrt(5.0)), 1e-6);
    EXPECT_NEAR(t[kStatAxisAngleY], std::acos(-2.0 / std::sqrt(5.0)), 1e-6);
    EXPECT_TRUE(ComputeStatistics(slanted.rowwise().reverse()).isApprox(t, 1e-12));
    // A vertical line has no x or y component: the sign goes by z.
    Points pole(3, 3);
    pole << 1, 1, 1, 2, 2, 2, 0, -1, 5;
    const Eigen::VectorXd u = ComputeStatistics(pole);
    EXPECT_NEAR(u[kStatAxisAngleZ], 0.0, 1e-6);
    EXPECT_NEAR(u[kStatNegAxisAngleZ], kPi, 1e-6);
    EXPECT_NEAR(u[kStatAxisAngleX], kPi / 2, 1e-6);
}

// Reference statistics by brute force: sorting, direct sums, and the covariance's largest
// eigenvector checked through its defining properties.
TEST(Statistics, MatchBruteForceOnRandomClouds) {
    for (int n : {2, 3, 10, 101, 1000}) {
        const Points points = RandomCloud(n, uint32_t(n));
        const Eigen::VectorXd s = ComputeStatistics(points);
        ASSERT_TRUE(s.allFinite());
        for (int axis = 0; axis < 3; ++axis) {
            std::vector<double> v(points.row(axis).data() ? size_t(n) : 0);
            double sum = 0.0;
            for (int i = 0; i < n; ++i) {
                v[size_t(i)] = points(axis, i);
                sum += points(axis, i);
            }
            std::sort(v.begin(), v.end());
            const double median =
                n % 2 ? v[size_t(n / 2)] : 0.5 * (v[size_t(n / 2 - 1)] + v[size_t(n / 2)]);
            EXPECT_NEAR(s[kStatMeanX + axis], sum / n, 1e-9);
            EXPECT_NEAR(s[kStatMedianX + axis], median, 1e-12);
            EXPECT_NEAR(s[kStatMidRangeX + axis], 0.5 * (v.front() + v.back()), 1e-12);
            EXPECT_NEAR(s[kStatBoxCenterX + axis], 0.5 * (v.front() + v.back()), 1e-12);
            EXPECT_NEAR(s[kStatExtentX + axis], v.back() - v.front(), 1e-12);
        }
        EXPECT_NEAR(s[kStatVolume], s[kStatExtentX] * s[kStatExtentY] * s[kStatExtentZ], 1e-9);

        // The axis from the angles: unit, x >= 0, an eigenvector of the covariance, and no
        // direction has more variance.
        Eigen::Vector3d axis;
        for (int k = 0; k < 3; ++k) axis[k] = std::cos(s[kStatAxisAngleX + k]);
        EXPECT_NEAR(axis.norm(), 1.0, 1e-9);
        EXPECT_GE(axis.x(), 0.0);
        for (int k = 0; k < 3; ++k) {
            EXPECT_NEAR(s[kStatNegAxisAngleX + k], kPi - s[kStatAxisAngleX + k], 1e-12);
        }
        const Eigen::Matrix3Xd centred = points.cast<double>().colwise() - s.segment<3>(0);
        const Eigen::Matrix3d covariance = centred * centred.transpose() / n;
        const double lambda = axis.dot(covariance * axis);
        EXPECT_LT((covariance * axis - lambda * axis).norm(), 1e-6 * covariance.norm());
        std::mt19937 rng(7);
        std::normal_distribution<double> normal;
        for (int trial = 0; trial < 200; ++trial) {
            const Eigen::Vector3d d =
                Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
            EXPECT_LE(d.dot(covariance * d), lambda * (1.0 + 1e-9));
        }
    }
}

TEST(Statistics, DegenerateCloudsAreFiniteAndDocumented) {
    const Eigen::VectorXd empty = ComputeStatistics(Points(3, 0));
    EXPECT_TRUE(empty.isZero(0.0));

    const Eigen::Vector3f p(1.5f, -2.0f, 0.25f);
    for (int n : {1, 7}) {
        const Eigen::VectorXd s = ComputeStatistics(p.replicate(1, n));
        for (int k = 0; k < 3; ++k) {
            EXPECT_DOUBLE_EQ(s[kStatMeanX + k], p[k]);
            EXPECT_DOUBLE_EQ(s[kStatMedianX + k], p[k]);
            EXPECT_DOUBLE_EQ(s[kStatMidRangeX + k], p[k]);
            EXPECT_DOUBLE_EQ(s[kStatExtentX + k], 0.0);
            // No spread, no axis: acos(0) for all six angles.
            EXPECT_DOUBLE_EQ(s[kStatAxisAngleX + k], kPi / 2);
            EXPECT_DOUBLE_EQ(s[kStatNegAxisAngleX + k], kPi / 2);
        }
        EXPECT_DOUBLE_EQ(s[kStatVolume], 0.0);
    }

    // Coplanar (z = 0): zero height and volume, the axis lies in the plane.
    Points plane = RandomCloud(50, 3);
    plane.row(2).setZero();
    const Eigen::VectorXd s = ComputeStatistics(plane);
    EXPECT_TRUE(s.allFinite());
    EXPECT_DOUBLE_EQ(s[kStatExtentZ], 0.0);
    EXPECT_DOUBLE_EQ(s[kStatVolume], 0.0);
    EXPECT_NEAR(s[kStatAxisAngleZ], kPi / 2, 1e-9);

    Points nan = RandomCloud(5, 1);
    nan(0, 2) = std::numeric_limits<float>::infinity();
    EXPECT_THROW(ComputeStatistics(nan), std::invalid_argument);
    StatisticsWorkspace workspace;
    Eigen::VectorXd wrong(21);
    EXPECT_THROW(ComputeStatistics(plane, &workspace, wrong), std::invalid_argument);
}

TEST(Statistics, TranslationMovesPositionsOnly) {
    const Points points = RandomCloud(300, 4);
    const Eigen::Vector3f shift(5.0f, -7.0f, 1.0f);
    const Eigen::VectorXd a = ComputeStatistics(points);
    const Eigen::VectorXd b = ComputeStatistics(points.colwise() + shift);
    for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(b[kStatMeanX + k] - a[kStatMeanX + k], shift[k], 1e-4);
        EXPECT_NEAR(b[kStatMedianX + k] - a[kStatMedianX + k], shift[k], 1e-4);
    }
    EXPECT_NEAR(b[kStatVolume], a[kStatVolume], 1e-3 * a[kStatVolume]);
    EXPECT_TRUE(b.tail(6).isApprox(a.tail(6), 1e-4));
}

// --- Feature-set composition ---------------------------------------------------------------

FeatureConfig FastConfig(const std::string& blocks = "paper") {
    FeatureConfig config;
    config.blocks = FeatureBlocksOf(blocks);
    config.esf.samples = 2000;
    return config;
}

// Raw features of a varied training set: boxes of random sizes and headings.
Eigen::MatrixXd RawTrainingSet(const FeatureExtractor& extractor, int objects, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    FeatureWorkspace workspace;
    Eigen::MatrixXd raw(objects, extractor.RawSize());
    for (int i = 0; i < objects; ++i) {
        const Eigen::Vector3f size(0.5f + 4.0f * u(rng), 0.5f + 2.0f * u(rng), 0.5f + u(rng));
        const Eigen::Vector3f center(5.0f + 30.0f * u(rng), 10.0f * u(rng) - 5.0f, u(rng) - 1.0f);
        const Points cloud =
            BoxSurface(100 + int(900 * u(rng)), size, 6.0f * u(rng), rng(), center);
        raw.row(i) = extractor.RawFeatures(cloud, &workspace).transpose();
    }
    return raw;
}

TEST(Features, SizesPerSet) {
    const FeatureExtractor paper(FastConfig());
    EXPECT_EQ(paper.NumBlocks(), 2);
    EXPECT_EQ(paper.block(0).Name(), "esf");
    EXPECT_EQ(paper.block(1).Name(), "statistics");
    EXPECT_EQ(paper.RawSize(), 662);
    EXPECT_EQ(paper.RawOffset(1), 640);
    EXPECT_EQ(paper.OutputSize(), 42);
    // The pipeline default samples fewer triplets than ESF's own; the rest stays ESF's default.
    EXPECT_EQ(FeatureConfig{}.blocks, FeatureBlocksOf("grid,statistics,ray"));
    EXPECT_EQ(FeatureConfig{}.esf.samples, 2000);
    EXPECT_EQ(FeatureConfig{}.esf.grid, EsfConfig{}.grid);
    EXPECT_EQ(FeatureConfig{}.esf.bins, 64);
    EXPECT_EQ(FeatureExtractor(FastConfig("statistics")).OutputSize(), 22);
    EXPECT_EQ(FeatureExtractor(FastConfig("statistics")).RawSize(), 22);
    EXPECT_EQ(FeatureExtractor(FastConfig("esf")).OutputSize(), 20);
    // Blocks in the order given.
    const FeatureExtractor reversed(FastConfig("statistics,esf"));
    EXPECT_EQ(reversed.block(0).Name(), "statistics");
    EXPECT_EQ(reversed.RawOffset(1), 22);
    FeatureConfig bad = FastConfig();
    bad.pca_components = 0;
    EXPECT_THROW(FeatureExtractor{bad}, std::invalid_argument);
    bad.blocks = {"statistics"};
    EXPECT_NO_THROW(FeatureExtractor{bad});  // no PCA in this set
    bad.blocks = {"esf"};
    bad.pca_components = 20;
    bad.esf.grid = 1;
    EXPECT_THROW(FeatureExtractor{bad}, std::invalid_argument);
    bad = FastConfig();
    bad.blocks = {};
    EXPECT_THROW(FeatureExtractor{bad}, std::invalid_argument);
    bad.blocks = {"statistics", "statistics"};
    EXPECT_THROW(FeatureExtractor{bad}, std::invalid_argument);
    bad.blocks = {"colour"};
    EXPECT_THROW(FeatureExtractor{bad}, std::invalid_argument);
}

TEST(Features, BlockSpecifications) {
    EXPECT_EQ(FeatureBlocksOf("paper"), (std::vector<std::string>{"esf", "statistics"}));
    EXPECT_EQ(FeatureBlocksOf("statistics"), (std::vector<std::string>{"statistics"}));
    EXPECT_EQ(FeatureBlocksOf("statistics,esf"), (std::vector<std::string>{"statistics", "esf"}));
    EXPECT_THROW(FeatureBlocksOf(""), std::invalid_argument);
    EXPECT_THROW(FeatureBlocksOf("esf,esf"), std::invalid_argument);
    try {
        FeatureBlocksOf("esf,colour");
        ADD_FAILURE() << "no exception";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("'colour'"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("statistics"), std::string::npos) << e.what();
    }
    EXPECT_EQ(FeatureBlockNames(),
              (std::vector<std::string>{"esf", "grid", "statistics", "ray", "shape", "proposal"}));
}

// The BEV grid's known answers: 8 x 0.75 m cells around the points' BEV centroid, cell
// (u, v) = (x, y) offsets from -3 m; shares of the points, then the highest z per cell.
TEST(Features, GridBlockCountsSharesAndHeightsPerCell) {
    FeatureConfig config = FastConfig("grid");
    const FeatureExtractor grid(config);
    ASSERT_EQ(grid.RawSize(), 128);
    EXPECT_EQ(grid.OutputSize(), 20);
    // Five points whose BEV centroid is (0, 0): two share the cell of (0.1, 0.1), two sit in
    // opposite corner cells, one of them below the ground.
    Points cloud(3, 5);
    cloud.col(0) << 0.1f, 0.1f, 1.2f;
    cloud.col(1) << 0.2f, 0.3f, 0.4f;
    cloud.col(2) << -2.9f, 2.9f, 0.7f;
    cloud.col(3) << 2.9f, -2.9f, -0.5f;  // below the ground: the cell's height stays 0
    cloud.col(4) << -0.3f, -0.4f, 0.9f;
    const Eigen::Vector2d centroid = cloud.topRows<2>().cast<double>().rowwise().mean();
    ASSERT_NEAR(centroid.norm(), 0.0, 1e-6);
    FeatureWorkspace workspace;
    const Eigen::VectorXd raw = grid.RawFeatures(cloud, &workspace);
    auto cell = [](double x, double y) {
        return int((x + 3.0) / 0.75) * 8 + int((y + 3.0) / 0.75);
    };
    EXPECT_DOUBLE_EQ(raw[cell(0.1, 0.1)], 0.4);  // points 0 and 1 share cell (4, 4)
    EXPECT_DOUBLE_EQ(raw[64 + cell(0.1, 0.1)], double(1.2f));
    EXPECT_DOUBLE_EQ(raw[cell(-2.9, 2.9)], 0.2);
    EXPECT_DOUBLE_EQ(raw[64 + cell(-2.9, 2.9)], double(0.7f));
    EXPECT_DOUBLE_EQ(raw[cell(2.9, -2.9)], 0.2);
    EXPECT_EQ(raw[64 + cell(2.9, -2.9)], 0.0);
    EXPECT_DOUBLE_EQ(raw[cell(-0.3, -0.4)], 0.2);
    EXPECT_NEAR(raw.head(64).sum(), 1.0, 1e-12);
    // A point beyond the grid counts nowhere (its share is lost, not clamped into an edge cell).
    Points far = cloud;
    far.col(2) << -20.0f, 20.0f, 0.7f;
    far.col(3) << 20.0f, -20.0f, 0.7f;
    const Eigen::VectorXd out = grid.RawFeatures(far, &workspace);
    EXPECT_NEAR(out.head(64).sum(), 0.6, 1e-12);
    // Empty: zeros; non-finite: an error; bad sizes: an error.
    EXPECT_EQ(grid.RawFeatures(Points(3, 0), &workspace), Eigen::VectorXd::Zero(128));
    Points bad = cloud;
    bad(0, 2) = std::nanf("");
    EXPECT_THROW(grid.RawFeatures(bad, &workspace), std::invalid_argument);
    config.grid.cells = 0;
    EXPECT_THROW(FeatureExtractor{config}, std::invalid_argument);
    config.grid.cells = 8;
    config.grid.cell_size = -1.0;
    EXPECT_THROW(FeatureExtractor{config}, std::invalid_argument);
}

TEST(Features, RawLayoutIsTheBlocksInOrder) {
    const Points cloud = BoxSurface(800, Eigen::Vector3f(4.2f, 1.8f, 1.5f), 0.3f, 1);
    const FeatureExtractor paper(FastConfig());
    FeatureWorkspace workspace;
    const Eigen::VectorXd raw = paper.RawFeatures(cloud, &workspace);
    EXPECT_TRUE(raw.head(640).isApprox(ComputeEsf(cloud, paper.config().esf).cast<double>()));
    EXPECT_TRUE(raw.tail(22).isApprox(ComputeStatistics(cloud)));
    // A set holds only its blocks; a workspace from another set is rebuilt.
    const FeatureExtractor statistics(FastConfig("statistics"));
    const Eigen::VectorXd s = statistics.RawFeatures(cloud, &workspace);
    EXPECT_EQ(s, raw.tail(22));
    const FeatureExtractor esf(FastConfig("esf"));
    const Eigen::VectorXd e = esf.RawFeatures(cloud, &workspace);
    EXPECT_EQ(e, raw.head(640));
    Eigen::VectorXd wrong(100);
    EXPECT_THROW(paper.RawFeatures(cloud, &workspace, wrong), std::invalid_argument);
}

TEST(Features, FitOnTrainingRowsAndTransformEverySplit) {
    FeatureExtractor extractor(FastConfig());
    const Eigen::MatrixXd train = RawTrainingSet(extractor, 60, 1);
    const Eigen::MatrixXd test = RawTrainingSet(extractor, 10, 2);
    EXPECT_FALSE(extractor.fitted());
    EXPECT_THROW(extractor.Transform(train), std::logic_error);
    extractor.Fit(train);
    ASSERT_TRUE(extractor.fitted());

    const Eigen::MatrixXd features = extractor.Transform(train);
    ASSERT_EQ(features.cols(), 42);
    // PCA scores: zero mean on the training split, variances descending.
    const Eigen::MatrixXd scores = features.leftCols(20);
    EXPECT_LT(scores.colwise().mean().cwiseAbs().maxCoeff(), 1e-9);
    const Eigen::RowVectorXd variance = scores.array().square().colwise().sum() / 59.0;
    for (int i = 1; i < 20; ++i) EXPECT_GE(variance[i - 1], variance[i] * (1.0 - 1e-9));
    EXPECT_TRUE(variance.transpose().isApprox(
        extractor.block(0).Save().Vector("explained_variance"), 1e-8));
    // Statistics: zero mean, unit population variance on the training split.
    const Eigen::MatrixXd stats = features.rightCols(22);
    EXPECT_LT(stats.colwise().mean().cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_TRUE(stats.array().square().colwise().mean().isApprox(
        Eigen::RowVectorXd::Ones(22).array(), 1e-9));
    // The scalers saw the training rows only: the test split is transformed, not refitted.
    const Eigen::MatrixXd test_features = extractor.Transform(test);
    EXPECT_GT(test_features.rightCols(22).colwise().mean().cwiseAbs().maxCoeff(), 1e-3);

    // Single sample = matrix row (the fused MinMax + PCA path included).
    Eigen::VectorXd out(42);
    for (int i = 0; i < test.rows(); ++i) {
        extractor.Transform(test.row(i), out);
        EXPECT_TRUE(out.transpose().isApprox(test_features.row(i), 1e-10)) << "row " << i;
    }
    Eigen::VectorXd wrong(41);
    EXPECT_THROW(extractor.Transform(test.row(0), wrong), std::invalid_argument);
    EXPECT_THROW(extractor.Transform(test.leftCols(100)), std::invalid_argument);
}

TEST(Features, EachBlockTransformsItsOwnColumns) {
    FeatureExtractor paper(FastConfig());
    const Eigen::MatrixXd train = RawTrainingSet(paper, 30, 3);
    paper.Fit(train);
    const Eigen::MatrixXd all = paper.Transform(train);
    FeatureExtractor statistics(FastConfig("statistics"));
    statistics.Fit(train.rightCols(22));
    EXPECT_TRUE(statistics.Transform(train.rightCols(22)).isApprox(all.rightCols(22), 1e-12));
    FeatureExtractor esf(FastConfig("esf"));
    esf.Fit(train.leftCols(640));
    EXPECT_TRUE(esf.Transform(train.leftCols(640)).isApprox(all.leftCols(20), 1e-12));
    Eigen::VectorXd out(20);
    esf.Transform(train.row(4).head(640), out);
    EXPECT_TRUE(out.transpose().isApprox(all.row(4).head(20), 1e-10));
    // A copy is independent of the original.
    FeatureExtractor copy = paper;
    copy.Fit(RawTrainingSet(paper, 30, 33));
    EXPECT_EQ(paper.Transform(train), all);
    EXPECT_FALSE(copy.Transform(train).isApprox(all, 1e-6));
}

TEST(Features, FromParametersReproducesTheFit) {
    FeatureExtractor fitted(FastConfig());
    const Eigen::MatrixXd train = RawTrainingSet(fitted, 40, 4);
    fitted.Fit(train);
    const std::vector<Parameters> saved = {fitted.block(0).Save(), fitted.block(1).Save()};
    const FeatureExtractor loaded = FeatureExtractor::FromParameters(fitted.config(), saved);
    EXPECT_EQ(loaded.Transform(train), fitted.Transform(train));
    // Mismatched parameters are refused.
    FeatureConfig other = FastConfig();
    other.pca_components = 10;
    EXPECT_THROW(FeatureExtractor::FromParameters(other, saved), std::invalid_argument);
    EXPECT_THROW(FeatureExtractor::FromParameters(fitted.config(), {saved[0]}),
                 std::invalid_argument);
    EXPECT_THROW(FeatureExtractor::FromParameters(fitted.config(), {saved[0], Parameters{}}),
                 std::invalid_argument);
    EXPECT_THROW(FeatureExtractor::FromParameters(fitted.config(), {saved[1], saved[0]}),
                 std::invalid_argument);
    // The statistics set needs only its own.
    const FeatureExtractor statistics =
        FeatureExtractor::FromParameters(FastConfig("statistics"), {saved[1]});
    EXPECT_TRUE(statistics.fitted());
}

TEST(Features, TinyTrainingSetsKeepTheOutputSize) {
    FeatureExtractor extractor(FastConfig());
    const Eigen::MatrixXd train = RawTrainingSet(extractor, 5, 5);
    extractor.Fit(train);
    const Parameters esf = extractor.block(0).Save();
    const Pca pca = Pca::FromParameters(esf.Vector("pca_mean"), esf.Matrix("pca_components"),
                                        esf.Vector("explained_variance"));
    EXPECT_EQ(pca.rank(), 4);  // 5 samples span 4 centred directions
    const Eigen::MatrixXd features = extractor.Transform(RawTrainingSet(extractor, 3, 6));
    EXPECT_EQ(features.cols(), 42);
    EXPECT_TRUE(features.allFinite());
    EXPECT_TRUE(features.middleCols(4, 16).isZero(0.0));
    // A failed fit leaves the previous one in place.
    Eigen::MatrixXd bad = train;
    bad(0, 3) = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(extractor.Fit(bad), std::invalid_argument);
    EXPECT_THROW(extractor.Fit(train.leftCols(600)), std::invalid_argument);
    EXPECT_THROW(extractor.Fit(train.topRows(0)), std::invalid_argument);
    EXPECT_TRUE(extractor.fitted());
    EXPECT_EQ(extractor.Transform(train), FeatureExtractor(extractor).Transform(train));
}

#ifndef FRUSTUM3D_NO_MALLOC_COUNT
TEST(Features, HotPathDoesNotAllocate) {
    FeatureExtractor extractor(FastConfig());
    extractor.Fit(RawTrainingSet(extractor, 30, 7));
    const Points big = BoxSurface(3000, Eigen::Vector3f(4.0f, 1.8f, 1.5f), 1.0f, 8);
    const Points small = BoxSurface(500, Eigen::Vector3f(0.8f, 0.6f, 1.7f), 2.0f, 9);
    FeatureWorkspace workspace;
    Eigen::VectorXd raw(extractor.RawSize());
    Eigen::VectorXd out(extractor.OutputSize());
    Eigen::VectorXd stats(kStatisticsSize);
    Eigen::VectorXf esf(kEsfSize);
    EsfWorkspace esf_workspace;
    StatisticsWorkspace statistics_workspace;
    extractor.RawFeatures(big, &workspace, raw);  // grows the workspaces
    ComputeEsf(big, extractor.config().esf, &esf_workspace, esf);
    ComputeStatistics(big, &statistics_workspace, stats);

    // The counter itself works.
    g_allocations = 0;
    g_count_allocations = true;
    {
        const Eigen::VectorXd probe = Eigen::VectorXd::Zero(1000);
        EXPECT_EQ(probe.size(), 1000);
    }
    g_count_allocations = false;
    ASSERT_GT(g_allocations.load(), 0);

    g_allocations = 0;
    g_count_allocations = true;
    for (const Points* cloud : {&small, &big}) {
        extractor.RawFeatures(*cloud, &workspace, raw);
        extractor.Transform(raw, out);
        ComputeEsf(*cloud, extractor.config().esf, &esf_workspace, esf);
        ComputeStatistics(*cloud, &statistics_workspace, stats);
    }
    g_count_allocations = false;
    EXPECT_EQ(g_allocations.load(), 0);
    EXPECT_TRUE(out.allFinite());
}
#endif

}  // namespace
}  // namespace frustum3d
