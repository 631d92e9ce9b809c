// ESF descriptor: PCL 1.13's pcl::ESFEstimation rule for rule (against PCL's own vectors on
// synthetic shapes and real clusters: tests/datasets/test_esf_pcl_reference.cpp). Layout and
// unit sum, determinism, qualitative shape properties (plate, hollow and solid box), scale and
// translation invariance, degenerate input.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "esf_support.hpp"
#include "frustum3d/core/base/random.hpp"
#include "frustum3d/core/features/esf.hpp"
#include "frustum3d/core/geometry/box3d.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

using testing::kBins;
using testing::L1;
using testing::Median;
using testing::Pearson;
using testing::Sphere;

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

// ---------------------------------------------------------------------------------------------
// Properties of the descriptor itself.

TEST(Esf, SizeFinitenessAndUnitSum) {
    const Eigen::VectorXf d = ComputeEsf(HollowBox(2000, 1));
    ASSERT_EQ(d.size(), kEsfSize);
    EXPECT_TRUE(d.allFinite());
    EXPECT_GE(d.minCoeff(), 0.0f);
    EXPECT_NEAR(d.sum(), 1.0f, 1e-5f);
    for (EsfHistogram first : {EsfHistogram::kA3In, EsfHistogram::kD3In, EsfHistogram::kD2In}) {
        EXPECT_GT(FamilySum(d, first), 0.05f) << int(first);
    }
}

TEST(Esf, PclWeightsFixTheFamilyShares) {
    // D2 and D3 bin every accepted pair and triangle: with all lines IN (a dense plate) the
    // blocks hold 3 pairs x 0.5 : 1 triangle x 0.5, and the A3 IN block the voxel counts / 32 x
    // 0.5 of 3 angles per triangle.
    const Eigen::VectorXf d = ComputeEsf(Plate());
    EXPECT_NEAR(HistogramSum(d, EsfHistogram::kD2In) / HistogramSum(d, EsfHistogram::kD3In), 3.0f,
                0.1f);
    EXPECT_LT(HistogramSum(d, EsfHistogram::kD2Ratio), 0.01f);
}

TEST(Esf, OtherBinCountsChangeTheSize) {
    EsfConfig config;
    config.bins = 16;
    config.samples = 3000;
    const Eigen::VectorXf d = ComputeEsf(HollowBox(500, 2), config);
    ASSERT_EQ(d.size(), 160);
    EXPECT_NEAR(d.sum(), 1.0f, 1e-5f);
    EXPECT_GT(FamilySum(d, EsfHistogram::kA3In, 16), 0.05f);
}

