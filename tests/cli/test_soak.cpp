// A long run (label slow; docs/RELIABILITY.md): `detect` with tracking over 2000 synthetic frames
// (synth --scenes 200 --samples-per-scene 10, no images), in this process through the library so
// that every frame's resident memory (VmRSS) and time can be sampled. After a warm-up of 200
// frames the memory may grow only by what the results themselves take, and the frames must not
// get slower; then the same frames one by one with nothing kept, where the memory must stay
// within 20 MiB (a leak of 12 KiB a frame breaks it). These are resource bounds, not speed
// asserts; the numbers are printed for the record.
//
// Labels beside unit (tests/CMakeLists.txt; gtest patterns, ':' between):
// ctest-label slow: Soak.*

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "frustum3d/datasets/nuscenes.hpp"
#include "frustum3d/io/model_file.hpp"
#include "frustum3d/proposals/proposal_source.hpp"
#include "frustum3d/synth/writer.hpp"
#include "frustum3d/workflows/detect.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

namespace fs = std::filesystem;

/// This process's resident memory [MiB] (/proc/self/status VmRSS).
double ResidentMiB() {
    std::ifstream status("/proc/self/status");
    for (std::string line; std::getline(status, line);) {
        if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
    }
    return 0.0;
}

struct Sample {
    size_t frames = 0;
    double seconds = 0.0;
    double rss_mib = 0.0;
};

/// Mean time per frame [ms] between two samples.
double MsPerFrame(const Sample& from, const Sample& to) {
    return 1e3 * (to.seconds - from.seconds) / double(std::max<size_t>(1, to.frames - from.frames));
}

TEST(Soak, DetectWithTrackingOverTwoThousandFrames) {
    const fs::path dir = testing::ScratchDir("soak");
    const fs::path data = dir / "data";
    synth::SynthOptions synth;
    synth.num_scenes = 200;
    synth.samples_per_scene = 10;
    synth.write_images = false;
    synth.threads = 2;
    const auto synth_start = std::chrono::steady_clock::now();
    synth::WriteSyntheticNuScenes(data.string(), synth);
    const double synth_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - synth_start).count();

    // A model of two scenes (the mean learner: quick), as `train` makes it.
    const fs::path model = dir / "model.json";
    const auto train = testing::RunCli("train --dataset nuscenes --dataroot " + data.string() +
                                       " --version v1.0-synth --scenes synth-0000,synth-0001 "
                                       "--learner mean --out " +
                                       model.string());
    ASSERT_EQ(train.exit_code, 0) << train.output;
    const Detector detector = LoadModel(model.string());

    DatasetOptions options;
    options.version = "v1.0-synth";
    const NuScenesDataset dataset(data.string(), options);
    ASSERT_EQ(dataset.NumFrames(), 2000u);
    const GtProposalSource source;
    const ProposalFunction propose = [&](const Frame& frame) { return source.Propose(frame); };
    DetectRunConfig config;
    config.threads = 1;
    config.track = true;

    std::mutex mutex;
    std::vector<Sample> samples;
    const auto start = std::chrono::steady_clock::now();
    const auto progress = [&](size_t done, size_t) {
        const std::lock_guard<std::mutex> lock(mutex);
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        samples.push_back({done, seconds, ResidentMiB()});
    };
    const double rss_before = ResidentMiB();
    const DetectRunResult run = DetectDataset(dataset, detector, propose, config, progress);
    const double total_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double rss_end = ResidentMiB();
    ASSERT_EQ(run.frames.size(), 2000u);
    ASSERT_GE(samples.size(), 100u) << "progress was hardly reported";
    std::sort(samples.begin(), samples.end(),
              [](const Sample& a, const Sample& b) { return a.frames < b.frames; });
    // The first sample at or after `frames` frames.
    const auto at = [&](size_t frames) {
        for (const Sample& sample : samples) {
            if (sample.frames >= frames) return sample;
        }
        return samples.back();
    };

    // The results kept in memory grow with the frames: a bound of their own size.
    size_t objects = 0;
    for (const FrameDetections& frame : run.frames) objects += frame.objects.size();
    const double results_mib =
        double(objects * sizeof(DetectedObject) + run.frames.size() * sizeof(FrameDetections)) /
        (1 << 20);
    const Sample warm = at(200);
    const Sample last = samples.back();
    const double growth = last.rss_mib - warm.rss_mib;
    std::printf("[ soak ] synth 200 x 10 samples in %.1f s; detect + track 2000 frames in %.1f s\n",
                synth_s, total_s);
    std::printf(
        "[ soak ] RSS before %.1f MiB, frame 200 %.1f MiB, frame 2000 %.1f MiB, after "
        "tracking %.1f MiB; %zu objects (%.1f MiB of results)\n",
        rss_before, warm.rss_mib, last.rss_mib, rss_end, objects, results_mib);
    std::vector<double> windows;
    for (size_t begin = 0; begin < 2000; begin += 200) {
        windows.push_back(MsPerFrame(begin == 0 ? Sample{} : at(begin), at(begin + 200)));
    }
    std::string line = "[ soak ] ms per frame by 200 frames:";
    for (const double ms : windows) line += " " + std::to_string(int(ms + 0.5));
    std::printf("%s\n", line.c_str());

    EXPECT_LT(growth, 20.0 + 2.0 * results_mib) << "resident memory grows after warm-up";
    ASSERT_GE(windows.size(), 10u);
    const double early = (windows[1] + windows[2]) / 2.0, late = (windows[8] + windows[9]) / 2.0;
    EXPECT_LT(late, 2.0 * early + 5.0) << "frames get slower over the run";

    // The same frames again one by one with nothing kept: here the memory must stay flat.
    std::vector<Sample> flat;
    const auto again = std::chrono::steady_clock::now();
    for (size_t f = 0; f < dataset.NumFrames(); ++f) {
        const Frame frame = dataset.LoadFrame(f);
        const FrameDetections detections =
            DetectFrame(frame, f, detector, propose, config.duplicates);
        EXPECT_EQ(detections.frame_index, f);
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - again).count();
        flat.push_back({f + 1, seconds, ResidentMiB()});
    }
    const double flat_growth = flat.back().rss_mib - flat[199].rss_mib;
    std::printf(
        "[ soak ] frame by frame, nothing kept: RSS frame 200 %.1f MiB, frame 2000 %.1f "
        "MiB (%+.1f MiB); %.1f ms per frame (200-400) and %.1f (1800-2000)\n",
        flat[199].rss_mib, flat.back().rss_mib, flat_growth, MsPerFrame(flat[199], flat[399]),
        MsPerFrame(flat[1799], flat[1999]));
    EXPECT_LT(flat_growth, 20.0) << "resident memory grows frame by frame (a leak)";
    fs::remove_all(dir);  // 1.2 GB of point clouds
}

}  // namespace
}  // namespace frustum3d
