// ESF descriptor: PCL 1.13's pcl::ESFEstimation rule for rule. Against PCL's own vectors
// (tests/data/esf/pcl_reference.bin, made by tools/pcl_esf_reference): the same triplets give
// PCL's vector, and with independent seeds real KITTI / PandaSet clusters and synthetic shapes
// agree with PCL at PCL's own seed-to-seed noise. Also layout and unit sum, determinism,
// qualitative shape properties (plate, hollow and solid box), scale and translation invariance,
// degenerate input.
//
// Labels beside unit (tests/CMakeLists.txt; gtest patterns, ':' between):
// ctest-label real-data: EsfPclReference.*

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

#include "frustum3d/core/base/random.hpp"
#include "frustum3d/core/features/esf.hpp"
#include "frustum3d/core/geometry/box3d.hpp"
#include "frustum3d/datasets/dataset.hpp"
#include "testing_support.hpp"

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

double Pearson(const Eigen::VectorXf& a, const Eigen::VectorXf& b) {
    const Eigen::VectorXd x = a.cast<double>().array() - a.cast<double>().mean();
    const Eigen::VectorXd y = b.cast<double>().array() - b.cast<double>().mean();
    return x.dot(y) / std::sqrt(x.squaredNorm() * y.squaredNorm());
}

double Median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const size_t m = v.size() / 2;
    return v.size() % 2 == 1 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

// ---------------------------------------------------------------------------------------------
// The clouds of the PCL reference: synthetic shapes (always) and real car clusters from
// ../shared. SeededRng (not the std:: distributions) so that every standard library makes the
// same shapes; the reference file's checksums verify it.

Eigen::Vector3f Uniform3(SeededRng& rng, const Eigen::Vector3f& size) {
    return {float(rng.Uniform(0.0, size.x())), float(rng.Uniform(0.0, size.y())),
            float(rng.Uniform(0.0, size.z()))};
}

// The six faces of a 4.2 x 1.8 x 1.5 m box, area-weighted, 1 cm noise.
Points BoxSurface() {
    SeededRng rng(11);
    const Eigen::Vector3f size(4.2f, 1.8f, 1.5f);
    const double areas[3] = {1.8 * 1.5, 4.2 * 1.5, 4.2 * 1.8};
    const double total = areas[0] + areas[1] + areas[2];
    Points points(3, 3000);
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
        const double pick = rng.Uniform(0.0, total);
        const int axis = pick < areas[0] ? 0 : (pick < areas[0] + areas[1] ? 1 : 2);
        Eigen::Vector3f p = Uniform3(rng, size);
        p[axis] = rng.Bernoulli(0.5) ? 0.0f : size[axis];
        for (int k = 0; k < 3; ++k) p[k] += float(rng.Normal(0.0, 0.01));
        points.col(i) = p + Eigen::Vector3f(12.0f, -3.0f, -1.0f);
    }
    return points;
}

// A car's rear and side as a LiDAR sees it: two vertical faces meeting at a corner.
Points LShape() {
    SeededRng rng(12);
    const float length = 4.5f;
    const float width = 1.8f;
    const float height = 1.4f;
    Points points(3, 1500);
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
        const double t = rng.Uniform(0.0, length + width);
        const float z = float(rng.Uniform(0.0, height));
        Eigen::Vector3f p = t < width ? Eigen::Vector3f(0.0f, float(t), z)
                                      : Eigen::Vector3f(float(t - width), 0.0f, z);
        for (int k = 0; k < 3; ++k) p[k] += float(rng.Normal(0.0, 0.01));
        points.col(i) = p + Eigen::Vector3f(20.0f, 5.0f, -1.5f);
    }
    return points;
}