TEST(Esf, AnyGridSizeWorks) {
    // 50 is not a power of two; 16 and 256 are.
    for (int grid : {16, 50, 256}) {
        EsfConfig config;
        config.grid = grid;
        config.samples = 5000;
        const Eigen::VectorXf plate = ComputeEsf(Plate(), config);
        const Eigen::VectorXf hollow = ComputeEsf(HollowBox(5000, 8), config);
        EXPECT_NEAR(hollow.sum(), 1.0f, 1e-5f) << grid;
        // The plate's lattice (pitch 1.3 cm) is closed by the 3 x 3 x 3 dilation up to grid 256.
        EXPECT_GT(HistogramSum(plate, EsfHistogram::kD2In) / FamilySum(plate, EsfHistogram::kD2In),
                  0.99f)
            << grid;
        EXPECT_LT(
            HistogramSum(hollow, EsfHistogram::kD2In) / FamilySum(hollow, EsfHistogram::kD2In),
            0.5f)
            << grid;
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
    // Dirty the workspace with a bigger cloud, more samples and a different grid in between.
    EsfConfig coarse = config;
    coarse.grid = 16;
    coarse.samples = 8000;
    ComputeEsf(SolidBox(), config, &workspace, other);
    ComputeEsf(Plate(), coarse, &workspace, other);
    ComputeEsf(cloud, config, &workspace, second);
    EXPECT_EQ(first, second);
    EXPECT_EQ(first, ComputeEsf(cloud, config));

    // Another seed samples other triplets: different numbers, the same shape.
    config.seed = 99;
    const Eigen::VectorXf reseeded = ComputeEsf(cloud, config);
    EXPECT_NE(first, reseeded);
    EXPECT_LT(L1(first, reseeded), 0.15f);
}

TEST(Esf, StraightLineHasAllAnglesAtZero) {
    // Float rounding leaves most collinear triplets above Heron's threshold, in PCL too: their
    // folded angles are all 0 (0, 0 and pi).
    const Eigen::VectorXf d = ComputeEsf(Line(500));
    EXPECT_NEAR(d.sum(), 1.0f, 1e-5f);
    EXPECT_GT(FamilyBin(d, EsfHistogram::kA3In, 0) / FamilySum(d, EsfHistogram::kA3In), 0.99f);
    EXPECT_GT(HistogramSum(d, EsfHistogram::kD2In) / FamilySum(d, EsfHistogram::kD2In), 0.95f);
}

TEST(Esf, CloudsWithoutAnyTriangleGiveZeros) {
    // Exactly collinear points (Heron gives 0): PCL would never return, ours gives zeros.
    Points collinear(3, 4);
    collinear << 0, 1, 2, 3, 0, 0, 0, 0, 0, 0, 0, 0;
    EXPECT_TRUE(ComputeEsf(collinear).isZero(0.0f));
}

TEST(Esf, DenseFlatPlateIsAllInWithSpreadAreasAndAngles) {
    const Eigen::VectorXf d = ComputeEsf(Plate());
    // Every voxel of the plate is occupied and the voxel lines stay in its layer.
    EXPECT_GT(HistogramSum(d, EsfHistogram::kD2In) / FamilySum(d, EsfHistogram::kD2In), 0.99f);
    EXPECT_GT(HistogramSum(d, EsfHistogram::kD3In) / FamilySum(d, EsfHistogram::kD3In), 0.97f);
    EXPECT_GT(HistogramSum(d, EsfHistogram::kA3In) / FamilySum(d, EsfHistogram::kA3In), 0.97f);
    // A plane has real triangles: little D3 mass near 0, angles spread over [0, pi/2].
    float small_area = 0.0f;
    for (int b = 0; b < 4; ++b) small_area += FamilyBin(d, EsfHistogram::kD3In, b);
    EXPECT_LT(small_area / FamilySum(d, EsfHistogram::kD3In), 0.1f);
    float low_angles = 0.0f;
    for (int b = 0; b < 32; ++b) low_angles += FamilyBin(d, EsfHistogram::kA3In, b);
    const float share = low_angles / FamilySum(d, EsfHistogram::kA3In);
    EXPECT_GT(share, 0.2f);
    EXPECT_LT(share, 0.8f);
}

TEST(Esf, SolidBoxIsInsideAndHollowBoxIsNot) {
    const Eigen::VectorXf solid = ComputeEsf(SolidBox());
    const Eigen::VectorXf hollow = ComputeEsf(HollowBox(20000, 4));
    auto share = [](const Eigen::VectorXf& d, EsfHistogram h, EsfHistogram family) {
        return HistogramSum(d, h) / FamilySum(d, family);
    };
    EXPECT_GT(share(solid, EsfHistogram::kD2In, EsfHistogram::kD2In), 0.99f);
    EXPECT_GT(share(solid, EsfHistogram::kD3In, EsfHistogram::kD3In), 0.99f);
    EXPECT_LT(HistogramSum(solid, EsfHistogram::kD2Ratio), 1e-3f);
    // Lines between different faces of a hollow box cross its empty inside.
    EXPECT_LT(share(hollow, EsfHistogram::kD2In, EsfHistogram::kD2In), 0.3f);
    EXPECT_GT(share(hollow, EsfHistogram::kD2Mixed, EsfHistogram::kD2In), 0.1f);
    EXPECT_GT(share(hollow, EsfHistogram::kD2Out, EsfHistogram::kD2In), 0.1f);
    EXPECT_GT(HistogramSum(hollow, EsfHistogram::kD2Ratio), 0.05f);
    EXPECT_LT(share(hollow, EsfHistogram::kD3In, EsfHistogram::kD3In), 0.1f);
}

TEST(Esf, DifferentShapesAreFarApartComparedWithSamplingNoise) {
    EsfConfig config;
    const Eigen::VectorXf sphere = ComputeEsf(Sphere(), config);
    const Eigen::VectorXf plate = ComputeEsf(Plate(), config);
    const Eigen::VectorXf hollow = ComputeEsf(HollowBox(5000, 5), config);
    config.seed = 7;
    const Eigen::VectorXf hollow_reseeded = ComputeEsf(HollowBox(5000, 5), config);
    const float noise = L1(hollow, hollow_reseeded);
    EXPECT_GT(L1(sphere, plate), 10.0f * noise);
    EXPECT_GT(L1(sphere, hollow), 10.0f * noise);
    EXPECT_GT(L1(plate, hollow), 10.0f * noise);
}

TEST(Esf, ScaleTranslationAndOrderDoNotChangeTheShape) {
    const Points cloud = HollowBox(3000, 6);
    const Eigen::VectorXf reference = ComputeEsf(cloud);
    EsfConfig config;
    config.seed = 5;
    const float noise = L1(reference, ComputeEsf(cloud, config));
    // Scaling and translating keeps the normalised geometry; the same seed samples the same
    // triplets, so only voxels and bins at rounding boundaries can differ.
    const Points moved = (3.0f * cloud).colwise() + Eigen::Vector3f(10.0f, -5.0f, 2.0f);
    EXPECT_LT(L1(reference, ComputeEsf(moved)), 0.2f * noise);
    // Reordering the points samples other triplets: the difference is sampling noise.
    Points reversed = cloud.rowwise().reverse();
    EXPECT_LT(L1(reference, ComputeEsf(reversed)), 2.0f * noise);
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
    EXPECT_NEAR(d.sum(), 1.0f, 1e-5f);
    // Duplicated points: triplets with a repeated point have no area and are redrawn.
    Points duplicated(3, 4);
    duplicated << 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0;
    const Eigen::VectorXf dup = ComputeEsf(duplicated);
    EXPECT_TRUE(dup.allFinite());
    EXPECT_NEAR(dup.sum(), 1.0f, 1e-5f);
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
    EXPECT_NO_THROW(ValidateEsfConfig(EsfConfig{}));
}

}  // namespace
}  // namespace frustum3d
