// Simulator throughput on one core: samples per second of a whole dataset write (scene
// generation, LiDAR ray casting, six 1600x900 images rendered and PNG-encoded, files written),
// with the share of each stage. Plain main: one timed run is the measurement.
//
//   bench_synth [scenes] [samples_per_scene] [out_dir]

#include <time.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "frustum3d/synth/writer.hpp"

namespace {

double CpuSeconds() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

}  // namespace

int main(int argc, char** argv) {
    frustum3d::synth::SynthOptions options;
    options.num_scenes = argc > 1 ? std::atoi(argv[1]) : 2;
    options.samples_per_scene = argc > 2 ? std::atoi(argv[2]) : 20;
    options.seed = 7;
    options.threads = 1;
    const std::filesystem::path out =
        argc > 3 ? std::filesystem::path(argv[3])
                 : std::filesystem::temp_directory_path() / "frustum3d_bench_synth";
    std::filesystem::remove_all(out);
    const double cpu0 = CpuSeconds();
    const auto wall0 = std::chrono::steady_clock::now();
    const auto s = frustum3d::synth::WriteSyntheticNuScenes(out.string(), options);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    const double cpu = CpuSeconds() - cpu0;
    const double stages = s.scene_s + s.lidar_s + s.render_s + s.encode_s + s.write_s;
    std::printf("bench_synth: %d scenes x %d samples, one thread\n", s.scenes,
                options.samples_per_scene);
    std::printf("  %.1f samples/s by CPU time (%.3f s), %.1f samples/s by wall time (%.3f s)\n",
                s.samples / cpu, cpu, s.samples / wall, wall);
    std::printf("  per sample: %.0f points, %.2f MB of files\n", double(s.points) / s.samples,
                double(s.bytes) / 1e6 / s.samples);
    auto share = [&](const char* name, double seconds) {
        std::printf("  %-22s %7.2f ms/sample  %5.1f %%\n", name, 1e3 * seconds / s.samples,
                    100.0 * seconds / stages);
    };
    share("scene generation", s.scene_s);
    share("lidar ray casting", s.lidar_s);
    share("rendering (6 cameras)", s.render_s);
    share("png encoding", s.encode_s);
    share("file writing + tables", s.write_s);
    std::filesystem::remove_all(out);
    return 0;
}
