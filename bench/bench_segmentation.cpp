// Segmentation stages: DBSCAN (grid vs kd-tree) on frustum-like clouds of 500-20000 points, the
// ground fit on a 100k-point frame, ground removal and cluster choice on a frustum. Real KITTI
// scans from ../shared are used as well when present.

#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <random>
#include <vector>

#include "frustum3d/core/segmentation/cluster_choice.hpp"
#include "frustum3d/core/segmentation/cluster_split.hpp"
#include "frustum3d/core/segmentation/dbscan.hpp"
#include "frustum3d/core/segmentation/ground.hpp"

namespace frustum3d {
namespace {

using Algorithm = DbscanConfig::Algorithm;

// A frustum after ground removal: the visible faces of a car at 12 m (60 % of the points), a car
// behind it at 24 m, a pedestrian, a building facade at 38 m and sparse clutter.
Points FrustumCloud(int n, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> unit(0.f, 1.f);
    struct Part {
        Eigen::Vector3f lo, size;
        float share;
    };
    const Part parts[] = {{{12.f, -0.9f, -1.65f}, {4.5f, 1.8f, 1.5f}, 0.6f},
                          {{24.f, 1.2f, -1.65f}, {4.2f, 1.7f, 1.4f}, 0.15f},
                          {{17.f, -2.5f, -1.65f}, {0.5f, 0.6f, 1.7f}, 0.05f},
                          {{38.f, -8.f, -1.65f}, {0.3f, 16.f, 6.f}, 0.15f}};
    Points p(3, n);
    int i = 0;
    for (const Part& part : parts) {
        const int count = int(part.share * float(n));
        for (int k = 0; k < count; ++k, ++i) {
            Eigen::Vector3f q(unit(rng), unit(rng), unit(rng));
            const int face = int(unit(rng) * 3.f) % 3;
            if (face == 0) q.x() = 0.f;
            if (face == 1) q.y() = 0.f;
            if (face == 2) q.z() = 1.f;
            p.col(i) = part.lo + q.cwiseProduct(part.size);
        }
    }
    for (; i < n; ++i) {
        p.col(i) = Eigen::Vector3f(6.f + 34.f * unit(rng), -8.f + 16.f * unit(rng),
                                   -1.6f + 4.f * unit(rng));
    }
    return p;
}

// A 100k-point frame: a slightly tilted road (denser near the sensor), facades, and objects.
Points FrameCloud(int n, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> unit(0.f, 1.f);
    std::normal_distribution<float> noise(0.f, 0.02f);
    Points p(3, n);
    for (int i = 0; i < n; ++i) {
        const float kind = unit(rng);
        if (kind < 0.6f) {
            const float r = 3.f + 67.f * unit(rng) * unit(rng), a = 6.2832f * unit(rng);
            const float x = r * std::cos(a), y = r * std::sin(a);
            p.col(i) = Eigen::Vector3f(x, y, -1.73f + 0.01f * x + 0.005f * y + noise(rng));
        } else if (kind < 0.85f) {
            p.col(i) = Eigen::Vector3f(-60.f + 120.f * unit(rng), unit(rng) < 0.5f ? -12.f : 12.f,
                                       -1.7f + 8.f * unit(rng));
        } else {
            p.col(i) = Eigen::Vector3f(-40.f + 80.f * unit(rng), -10.f + 20.f * unit(rng),
                                       -1.5f + 1.5f * unit(rng));
        }
    }
    return p;
}

std::vector<int> Iota(Eigen::Index n) {
    std::vector<int> v(n);
    std::iota(v.begin(), v.end(), 0);
    return v;
}

// A KITTI velodyne scan from ../shared, or an empty cloud when it is absent.
Points KittiScan(const char* id) {
    const std::filesystem::path path = std::filesystem::path(FRUSTUM3D_SHARED_DIR) /
                                       "data/kitti/training/velodyne" / (std::string(id) + ".bin");
    if (!std::filesystem::exists(path)) return Points(3, 0);
    std::ifstream in(path, std::ios::binary);
    std::vector<float> raw(std::filesystem::file_size(path) / sizeof(float));
    in.read(reinterpret_cast<char*>(raw.data()), std::streamsize(raw.size() * sizeof(float)));
    Points p(3, Eigen::Index(raw.size() / 4));
    for (Eigen::Index i = 0; i < p.cols(); ++i) {
        p.col(i) = Eigen::Vector3f(raw[4 * i], raw[4 * i + 1], raw[4 * i + 2]);
    }
    return p;
}

void BM_Dbscan(benchmark::State& state, Algorithm algorithm) {
    const Points cloud = FrustumCloud(int(state.range(0)), 1);
    const std::vector<int> indices = Iota(cloud.cols());
    DbscanConfig config;
    config.algorithm = algorithm;
    DbscanWorkspace workspace;
    std::vector<int> labels;
    int clusters = 0;
    for (auto _ : state) {
        clusters = Dbscan(cloud, indices, config, &labels, &workspace);
        benchmark::DoNotOptimize(labels.data());
    }
    state.counters["clusters"] = clusters;
}
BENCHMARK_CAPTURE(BM_Dbscan, grid, Algorithm::kGrid)
    ->Arg(500)
    ->Arg(2000)
    ->Arg(10000)
    ->Arg(20000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Dbscan, kdtree, Algorithm::kKdTree)
    ->Arg(500)
    ->Arg(2000)
    ->Arg(10000)
    ->Arg(20000)
    ->Unit(benchmark::kMillisecond);

// Adversarial for the grid: two dense walls 1.8 m apart (just beyond eps), 10000 points.
void BM_DbscanParallelWalls(benchmark::State& state) {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<float> unit(0.f, 1.f);
    Points cloud(3, 10000);
    for (Eigen::Index i = 0; i < cloud.cols(); ++i) {
        cloud.col(i) = Eigen::Vector3f(i % 2 ? 10.f : 11.8f, 16.f * unit(rng), 4.f * unit(rng));
    }
    const std::vector<int> indices = Iota(cloud.cols());
    DbscanWorkspace workspace;
    std::vector<int> labels;
    for (auto _ : state) {
        Dbscan(cloud, indices, DbscanConfig{}, &labels, &workspace);
        benchmark::DoNotOptimize(labels.data());
    }
}
BENCHMARK(BM_DbscanParallelWalls)->Unit(benchmark::kMillisecond);

// The non-ground points of `scan` in an azimuth wedge ahead of half-width `half_width` [rad].
std::vector<int> NonGroundWedge(const Points& scan, double half_width) {
    const GroundPlane plane = FitGroundPlane(scan, GroundConfig{});  // once, outside the timing
    std::vector<int> wedge, kept;
    for (Eigen::Index i = 0; i < scan.cols(); ++i) {
        const Eigen::Vector3f p = scan.col(i);
        if (p.x() > 2.f && std::abs(std::atan2(p.y(), p.x())) < half_width) wedge.push_back(int(i));
    }
    RemoveGround(scan, wedge, plane, GroundConfig{}, &kept);
    return kept;
}

// Real frustum-like crops of KITTI 000001: non-ground points in an azimuth wedge ahead, its
// width (arg, milliradians) setting the size.
void BM_DbscanKittiWedge(benchmark::State& state, Algorithm algorithm) {
    static const Points scan = KittiScan("000001");
    if (scan.cols() == 0) {
        state.SkipWithError("../shared KITTI scan absent");
        return;
    }
    const std::vector<int> kept = NonGroundWedge(scan, double(state.range(0)) * 1e-3);
    DbscanConfig config;
    config.algorithm = algorithm;
    DbscanWorkspace workspace;
    std::vector<int> labels;
    int clusters = 0;
    for (auto _ : state) {
        clusters = Dbscan(scan, kept, config, &labels, &workspace);
        benchmark::DoNotOptimize(labels.data());
    }
    state.counters["points"] = double(kept.size());
    state.counters["clusters"] = clusters;
}
BENCHMARK_CAPTURE(BM_DbscanKittiWedge, grid, Algorithm::kGrid)
    ->Arg(50)
    ->Arg(150)
    ->Arg(400)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_DbscanKittiWedge, kdtree, Algorithm::kKdTree)
    ->Arg(50)
    ->Arg(150)
    ->Arg(400)
    ->Unit(benchmark::kMillisecond);

// The cluster split after DBSCAN on the same KITTI wedges (car-sized objects): the clusters'
// extents and the second pass over the oversized ones, DBSCAN's labels restored before each run.
void BM_ClusterSplitKittiWedge(benchmark::State& state) {
    static const Points scan = KittiScan("000001");
    if (scan.cols() == 0) {
        state.SkipWithError("../shared KITTI scan absent");
        return;
    }
    const std::vector<int> kept = NonGroundWedge(scan, double(state.range(0)) * 1e-3);
    std::vector<int> first, labels;
    const DbscanConfig config;
    const int clusters = Dbscan(scan, kept, config, &first);
    ClusterSplitWorkspace workspace;
    int split = 0;
    for (auto _ : state) {
        labels = first;
        split = SplitOversizedClusters(scan, kept, config, ClusterSplitConfig{}, 4.5, 1.9, clusters,
                                       &labels, &workspace);
        benchmark::DoNotOptimize(labels.data());
    }
    state.counters["points"] = double(kept.size());
    state.counters["clusters"] = clusters;
    state.counters["after_split"] = split;
}
BENCHMARK(BM_ClusterSplitKittiWedge)->Arg(50)->Arg(150)->Arg(400)->Unit(benchmark::kMillisecond);

void BM_FitGroundSynthetic100k(benchmark::State& state) {
    const Points frame = FrameCloud(100000, 2);
    GroundPlane plane;
    for (auto _ : state) {
        plane = FitGroundPlane(frame, GroundConfig{});
        benchmark::DoNotOptimize(plane);  // the whole struct: "+m"
    }
    state.counters["inliers"] = plane.inliers;
    state.counters["offset_m"] = plane.offset;
}
BENCHMARK(BM_FitGroundSynthetic100k)->Unit(benchmark::kMillisecond);

void BM_FitGroundKitti(benchmark::State& state) {
    static const Points scan = KittiScan("000000");
    if (scan.cols() == 0) {
        state.SkipWithError("../shared KITTI scan absent");
        return;
    }
    GroundPlane plane;
    for (auto _ : state) {
        plane = FitGroundPlane(scan, GroundConfig{});
        benchmark::DoNotOptimize(plane);  // the whole struct: "+m"
    }
    state.counters["points"] = double(scan.cols());
    state.counters["offset_m"] = plane.offset;
}
BENCHMARK(BM_FitGroundKitti)->Unit(benchmark::kMillisecond);

void BM_RemoveGround10k(benchmark::State& state) {
    const Points frame = FrameCloud(100000, 3);
    const GroundConfig config;
    const GroundPlane plane = FitGroundPlane(frame, config);
    const std::vector<int> indices = Iota(10000);
    std::vector<int> kept;
    for (auto _ : state) {
        RemoveGround(frame, indices, plane, config, &kept);
        benchmark::DoNotOptimize(kept.data());
    }
}
BENCHMARK(BM_RemoveGround10k)->Unit(benchmark::kMicrosecond);

void BM_ChooseCluster10k(benchmark::State& state) {
    const Points cloud = FrustumCloud(10000, 4);
    const std::vector<int> indices = Iota(cloud.cols());
    std::vector<int> labels;
    Dbscan(cloud, indices, DbscanConfig{}, &labels);
    ClusterChoiceConfig config;
    config.rule = ClusterChoiceConfig::Rule::kNearestToAxis;
    std::vector<int> chosen;
    for (auto _ : state) {
        const ClusterChoice c =
            ChooseCluster(cloud, indices, labels, FrustumAxis{}, config, &chosen);
        benchmark::DoNotOptimize(c.label);
    }
}
BENCHMARK(BM_ChooseCluster10k)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace frustum3d

BENCHMARK_MAIN();
