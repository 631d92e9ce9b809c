// Step 5a's cost: a box's velocity from past scans, per object, on a real PandaSet frame (five
// earlier keyframes at 10 Hz, 106 000 points each) and on a synthetic nuScenes-schema frame (four
// 20 Hz sweeps and the keyframe 0.5 s before); and the per-frame part, the past clouds' move into
// the LiDAR frame and their indexing.

#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>
#include <string>

#include "frustum3d/core/tracking/scan_motion.hpp"
#include "frustum3d/datasets/nuscenes.hpp"
#include "frustum3d/synth/writer.hpp"
#include "frustum3d/workflows/detect.hpp"

namespace frustum3d {
namespace {

namespace fs = std::filesystem;

/// A frame with its past scans: PandaSet's 21st keyframe, or a synthetic one written to a
/// temporary folder. Empty (no points) when PandaSet is absent.
Frame LoadFrameWithPast(bool synthetic) {
    DatasetOptions options;
    options.past_scans.max_scans = 5;
    if (synthetic) {
        const fs::path root = fs::temp_directory_path() / "frustum3d_bench_scan_motion";
        synth::SynthOptions synth;
        synth.num_scenes = 1;
        synth.samples_per_scene = 3;
        synth.sweeps_per_sample = 4;
        synth.write_images = false;
        synth::WriteSyntheticNuScenes(root.string(), synth);
        options.version = synth.version;
        return NuScenesDataset(root.string(), options).LoadFrame(2);
    }
    const fs::path root = fs::path(FRUSTUM3D_SHARED_DIR) / "data/nuscenes-pandaset";
    if (!fs::exists(root)) return {};
    options.version = "v1.0-pandaset";
    return NuScenesDataset(root.string(), options).LoadFrame(20);
}

const Frame& CachedFrame(bool synthetic) {
    static const Frame pandaset = LoadFrameWithPast(false), synth = LoadFrameWithPast(true);
    return synthetic ? synth : pandaset;
}

// Per object: every annotated car of the frame with at least 10 points, in turn; `exhaustive`:
// the wide search without its branch and bound (the same velocities).
void BM_ScanMotionPerCar(benchmark::State& state, bool synthetic, bool exhaustive = false) {
    const Frame& frame = CachedFrame(synthetic);
    if (frame.points.cols() == 0) {
        state.SkipWithError("../shared PandaSet absent");
        return;
    }
    const IndexedCloud current(frame.points);
    const std::vector<IndexedCloud> past = PastClouds(frame);
    std::vector<Box3D> cars;
    for (const Annotation& a : frame.annotations) {
        if (a.detection_class == "car" && a.num_lidar_pts >= 10) cars.push_back(a.box);
    }
    ScanMotionConfig config;
    config.exhaustive_wide_search = exhaustive;
    size_t next = 0;
    int known = 0, runs = 0;
    for (auto _ : state) {
        const ScanMotion m = EstimateScanMotion(current, cars[next], past, 30.0, config);
        benchmark::DoNotOptimize(m.velocity.data());
        known += m.known;
        ++runs;
        next = (next + 1) % cars.size();
    }
    state.counters["cars"] = double(cars.size());
    state.counters["past_scans"] = double(past.size());
    state.counters["known_share"] = runs > 0 ? double(known) / runs : 0.0;
}
BENCHMARK_CAPTURE(BM_ScanMotionPerCar, pandaset, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ScanMotionPerCar, synthetic, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ScanMotionPerCar, pandaset_exhaustive, false, true)
    ->Unit(benchmark::kMillisecond);

// Per frame: the past scans moved into the LiDAR frame and indexed (whole: detect keeps only the
// boxes' height band), and the frame indexed.
void BM_PastCloudsPerFrame(benchmark::State& state, bool synthetic) {
    const Frame& frame = CachedFrame(synthetic);
    if (frame.points.cols() == 0) {
        state.SkipWithError("../shared PandaSet absent");
        return;
    }
    for (auto _ : state) {
        const IndexedCloud current(frame.points);
        const std::vector<IndexedCloud> past = PastClouds(frame);
        benchmark::DoNotOptimize(past.data());
        benchmark::DoNotOptimize(current.points().data());
    }
    state.counters["points_per_scan"] = double(frame.points.cols());
}
BENCHMARK_CAPTURE(BM_PastCloudsPerFrame, pandaset, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PastCloudsPerFrame, synthetic, true)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace frustum3d

BENCHMARK_MAIN();
