// ESF descriptor: layout and normalisation, determinism, qualitative shape properties (line,
// plate, hollow and solid box), scale and translation invariance, degenerate input.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "frustum3d/core/esf.hpp"

namespace frustum3d {
namespace {

constexpr int kBins = 64;

// Sum of one histogram (in/out/mixed or ratio) of a descriptor.
float HistogramSum(const Eigen::VectorXf& d, EsfHistogram h, int bins = kBins) {
    return d.segment(int(h) * bins, bins).sum();
}

// Sum of one family (three histograms starting at `first`).
float FamilySum(const Eigen::VectorXf& d, EsfHistogram first, int bins = kBins) {
    return d.segment(int(first) * bins, 3 * bins).sum();
}

// Mass of bin `bin` summed over the three classes of the family starting at `first`.
float FamilyBin(const Eigen::VectorXf& d, EsfHistogram first, int bin, int bins = kBins) {
    float sum = 0.0f;
    for (int c = 0; c < 3; ++c) sum += d[(int(first) + c) * bins + bin];
    return sum;
}

Points Line(int n) {
    const Eigen::Vector3f start(5.0f, -2.0f, 0.3f);
    const Eigen::Vector3f direction = Eigen::Vector3f(1.0f, 0.5f, 0.2f).normalized();
    Points points(3, n);
    for (int i = 0; i < n; ++i)
        points.col(i) = start + direction * (4.0f * float(i) / float(n - 1));
    return points;
}

// A lattice dense enough that every voxel of the 64-grid it touches is occupied.
Points Plate() {
    const int nx = 160;
    const int ny = 80;
    Points points(3, nx * ny);
    for (int i = 0; i < nx; ++i) {
        for (int j = 0; j < ny; ++j) {
            points.col(i * ny + j) << 2.0f * float(i) / float(nx - 1), float(j) / float(ny - 1),
                0.0f;
        }
    }
    return points;
}

Points SolidBox() {
    const int nx = 100;
    const int ny = 50;
    const int nz = 50;
    Points points(3, nx * ny * nz);
    int k = 0;
    for (int i = 0; i < nx; ++i) {
        for (int j = 0; j < ny; ++j) {
            for (int l = 0; l < nz; ++l) {
                points.col(k++) << 2.0f * float(i) / float(nx - 1), float(j) / float(ny - 1),
                    float(l) / float(nz - 1);
            }
        }
    }
    return points;
}

// Random points on the six faces of a 2 x 1 x 1 box (area-weighted), like a dense scan.
Points HollowBox(int n, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    const Eigen::Vector3f size(2.0f, 1.0f, 1.0f);
    Points points(3, n);
    for (int i = 0; i < n; ++i) {
        // Face areas: x faces 1, y faces 2, z faces 2 (each twice): total 10.
        const float pick = u(rng) * 10.0f;
        const int axis = pick < 2.0f ? 0 : (pick < 6.0f ? 1 : 2);
        Eigen::Vector3f p(u(rng) * size.x(), u(rng) * size.y(), u(rng) * size.z());
        p[axis] = u(rng) < 0.5f ? 0.0f : size[axis];
        points.col(i) = p;
    }
    return points;
}

float L1(const Eigen::VectorXf& a, const Eigen::VectorXf& b) { return (a - b).cwiseAbs().sum(); }

TEST(Esf, SizeFinitenessAndFamilyNormalisation) {
    const Eigen::VectorXf d = ComputeEsf(HollowBox(2000, 1));
    ASSERT_EQ(d.size(), kEsfSize);
    EXPECT_TRUE(d.allFinite());
    EXPECT_GE(d.minCoeff(), 0.0f);
    EXPECT_NEAR(FamilySum(d, EsfHistogram::kD2In), 1.0f, 1e-4f);
    EXPECT_NEAR(FamilySum(d, EsfHistogram::kA3In), 1.0f, 1e-4f);
    EXPECT_NEAR(FamilySum(d, EsfHistogram::kD3In), 1.0f, 1e-4f);
    EXPECT_NEAR(HistogramSum(d, EsfHistogram::kD2Ratio), 1.0f, 1e-4f);
    EXPECT_NEAR(d.sum(), 4.0f, 1e-3f);
}

TEST(Esf, OtherBinCountsChangeTheSize) {
    EsfConfig config;
    config.bins = 16;
    config.samples = 3000;
    const Eigen::VectorXf d = ComputeEsf(HollowBox(500, 2), config);
    ASSERT_EQ(d.size(), 160);
    EXPECT_NEAR(FamilySum(d, EsfHistogram::kA3In, 16), 1.0f, 1e-4f);
    EXPECT_NEAR(HistogramSum(d, EsfHistogram::kD2Ratio, 16), 1.0f, 1e-4f);
}

TEST(Esf, AnyGridSizeWorks) {
    // 50 is not a power of two (another index path); 16 and 256 are.
    for (int grid : {16, 50, 256}) {
        EsfConfig config;
        config.grid = grid;
        config.samples = 5000;
        const Eigen::VectorXf plate = ComputeEsf(Plate(), config);
        const Eigen::VectorXf hollow = ComputeEsf(HollowBox(5000, 8), config);
        EXPECT_NEAR(FamilySum(hollow, EsfHistogram::kD2In), 1.0f, 1e-4f) << grid;
        // The plate's lattice is denser than the voxels up to grid 64, not at 256: holes appear.
        if (grid <= 64) {
            EXPECT_GT(HistogramSum(plate, EsfHistogram::kD2In), 0.99f) << grid;
        } else {
            EXPECT_LT(HistogramSum(plate, EsfHistogram::kD2In), 0.9f) << grid;
        }
        EXPECT_LT(HistogramSum(hollow, EsfHistogram::kD2In), 0.5f) << grid;
    }
    // Grid size does not change the distances, only the classes.
    EsfConfig coarse;
    coarse.grid = 50;
    const Points cloud = HollowBox(2000, 9);
    const Eigen::VectorXf a = ComputeEsf(cloud);
    const Eigen::VectorXf b = ComputeEsf(cloud, coarse);
    for (int bin = 0; bin < kBins; ++bin) {
        EXPECT_FLOAT_EQ(FamilyBin(a, EsfHistogram::kD2In, bin),
                        FamilyBin(b, EsfHistogram::kD2In, bin));
    }
}

TEST(Esf, DeterministicForASeedWhateverTheWorkspaceHeld) {
    const Points cloud = HollowBox(1500, 3);
    EsfConfig config;
    config.samples = 5000;
    EsfWorkspace workspace;
    Eigen::VectorXf first(kEsfSize);
    Eigen::VectorXf second(kEsfSize);
    Eigen::VectorXf other(kEsfSize);
    ComputeEsf(cloud, config, &workspace, first);
    // Dirty the workspace with a bigger cloud and a different grid in between.
    EsfConfig coarse = config;
    coarse.grid = 16;
    ComputeEsf(SolidBox(), config, &workspace, other);
    ComputeEsf(Plate(), coarse, &workspace, other);
    ComputeEsf(cloud, config, &workspace, second);
    EXPECT_EQ(first, second);
    EXPECT_EQ(first, ComputeEsf(cloud, config));

    // Another seed samples other triplets: different numbers, the same shape.
    config.seed = 99;
    const Eigen::VectorXf reseeded = ComputeEsf(cloud, config);
    EXPECT_NE(first, reseeded);
    EXPECT_LT(L1(first, reseeded), 0.5f);
}

TEST(Esf, StraightLineHasAllAnglesAtZeroOrPiAndNoArea) {
    const Eigen::VectorXf d = ComputeEsf(Line(500));
    const float flat = FamilyBin(d, EsfHistogram::kA3In, 0) + FamilyBin(d, EsfHistogram::kA3In, 63);
    EXPECT_GT(flat, 0.999f);
    // Per triplet one angle is pi and two are 0.
    EXPECT_NEAR(FamilyBin(d, EsfHistogram::kA3In, 63), 1.0f / 3.0f, 0.01f);
    EXPECT_GT(FamilyBin(d, EsfHistogram::kD3In, 0), 0.999f);
    // The segment between two points of a densely sampled line crosses only occupied voxels.
    EXPECT_GT(HistogramSum(d, EsfHistogram::kD2In), 0.95f);
    // Distances spread over the whole range: the line is its own bounding-box diagonal.
    float far = 0.0f;
    for (int b = 32; b < 64; ++b) far += FamilyBin(d, EsfHistogram::kD2In, b);
    EXPECT_GT(far, 0.15f);
}

TEST(Esf, DenseFlatPlateIsAllInWithSpreadAreasAndAngles) {
    const Eigen::VectorXf d = ComputeEsf(Plate());
    // Every voxel of the plate is occupied and the voxel lines stay in its layer.
    EXPECT_GT(HistogramSum(d, EsfHistogram::kD2In), 0.99f);
    EXPECT_GT(HistogramSum(d, EsfHistogram::kD3In), 0.97f);
    EXPECT_GT(d[int(EsfHistogram::kD2Ratio) * kBins + 63], 0.99f);
    // A plane has real triangles: most D3 mass away from 0, and angles away from 0 and pi.
    float small_area = 0.0f;
    for (int b = 0; b < 4; ++b) small_area += FamilyBin(d, EsfHistogram::kD3In, b);
    EXPECT_LT(small_area, 0.1f);
    const float degenerate =
        FamilyBin(d, EsfHistogram::kA3In, 0) + FamilyBin(d, EsfHistogram::kA3In, 63);
    EXPECT_LT(degenerate, 0.1f);
}

// Mass of the D2-ratio histogram below half-occupied lines.
float MostlyEmptyLines(const Eigen::VectorXf& d) {
    return d.segment(int(EsfHistogram::kD2Ratio) * kBins, kBins / 2).sum();
}

TEST(Esf, SolidBoxIsInsideAndHollowBoxIsNot) {
    const Eigen::VectorXf solid = ComputeEsf(SolidBox());
    const Eigen::VectorXf hollow = ComputeEsf(HollowBox(20000, 4));
    EXPECT_GT(HistogramSum(solid, EsfHistogram::kD2In), 0.99f);
    EXPECT_GT(solid[int(EsfHistogram::kD2Ratio) * kBins + 63], 0.99f);
    EXPECT_EQ(MostlyEmptyLines(solid), 0.0f);
    // Lines between different faces of a hollow box cross its empty inside.
    EXPECT_GT(MostlyEmptyLines(hollow), 0.6f);
    EXPECT_GT(HistogramSum(hollow, EsfHistogram::kD2Out), 0.1f);
    EXPECT_LT(HistogramSum(hollow, EsfHistogram::kD2In), 0.1f);
    EXPECT_LT(HistogramSum(hollow, EsfHistogram::kD3In), 0.01f);
}

TEST(Esf, DifferentShapesAreFarApartComparedWithSamplingNoise) {
    EsfConfig config;
    const Eigen::VectorXf line = ComputeEsf(Line(500), config);
    const Eigen::VectorXf plate = ComputeEsf(Plate(), config);
    const Eigen::VectorXf hollow = ComputeEsf(HollowBox(5000, 5), config);
    config.seed = 7;
    const Eigen::VectorXf hollow_reseeded = ComputeEsf(HollowBox(5000, 5), config);
    const float noise = L1(hollow, hollow_reseeded);
    EXPECT_GT(L1(line, plate), 10.0f * noise);
    EXPECT_GT(L1(line, hollow), 10.0f * noise);
    EXPECT_GT(L1(plate, hollow), 10.0f * noise);
}

TEST(Esf, ScaleTranslationAndOrderDoNotChangeTheShape) {
    const Points cloud = HollowBox(3000, 6);
    const Eigen::VectorXf reference = ComputeEsf(cloud);
    // Scaling and translating keeps the normalised geometry; the same seed samples the same
    // triplets, so only voxels at rounding boundaries can differ.
    const Points moved = (3.0f * cloud).colwise() + Eigen::Vector3f(10.0f, -5.0f, 2.0f);
    EXPECT_LT(L1(reference, ComputeEsf(moved)), 0.05f);
    // Reordering the points samples other triplets: the difference is sampling noise.
    Points reversed = cloud.rowwise().reverse();
    EsfConfig config;
    config.seed = 5;
    const float noise = L1(reference, ComputeEsf(cloud, config));
    EXPECT_LT(L1(reference, ComputeEsf(reversed)), 2.0f * noise + 0.05f);
}

TEST(Esf, DegenerateCloudsGiveZeros) {
    for (int n : {0, 1, 2}) {
        const Eigen::VectorXf d = ComputeEsf(Points::Random(3, n));
        ASSERT_EQ(d.size(), kEsfSize);
        EXPECT_TRUE(d.isZero(0.0f)) << n << " points";
    }
    const Points same = Eigen::Vector3f(4.0f, 1.0f, -1.0f).replicate(1, 50);
    EXPECT_TRUE(ComputeEsf(same).isZero(0.0f));
    // Three points are enough for a finite, normalised descriptor.
    Points triangle(3, 3);
    triangle << 0, 1, 0, 0, 0, 1, 0, 0, 0;
    const Eigen::VectorXf d = ComputeEsf(triangle);
    EXPECT_TRUE(d.allFinite());
    EXPECT_NEAR(FamilySum(d, EsfHistogram::kA3In), 1.0f, 1e-4f);
    // Duplicated points: angles with a zero-length side are skipped, the rest stays normalised.
    Points duplicated(3, 4);
    duplicated << 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0;
    const Eigen::VectorXf dup = ComputeEsf(duplicated);
    EXPECT_TRUE(dup.allFinite());
    EXPECT_NEAR(FamilySum(dup, EsfHistogram::kA3In), 1.0f, 1e-4f);
    EXPECT_NEAR(FamilySum(dup, EsfHistogram::kD2In), 1.0f, 1e-4f);
}

TEST(Esf, RejectsBadInput) {
    Points nan_cloud = HollowBox(10, 7);
    nan_cloud(1, 3) = std::numeric_limits<float>::quiet_NaN();
    EXPECT_THROW(ComputeEsf(nan_cloud), std::invalid_argument);
    EsfWorkspace workspace;
    Eigen::VectorXf wrong(100);
    EXPECT_THROW(ComputeEsf(HollowBox(10, 7), EsfConfig{}, &workspace, wrong),
                 std::invalid_argument);
    Eigen::VectorXf right(kEsfSize);
    EXPECT_THROW(ComputeEsf(HollowBox(10, 7), EsfConfig{}, nullptr, right), std::invalid_argument);
    auto with = [](auto change) {
        EsfConfig config;
        change(config);
        return config;
    };
    EXPECT_THROW(ValidateEsfConfig(with([](EsfConfig& c) { c.samples = 0; })),
                 std::invalid_argument);
    EXPECT_THROW(ValidateEsfConfig(with([](EsfConfig& c) { c.grid = 1; })), std::invalid_argument);
    EXPECT_THROW(ValidateEsfConfig(with([](EsfConfig& c) { c.grid = 257; })),
                 std::invalid_argument);
    EXPECT_THROW(ValidateEsfConfig(with([](EsfConfig& c) { c.bins = 0; })), std::invalid_argument);
    EXPECT_THROW(ValidateEsfConfig(with([](EsfConfig& c) { c.out_ratio = 1.0f; })),
                 std::invalid_argument);
    EXPECT_NO_THROW(ValidateEsfConfig(EsfConfig{}));
}

}  // namespace
}  // namespace frustum3d