// A flat 3 x 2 m rectangle, tilted.
Points Plane() {
    SeededRng rng(13);
    Points points(3, 1500);
    const Eigen::Vector3f u = Eigen::Vector3f(1.0f, 0.2f, 0.1f).normalized();
    const Eigen::Vector3f v = u.cross(Eigen::Vector3f(0.3f, 0.1f, 1.0f)).normalized();
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
        points.col(i) = float(rng.Uniform(0.0, 3.0)) * u + float(rng.Uniform(0.0, 2.0)) * v;
    }
    return points;
}

// The surface of a sphere of radius 1 m.
Points Sphere() {
    SeededRng rng(14);
    Points points(3, 2000);
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
        Eigen::Vector3f p(float(rng.Normal()), float(rng.Normal()), float(rng.Normal()));
        points.col(i) = p.normalized() + Eigen::Vector3f(8.0f, 2.0f, 0.0f);
    }
    return points;
}

struct NamedCloud {
    std::string name;
    Points points;
};

std::vector<NamedCloud> SyntheticShapes() {
    return {{"synthetic/box_surface", BoxSurface()},
            {"synthetic/l_shape", LShape()},
            {"synthetic/plane", Plane()},
            {"synthetic/sphere", Sphere()}};
}

Points PointsInBox(const Points& cloud, const Box3D& box) {
    std::vector<Eigen::Index> inside;
    for (Eigen::Index i = 0; i < cloud.cols(); ++i) {
        if (BoxContains(box, cloud.col(i).cast<double>())) inside.push_back(i);
    }
    Points points(3, Eigen::Index(inside.size()));
    for (size_t k = 0; k < inside.size(); ++k) points.col(Eigen::Index(k)) = cloud.col(inside[k]);
    return points;
}

constexpr int kMinClusterPoints = 50;
constexpr int kMaxClusterPoints = 3000;

// Ground-truth car boxes' LiDAR points: every KITTI Car of the 12 frames, and PandaSet cars on
// 5 frames 1 s apart (each car once: the frames are 10 Hz).
std::vector<NamedCloud> RealClusters() {
    std::vector<NamedCloud> clusters;
    auto keep = [&](const std::string& name, const Frame& frame, const Annotation& annotation) {
        Points points = PointsInBox(frame.points, annotation.box);
        const int n = int(points.cols());
        if (n < kMinClusterPoints || n > kMaxClusterPoints) return false;
        clusters.push_back({name, std::move(points)});
        return true;
    };
    const auto kitti = OpenDataset("kitti", (testing::SharedDir() / "data/kitti").string(), {});
    for (size_t f = 0; f < kitti->NumFrames(); ++f) {
        const Frame frame = kitti->LoadFrame(f, true);
        for (const Annotation& annotation : frame.annotations) {
            if (annotation.category == "Car") keep("kitti/" + annotation.token, frame, annotation);
        }
    }
    DatasetOptions options;
    options.version = "v1.0-pandaset";
    const auto pandaset = OpenDataset(
        "nuscenes", (testing::SharedDir() / "data/nuscenes-pandaset").string(), options);
    std::set<std::string> seen;
    for (size_t f = 0; f < pandaset->NumFrames(); f += 10) {
        const Frame frame = pandaset->LoadFrame(f, true);
        for (const Annotation& annotation : frame.annotations) {
            if (annotation.detection_class != "car" || seen.count(annotation.instance_token)) {
                continue;
            }
            if (keep("pandaset/" + std::to_string(f) + "/" + annotation.instance_token.substr(0, 8),
                     frame, annotation)) {
                seen.insert(annotation.instance_token);
            }
        }
    }
    return clusters;
}

uint64_t Fnv1a(const Points& points) {
    uint64_t hash = 0xcbf29ce484222325ull;
    const auto* bytes = reinterpret_cast<const unsigned char*>(points.data());
    for (size_t i = 0; i < size_t(points.size()) * sizeof(float); ++i) {
        hash = (hash ^ bytes[i]) * 0x100000001b3ull;
    }
    return hash;
}

