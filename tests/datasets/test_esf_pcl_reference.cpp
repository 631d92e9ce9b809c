// The ESF descriptor against PCL 1.13's own vectors (tests/data/esf/pcl_reference.bin, made by
// tools/pcl_esf_reference): the same triplets give PCL's vector, and with independent seeds real
// KITTI / PandaSet car clusters (read through the datasets' loaders, hence this folder) and
// synthetic shapes agree with PCL at PCL's own seed-to-seed noise. The descriptor's other
// properties: tests/core/features/test_esf.cpp.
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
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "esf_support.hpp"
#include "frustum3d/core/base/random.hpp"
#include "frustum3d/core/features/esf.hpp"
#include "frustum3d/core/geometry/box3d.hpp"
#include "frustum3d/datasets/dataset.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

using testing::kBins;
using testing::L1;
using testing::Median;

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

struct NamedCloud {
    std::string name;
    Points points;
};

std::vector<NamedCloud> SyntheticShapes() {
    return {{"synthetic/box_surface", BoxSurface()},
            {"synthetic/l_shape", LShape()},
            {"synthetic/plane", Plane()},
            {"synthetic/sphere", testing::Sphere()}};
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
    EXPECT_GT(testing::Pearson(ours, r.same_stream), 0.99999) << cloud.name;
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
    a.correlation = testing::Pearson(ours, r.glibc_a);
    a.pcl_correlation = testing::Pearson(r.glibc_b, r.glibc_a);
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

}  // namespace
}  // namespace frustum3d
