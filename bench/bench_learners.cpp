// The learners' cost curve: training time, peak memory and inference per object of the SVR and
// the boosted trees against the number of training objects, on synthetic scenes.
//
//   build/bench/bench_learners [--sizes 1000,10000,100000] [--svr-max N] [--json FILE]
//                              [--png FILE] [--dataroot DIR]
//
// The scenes come from the simulator (`frustum3d synth --no-images`; written to a temporary folder
// unless --dataroot names one with version v1.0-synth), observed once with the default detector
// (steps 1-3, two threads). Each fit then runs in its own child process on the first n objects
// (one thread per target, two targets at a time), so that its peak resident memory (ru_maxrss)
// is its own; it includes the observing process's pages (printed first). --png draws the log-log
// plot of training time against n (docs/cost_curve.png). The SVR grows as about
// n^2.5: sizes above --svr-max (default 10000) are skipped for it, and said so.

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench_support.hpp"
#include "frustum3d/core/base/timer.hpp"
#include "frustum3d/datasets/dataset.hpp"
#include "frustum3d/io/files.hpp"
#include "frustum3d/synth/writer.hpp"
#include "frustum3d/viz/plots.hpp"
#include "frustum3d/workflows/workflows.hpp"

namespace frustum3d {
namespace {

struct Point {
    std::string learner;
    size_t n = 0;
    double train_s = -1.0;    // -1: skipped
    double peak_mib = 0.0;    // of the fit's process
    double predict_ms = 0.0;  // per object: feature transform + the learners
};

// Fit on the first n samples and time prediction on the next (up to) 2000; in a child process,
// which writes "seconds predict_ms" to `pipe_fd`.
void FitInChild(const std::vector<TrainingSample>& samples, size_t n, const std::string& learner,
                int pipe_fd) {
    DetectorConfig config;
    config.regression.learner.kind = learner;
    config.regression.threads = 2;
    Detector detector(config);
    const std::vector<TrainingSample> train(samples.begin(), samples.begin() + long(n));
    const Stopwatch watch;
    detector.Fit(train);
    const double seconds = watch.Seconds();
    const ClassModel& model = detector.models().front();
    Eigen::VectorXd features(model.features().OutputSize()), targets;
    double predict_ms = 0.0;
    int predicted = 0;
    for (size_t i = n; i < samples.size() && predicted < 2000; ++i) {
        const TrainingSample& s = samples[i];
        if (s.empty || s.raw_features.rows() == 0) continue;
        const Stopwatch one;
        model.features().Transform(s.raw_features.row(0).transpose(), features);
        model.regressor().Predict(features, s.T_object_lidar * s.anchors[0], &targets);
        predict_ms += one.Milliseconds();
        ++predicted;
    }
    const std::string line = std::to_string(seconds) + " " +
                             std::to_string(predicted ? predict_ms / predicted : 0.0) + "\n";
    if (write(pipe_fd, line.data(), line.size()) < 0) _exit(2);
}

Point Measure(const std::vector<TrainingSample>& samples, size_t n, const std::string& learner) {
    Point point{learner, n};
    int fds[2];
    if (pipe(fds) != 0) return point;
    const pid_t child = fork();
    if (child == 0) {
        close(fds[0]);
        FitInChild(samples, n, learner, fds[1]);
        _exit(0);
    }
    close(fds[1]);
    char buffer[128] = {};
    const ssize_t got = read(fds[0], buffer, sizeof buffer - 1);
    close(fds[0]);
    int status = 0;
    rusage usage{};
    wait4(child, &status, 0, &usage);
    if (got > 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0) {
        std::sscanf(buffer, "%lf %lf", &point.train_s, &point.predict_ms);
        point.peak_mib = double(usage.ru_maxrss) / 1024.0;
    }
    return point;
}

// Training time against objects, both on log10 axes, one curve per learner.
void WritePlot(const std::vector<Point>& points, const std::string& path) {
    std::vector<Curve> curves;
    for (const char* learner : {"svr", "gbdt"}) {
        Curve curve{learner, {}, {}};
        for (const Point& p : points) {
            if (p.learner != learner || p.train_s <= 0.0) continue;
            curve.x.push_back(std::log10(double(p.n)));
            curve.y.push_back(std::log10(p.train_s));
        }
        if (!curve.x.empty()) curves.push_back(curve);
    }
    PlotConfig config;
    config.title = "training time against training objects (2 cores)";
    config.x_label = "log10 objects";
    config.y_label = "log10 seconds";
    if (!cv::imwrite(path, PlotCurves(curves, config))) {
        throw std::runtime_error("cannot write " + path);
    }
    std::printf("wrote %s\n", path.c_str());
}

std::vector<size_t> ParseSizes(const std::string& text) {
    std::vector<size_t> sizes;
    size_t start = 0;
    while (start < text.size()) {
        const size_t comma = std::min(text.find(',', start), text.size());
        sizes.push_back(std::stoul(text.substr(start, comma - start)));
        start = comma + 1;
    }
    return sizes;
}

const char* const kUsage =
    "usage: bench_learners [--sizes 1000,10000,100000] [--svr-max N] [--json FILE] [--png FILE]\n"
    "                      [--dataroot DIR]\n"
    "Training time, peak memory and prediction time of each learner against the number of\n"
    "training objects, on simulated scenes (or the v1.0-synth dataset in --dataroot).\n";

int Run(int argc, char** argv) {
    std::vector<size_t> sizes = {1000, 10000, 100000};
    size_t svr_max = 10000;
    std::string json_path, png_path, dataroot;
    for (int i = 1; i < argc; i += 2) {
        const std::string flag = argv[i];
        if (flag == "--help" || flag == "-h") {
            std::printf("%s", kUsage);
            return 0;
        }
        if (i + 1 >= argc) throw std::invalid_argument(flag + " needs a value (see --help)");
        const std::string value = argv[i + 1];
        if (flag == "--sizes") {
            sizes = ParseSizes(value);
        } else if (flag == "--svr-max") {
            svr_max = std::stoul(value);
        } else if (flag == "--json") {
            json_path = value;
        } else if (flag == "--png") {
            png_path = value;
        } else if (flag == "--dataroot") {
            dataroot = value;
        } else {
            throw std::invalid_argument("unknown option " + flag + " (see --help)");
        }
    }
    if (sizes.empty()) throw std::invalid_argument("--sizes names no size");
    const size_t largest = *std::max_element(sizes.begin(), sizes.end());
    if (dataroot.empty()) {
        // About 28 cars with LiDAR points per sample; 20 % to spare for the prediction rows.
        synth::SynthOptions options;
        options.seed = 7;
        options.samples_per_scene = 30;
        options.num_scenes = int(std::max<size_t>(2, largest * 12 / 10 / (28 * 30) + 1));
        options.write_images = false;
        options.threads = 2;
        dataroot = (std::filesystem::temp_directory_path() / "frustum3d_bench_learners").string();
        std::filesystem::remove_all(dataroot);
        const Stopwatch watch;
        const synth::SynthSummary summary = synth::WriteSyntheticNuScenes(dataroot, options);
        std::printf("synthetic scenes: %d samples, %d annotations in %.1f s (%s)\n",
                    summary.samples, summary.annotations, watch.Seconds(), dataroot.c_str());
    }
    DatasetOptions dataset_options;
    dataset_options.version = "v1.0-synth";
    dataset_options.filter.classes = {"car"};
    const auto dataset = OpenDataset("nuscenes", dataroot, dataset_options);
    const Detector observer{DetectorConfig{}};
    CollectOptions collect;
    collect.samples_only = true;
    const Stopwatch watch;
    CollectResult collected = CollectObjects(*dataset, observer, GtProposalConfig{},
                                             InstanceFilter{}, 2, {}, {}, collect);
    std::vector<TrainingSample> samples;
    for (ObjectRecord& o : collected.objects) samples.push_back(std::move(o.sample));
    collected.objects.clear();
    rusage self{};
    getrusage(RUSAGE_SELF, &self);
    // A forked fit starts with this process's pages: its peak includes every observed object.
    std::printf(
        "observed %zu cars in %.1f s (two threads); this process: %.0f MiB peak, in every "
        "fit's peak below\n\n",
        samples.size(), watch.Seconds(), double(self.ru_maxrss) / 1024.0);

    std::vector<Point> points;
    std::printf("%-8s %9s %12s %12s %16s\n", "learner", "objects", "train [s]", "peak [MiB]",
                "predict [ms/obj]");
    for (const std::string learner : {"svr", "gbdt"}) {
        for (const size_t n : sizes) {
            Point point{learner, n};
            if (n > samples.size()) {
                std::printf("%-8s %9zu  skipped: only %zu objects observed\n", learner.c_str(), n,
                            samples.size());
            } else if (learner == "svr" && n > svr_max) {
                std::printf("%-8s %9zu  skipped (above --svr-max %zu: about n^2.5)\n",
                            learner.c_str(), n, svr_max);
            } else {
                point = Measure(samples, n, learner);
                std::printf("%-8s %9zu %12.2f %12.0f %16.4f\n", learner.c_str(), n, point.train_s,
                            point.peak_mib, point.predict_ms);
            }
            std::fflush(stdout);
            points.push_back(point);
        }
    }
    if (!png_path.empty()) WritePlot(points, png_path);
    if (!json_path.empty()) {
        nlohmann::json rows = nlohmann::json::array();
        for (const Point& p : points) {
            rows.push_back(
                {{"learner", p.learner},
                 {"objects", p.n},
                 {"train_s", p.train_s < 0 ? nlohmann::json() : nlohmann::json(p.train_s)},
                 {"peak_mib", p.peak_mib},
                 {"predict_ms_per_object", p.predict_ms}});
        }
        WriteFileAtomic(json_path, nlohmann::json{{"points", rows}}.dump(2) + "\n");
        std::printf("wrote %s\n", json_path.c_str());
    }
    return 0;
}

}  // namespace
}  // namespace frustum3d

int main(int argc, char** argv) {
    return frustum3d::GuardedMain("bench_learners", frustum3d::Run, argc, argv);
}