// ---------------------------------------------------------------------------------------------
// The reference file (little-endian): "F3ESFRF1", u32 clouds, u64 stream seed, u32 glibc seeds
// A and B; per cloud: u16 name length, name, u32 points, u64 FNV-1a of the xyz floats, then
// three vectors (PCL with frustum3d's stream at the stream seed, PCL with glibc rand after
// srand(A), after srand(B)), each a float scale and 640 u16 fractions of it.

struct PclReference {
    std::string name;
    uint32_t points = 0;
    uint64_t checksum = 0;
    Eigen::VectorXf same_stream;
    Eigen::VectorXf glibc_a;
    Eigen::VectorXf glibc_b;
};

struct PclReferenceFile {
    uint64_t stream_seed = 0;
    std::vector<PclReference> clouds;
    const PclReference* Find(const std::string& name) const {
        for (const PclReference& r : clouds) {
            if (r.name == name) return &r;
        }
        return nullptr;
    }
};

std::filesystem::path ReferenceDir() {
    return std::filesystem::path(FRUSTUM3D_TEST_DATA_DIR) / "esf";
}

template <class T>
T ReadRaw(std::istream& in) {
    T value{};
    in.read(reinterpret_cast<char*>(&value), sizeof value);
    if (!in) throw std::runtime_error("truncated ESF reference");
    return value;
}

const PclReferenceFile& Reference() {
    static const PclReferenceFile file = [] {
        PclReferenceFile f;
        const auto path = ReferenceDir() / "pcl_reference.bin";
        std::ifstream in(path, std::ios::binary);
        if (!in) throw std::runtime_error("cannot open " + path.string());
        char magic[8];
        in.read(magic, 8);
        if (!in || std::memcmp(magic, "F3ESFRF1", 8) != 0) {
            throw std::runtime_error("not an ESF reference: " + path.string());
        }
        const auto count = ReadRaw<uint32_t>(in);
        f.stream_seed = ReadRaw<uint64_t>(in);
        ReadRaw<uint32_t>(in);
        ReadRaw<uint32_t>(in);
        auto vector = [&] {
            const auto scale = ReadRaw<float>(in);
            Eigen::VectorXf v(kEsfSize);
            for (int k = 0; k < kEsfSize; ++k)
                v[k] = float(ReadRaw<uint16_t>(in)) / 65535.0f * scale;
            return v;
        };
        for (uint32_t c = 0; c < count; ++c) {
            PclReference r;
            r.name.resize(ReadRaw<uint16_t>(in));
            in.read(r.name.data(), std::streamsize(r.name.size()));
            r.points = ReadRaw<uint32_t>(in);
            r.checksum = ReadRaw<uint64_t>(in);
            r.same_stream = vector();
            r.glibc_a = vector();
            r.glibc_b = vector();
            f.clouds.push_back(std::move(r));
        }
        return f;
    }();
    return file;
}

// PCL's own sample count; the reference seed for ours is another stream than PCL's glibc rand.
EsfConfig PclConfig(uint64_t seed) {
    EsfConfig config;
    config.samples = 20000;
    config.seed = seed;
    return config;
}

// Writes the clouds tools/pcl_esf_reference/generate.sh feeds to PCL ("F3ESFCL1", u32 count; per
// cloud u16 name length, name, u32 points, xyz floats). Runs only when asked to.
TEST(EsfPclReference, DumpCloudsForTheGenerator) {
    const char* out = std::getenv("FRUSTUM3D_ESF_DUMP");
    if (out == nullptr || *out == '\0') GTEST_SKIP() << "set FRUSTUM3D_ESF_DUMP=FILE to dump";
    FRUSTUM3D_REQUIRE_SHARED("data/kitti");
    FRUSTUM3D_REQUIRE_SHARED("data/nuscenes-pandaset");
    std::vector<NamedCloud> clouds = SyntheticShapes();
    for (NamedCloud& c : RealClusters()) clouds.push_back(std::move(c));
    std::ofstream file(out, std::ios::binary);
    file.write("F3ESFCL1", 8);
    const auto count = uint32_t(clouds.size());
    file.write(reinterpret_cast<const char*>(&count), 4);
    for (const NamedCloud& c : clouds) {
        const auto length = uint16_t(c.name.size());
        const auto n = uint32_t(c.points.cols());
        file.write(reinterpret_cast<const char*>(&length), 2);
        file.write(c.name.data(), length);
        file.write(reinterpret_cast<const char*>(&n), 4);
        file.write(reinterpret_cast<const char*>(c.points.data()),
                   std::streamsize(size_t(c.points.size()) * sizeof(float)));
    }
    ASSERT_TRUE(file.good());
    std::printf("%zu clouds written to %s\n", clouds.size(), out);
}

// With the triplets PCL draws (its rand() fed frustum3d's stream), every rule gives PCL's
// vector: what remains is float rounding of the centroid and of bin edges.
// Returns L1(ours, PCL) over PCL's seed-to-seed L1.
double ExpectPclVectorForTheSameTriplets(const NamedCloud& cloud, const PclReference& r,
                                         uint64_t seed) {
    EXPECT_EQ(r.points, uint32_t(cloud.points.cols())) << cloud.name;
    EXPECT_EQ(r.checksum, Fnv1a(cloud.points)) << cloud.name << ": other points than PCL's";
    const Eigen::VectorXf ours = ComputeEsf(cloud.points, PclConfig(seed));
    const float noise = L1(r.glibc_a, r.glibc_b);
    EXPECT_LT(L1(ours, r.same_stream), 0.02f * noise + 1e-3f) << cloud.name;
    EXPECT_GT(Pearson(ours, r.same_stream), 0.99999) << cloud.name;
    return L1(ours, r.same_stream) / noise;
}

TEST(EsfPclReference, SameTripletsGivePclsVectorOnSyntheticShapes) {
    const PclReferenceFile& reference = Reference();
    for (const NamedCloud& cloud : SyntheticShapes()) {
        const PclReference* r = reference.Find(cloud.name);
        ASSERT_NE(r, nullptr) << cloud.name;
        ExpectPclVectorForTheSameTriplets(cloud, *r, reference.stream_seed);
    }
}

TEST(EsfPclReference, SameTripletsGivePclsVectorOnRealClusters) {
    FRUSTUM3D_REQUIRE_SHARED("data/kitti");
    FRUSTUM3D_REQUIRE_SHARED("data/nuscenes-pandaset");
    const PclReferenceFile& reference = Reference();
    double worst = 0.0;
    for (const NamedCloud& cloud : RealClusters()) {
        const PclReference* r = reference.Find(cloud.name);
        ASSERT_NE(r, nullptr) << cloud.name << " has no PCL reference";
        worst =
            std::max(worst, ExpectPclVectorForTheSameTriplets(cloud, *r, reference.stream_seed));
    }
    std::printf("same triplets: L1 from PCL at most %.2g of PCL's seed-to-seed L1\n", worst);
}

// Independent sampling: ours (seed 7) against PCL (glibc rand, srand(A)), next to PCL against
// itself (srand(A) vs srand(B)).
struct Agreement {
    double correlation = 0.0;      ///< ours vs PCL
    double pcl_correlation = 0.0;  ///< PCL vs PCL
    double block_l1[kEsfHistograms] = {};
    double pcl_block_l1[kEsfHistograms] = {};
};

Agreement Compare(const Points& points, const PclReference& r) {
    const Eigen::VectorXf ours = ComputeEsf(points, PclConfig(7));
    Agreement a;
    a.correlation = Pearson(ours, r.glibc_a);
    a.pcl_correlation = Pearson(r.glibc_b, r.glibc_a);
    for (int h = 0; h < kEsfHistograms; ++h) {
        a.block_l1[h] = L1(ours.segment(h * kBins, kBins), r.glibc_a.segment(h * kBins, kBins));
        a.pcl_block_l1[h] =
            L1(r.glibc_b.segment(h * kBins, kBins), r.glibc_a.segment(h * kBins, kBins));
    }
    return a;
}

constexpr const char* kBlockNames[kEsfHistograms] = {
    "A3 in", "A3 out", "A3 mix", "D3 in", "D3 out", "D3 mix", "D2 in", "D2 out", "D2 mix", "ratio"};

TEST(EsfPclReference, RealClustersAgreeWithPclAtItsOwnNoise) {
    FRUSTUM3D_REQUIRE_SHARED("data/kitti");
    FRUSTUM3D_REQUIRE_SHARED("data/nuscenes-pandaset");
    const PclReferenceFile& reference = Reference();
    const std::vector<NamedCloud> clusters = RealClusters();
    ASSERT_GE(clusters.size(), 50u);
    std::vector<double> ours;
    std::vector<double> pcl;
    std::vector<double> block[kEsfHistograms];
    std::vector<double> pcl_block[kEsfHistograms];
    for (const NamedCloud& cloud : clusters) {
        const PclReference* r = reference.Find(cloud.name);
        ASSERT_NE(r, nullptr) << cloud.name << " has no PCL reference";
        ASSERT_EQ(r->checksum, Fnv1a(cloud.points)) << cloud.name << ": other points than PCL's";
        const Agreement a = Compare(cloud.points, *r);
        ours.push_back(a.correlation);
        pcl.push_back(a.pcl_correlation);
        for (int h = 0; h < kEsfHistograms; ++h) {
            block[h].push_back(a.block_l1[h]);
            pcl_block[h].push_back(a.pcl_block_l1[h]);
        }
    }
    const double median = Median(ours);
    std::printf(
        "%zu real clusters: correlation with PCL median %.4f min %.4f; PCL vs PCL "
        "median %.4f min %.4f\n",
        ours.size(), median, *std::min_element(ours.begin(), ours.end()), Median(pcl),
        *std::min_element(pcl.begin(), pcl.end()));
    EXPECT_GE(median, 0.95);
    EXPECT_GE(median, Median(pcl) - 0.005);
    for (int h = 0; h < kEsfHistograms; ++h) {
        const double ours_l1 = Median(block[h]);
        const double pcl_l1 = Median(pcl_block[h]);
        std::printf("  %-7s median L1 vs PCL %.5f, PCL vs PCL %.5f\n", kBlockNames[h], ours_l1,
                    pcl_l1);
        // Independent seeds on both sides: the same distribution gives the same L1, up to the
        // spread of the median over ~60 clusters.
        EXPECT_LE(ours_l1, 1.25 * pcl_l1 + 1e-4) << kBlockNames[h];
    }
}

TEST(EsfPclReference, SyntheticShapesAgreeWithPclAtItsOwnNoise) {
    const PclReferenceFile& reference = Reference();
    for (const NamedCloud& cloud : SyntheticShapes()) {
        const PclReference* r = reference.Find(cloud.name);
        ASSERT_NE(r, nullptr) << cloud.name;
        ASSERT_EQ(r->checksum, Fnv1a(cloud.points)) << cloud.name;
        const Agreement a = Compare(cloud.points, *r);
        double l1 = 0.0;
        double pcl_l1 = 0.0;
        for (int h = 0; h < kEsfHistograms; ++h) {
            l1 += a.block_l1[h];
            pcl_l1 += a.pcl_block_l1[h];
        }
        std::printf(
            "%-22s correlation with PCL %.4f (PCL vs PCL %.4f), L1 %.4f (PCL vs PCL "
            "%.4f)\n",
            cloud.name.c_str(), a.correlation, a.pcl_correlation, l1, pcl_l1);
        EXPECT_GE(a.correlation, a.pcl_correlation - 0.003) << cloud.name;
        // One pair of seeds per shape: allow the spread of a single L1 draw.
        EXPECT_LE(l1, 1.3 * pcl_l1) << cloud.name;
    }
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
