// The pipeline's speed on real objects, one core: per-object inference (frustum -> box) and the
// training of the default detector on 1000 objects, each with its stages' shares.
//
//   build/bench/bench_pipeline [DATAROOT VERSION] [--json FILE]
//
// Default data: ../shared/data/nuscenes-pandaset (v1.0-pandaset), class car. Without it the
// benchmark says so and runs on the tiny generated fixture (too few objects to mean much).
// Training = observing the training objects (steps 1-3) + fitting scalers/PCA + fitting the SVRs.
// --json FILE also writes the numbers: {"inference_ms_per_object": {"median", "p90", "mean"},
// "per_frame_ms": {"projections", "ground_fit", "total"}, "train_1000_s", "stages_ms": {...},
// "train_stages_s": {...}, "objects": {"train", "held_out"}, "frames_per_s": {"threads_1",
// "threads_2", "speedup"} (with held-out objects, as the inference figures), "dataroot", "version".
// "cluster scorer fit, rest" holds the scorer's and the detection confidence's fits. The frames/s
// are those of `detect` with ground-truth proposals over every frame of the dataset (loading
// included, tracking not), the best of three runs per thread count. "detect_ms_per_frame" is
// `detect` as users run it: tracking on and each box's velocity from up to five past scans
// ({"threads_1", "threads_2", "velocity_ms_per_box", "past_scans", "boxes_per_frame"}, the best of
// two runs per thread count). "dnn_frames_per_s" is `detect --proposals dnn` on the six cameras
// of ../shared/data/nuscenes-singapore ({"threads_1", "threads_2", "frames", "model"}; null when
// the data or the model is absent, or DATAROOT is given).

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench_support.hpp"
#include "frustum3d/datasets/dataset.hpp"
#include "frustum3d/datasets/fixture.hpp"
#include "frustum3d/detectors2d/proposal_sources.hpp"
#include "frustum3d/io/files.hpp"
#include "frustum3d/proposals/proposal.hpp"
#include "frustum3d/workflows/detect.hpp"
#include "frustum3d/workflows/workflows.hpp"

namespace frustum3d {
namespace {

double Median(std::vector<double> values) {
    if (values.empty()) return 0.0;
    std::sort(values.begin(), values.end());
    const size_t n = values.size();
    return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

double Percentile(std::vector<double> values, double q) {
    if (values.empty()) return 0.0;
    std::sort(values.begin(), values.end());
    return values[std::min(values.size() - 1, size_t(q * double(values.size())))];
}

double ObjectMs(const ObjectTimes& t) {
    return double(t.frustum_ms) + t.ground_ms + t.segmentation_ms + t.features_ms + t.regression_ms;
}

void PrintShare(const char* name, double value, double total, const char* unit) {
    std::printf("  %-26s %9.3f %s  %5.1f %%\n", name, value, unit,
                total > 0 ? 100.0 * value / total : 0.0);
}

/// The best wall time [s] of `repeats` alternating `detect` runs of `run` on 1 and on 2 threads,
/// so that a burst of load elsewhere on the machine does not decide it. `one_thread` (optional)
/// gets the last one-thread run.
std::array<double, 2> BestDetectSeconds(const Dataset& dataset, const Detector& detector,
                                        const ProposalFunction& propose, DetectRunConfig run,
                                        int repeats, DetectRunResult* one_thread = nullptr) {
    std::array<double, 2> best = {1e30, 1e30};
    for (int repeat = 0; repeat < repeats; ++repeat) {
        for (int threads = 1; threads <= 2; ++threads) {
            run.threads = threads;
            DetectRunResult result = DetectDataset(dataset, detector, propose, run, {});
            best[size_t(threads - 1)] = std::min(best[size_t(threads - 1)], result.seconds);
            if (threads == 1 && one_thread != nullptr) *one_thread = std::move(result);
        }
    }
    return best;
}

/// Frames per second of `detect` over the dataset (ground-truth proposals, no tracking) on 1 and
/// 2 threads: the best of three alternating runs each, so that a burst of load elsewhere on the
/// machine does not decide it.
nlohmann::json FrameRates(const Dataset& dataset, const Detector& detector) {
    const ProposalFunction propose = [](const Frame& frame) { return GenerateGtProposals(frame); };
    DetectRunConfig run;
    run.track = false;
    const std::array<double, 2> best = BestDetectSeconds(dataset, detector, propose, run, 3);
    const double frames = double(dataset.NumFrames());
    const double one = frames / best[0], two = frames / best[1];
    std::printf(
        "detect over the %zu frames (gt proposals, loading included): %.1f frames/s on 1 "
        "thread, %.1f on 2 (%.2fx)\n",
        dataset.NumFrames(), one, two, two / one);
    return {{"threads_1", one}, {"threads_2", two}, {"speedup", two / one}};
}

/// `detect` as users run it: tracking and step 5a's velocity from up to five past scans (the
/// dataset opened again with them). Milliseconds per frame on 1 and 2 threads, loading included,
/// the best of two runs each, and step 5a's cost per box (of a one-thread run).
nlohmann::json DetectWithVelocity(const std::string& dataroot, DatasetOptions options,
                                  const Detector& detector) {
    options.past_scans.max_scans = 5;
    const auto dataset = OpenDataset("nuscenes", dataroot, options);
    const ProposalFunction propose = [](const Frame& frame) { return GenerateGtProposals(frame); };
    DetectRunResult one_thread;
    const std::array<double, 2> best =
        BestDetectSeconds(*dataset, detector, propose, DetectRunConfig{}, 2, &one_thread);
    const double boxes = double(one_thread.detections);
    const double motion_ms_per_box = one_thread.times.motion_ms / std::max(1.0, boxes);
    const double frames = std::max<double>(1.0, double(dataset->NumFrames()));
    const double one = 1000.0 * best[0] / frames, two = 1000.0 * best[1] / frames;
    std::printf(
        "detect with tracking and velocity from 5 past scans (%.0f boxes per frame, loading "
        "included): %.1f ms per frame on 1 thread, %.1f on 2; velocity %.3f ms per box\n",
        boxes / frames, one, two, motion_ms_per_box);
    return {{"threads_1", one},
            {"threads_2", two},
            {"velocity_ms_per_box", motion_ms_per_box},
            {"past_scans", options.past_scans.max_scans},
            {"boxes_per_frame", boxes / frames}};
}

/// `detect --proposals dnn` on real nuScenes: the singapore scene's six cameras (1600 x 900)
/// through yolo-fastest-1.1 (one OpenCV thread per frame), then steps 1-4, tracking and velocity as
/// `detect` runs them (the car model serves the car proposals). Frames per second over the
/// scene's 41 keyframes on 1 and 2 threads, loading included. Null without the data or model.
nlohmann::json DnnFrameRates(const Detector& detector) {
    namespace fs = std::filesystem;
    const fs::path shared = FRUSTUM3D_SHARED_DIR;
    const fs::path root = shared / "data" / "nuscenes-singapore";
    const fs::path model = shared / "models" / "yolo-fastest-1.1";
    if (!fs::exists(root / "v1.0-singapore") || !fs::exists(model / "yolo-fastest-1.1.cfg")) {
        std::printf("detect --proposals dnn: %s or %s is absent, not measured\n", root.c_str(),
                    model.c_str());
        return nullptr;
    }
    DatasetOptions options;
    options.version = "v1.0-singapore";
    options.filter.classes = {"car"};
    const auto dataset = OpenDataset("nuscenes", root.string(), options);
    ProposalSourceOptions source_options;
    source_options.kind = ProposalKind::kDnn;
    source_options.dnn.darknet_cfg = (model / "yolo-fastest-1.1.cfg").string();
    source_options.dnn.darknet_weights = (model / "yolo-fastest-1.1.weights").string();
    source_options.dnn.threads = 1;
    const std::unique_ptr<ProposalSource> source = MakeProposalSource(source_options);
    const ProposalFunction propose = [&](const Frame& frame) { return source->Propose(frame); };
    const std::array<double, 2> best =
        BestDetectSeconds(*dataset, detector, propose, DetectRunConfig{}, 1);
    const double frames = double(dataset->NumFrames());
    const double rate[2] = {frames / best[0], frames / best[1]};
    std::printf(
        "detect --proposals dnn on nuScenes singapore (%zu keyframes, six cameras): %.1f "
        "frames/s on 1 thread, %.1f on 2\n",
        dataset->NumFrames(), rate[0], rate[1]);
    return {{"threads_1", rate[0]},
            {"threads_2", rate[1]},
            {"frames", dataset->NumFrames()},
            {"model", "yolo-fastest-1.1"}};
}

const char* const kUsage =
    "usage: bench_pipeline [DATAROOT VERSION] [--json FILE]\n"
    "Per-object inference and training times of the default detector on one core, by stage,\n"
    "detect's frames/s on one and two threads, and detect's ms per frame with tracking and\n"
    "velocity from past scans, and detect --proposals dnn's frames/s on six nuScenes cameras\n"
    "(default data:\n"
    "../shared/data/nuscenes-pandaset v1.0-pandaset, class car).\n";

int Run(int argc, char** argv) {
    std::string dataroot = std::string(FRUSTUM3D_SHARED_DIR) + "/data/nuscenes-pandaset";
    std::string version = "v1.0-pandaset";
    std::string json_path;
    std::vector<std::string> positional;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg == "--help" || arg == "-h") {
            std::printf("%s", kUsage);
            return 0;
        }
        if (arg == "--json") {
            if (i + 1 >= argc) throw std::invalid_argument("--json needs a file (see --help)");
            json_path = argv[++i];
        } else if (arg.rfind("--", 0) == 0) {
            throw std::invalid_argument("unknown option " + arg + " (see --help)");
        } else {
            positional.push_back(arg);
        }
    }
    if (positional.size() == 2) {
        dataroot = positional[0];
        version = positional[1];
    } else if (!positional.empty()) {
        throw std::invalid_argument("give both DATAROOT and VERSION, or neither (see --help)");
    } else if (!std::filesystem::exists(dataroot)) {
        std::printf("bench_pipeline: %s is absent; using the tiny generated fixture instead\n",
                    dataroot.c_str());
        dataroot = (std::filesystem::temp_directory_path() / "frustum3d_bench_fixture").string();
        version = "v1.0-tiny";
        WriteTinyNuScenesFixture(dataroot);
    }
    nlohmann::json report = {{"dataroot", dataroot}, {"version", version}};
    DatasetOptions options;
    options.version = version;
    options.filter.classes = {"car"};
    const auto dataset = OpenDataset("nuscenes", dataroot, options);

    DetectorConfig config;          // the defaults: what `frustum3d train` uses
    config.regression.threads = 1;  // one core throughout
    Detector detector(config);
    const CollectResult collected =
        CollectObjects(*dataset, detector, GtProposalConfig{}, InstanceFilter{}, /*threads=*/1);
    std::printf("%s %s: %d frames, %zu car instances (one core)\n", dataroot.c_str(),
                version.c_str(), collected.frames, collected.objects.size());

    // Training on the first 1000 objects (or all there are), the rest held out for inference.
    const size_t n_train = std::min<size_t>(1000, collected.objects.size() * 3 / 4);
    std::vector<const ObjectRecord*> train, test;
    for (size_t i = 0; i < collected.objects.size(); ++i)
        (i < n_train ? train : test).push_back(&collected.objects[i]);
    double observe_ms = 0.0, frustum_ms = 0.0, ground_ms = 0.0, seg_ms = 0.0, feat_ms = 0.0;
    for (const ObjectRecord* object : train) {
        const ObjectTimes& t = object->observation.times;
        frustum_ms += t.frustum_ms;
        ground_ms += t.ground_ms;
        seg_ms += t.segmentation_ms;
        feat_ms += t.features_ms;
    }
    // Per-frame work (projections, plane fits) of the frames the training objects come from.
    const double frames_share =
        collected.objects.empty() ? 0.0 : double(n_train) / double(collected.objects.size());
    const double per_frame_ms =
        (collected.times.projection_ms + collected.times.ground_fit_ms) * frames_share;
    observe_ms = frustum_ms + ground_ms + seg_ms + feat_ms + per_frame_ms;
    const auto start = std::chrono::steady_clock::now();
    const TrainTimes fit = TrainDetector(train, &detector);
    const double fit_wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double total_s = observe_ms / 1000.0 + fit_wall_s;
    std::printf("\ntraining on %zu objects: %.3f s\n", train.size(), total_s);
    PrintShare("per-frame projection+fit", per_frame_ms / 1000.0, total_s, "s");
    PrintShare("frustum crop", frustum_ms / 1000.0, total_s, "s");
    PrintShare("ground removal", ground_ms / 1000.0, total_s, "s");
    PrintShare("dbscan + choice", seg_ms / 1000.0, total_s, "s");
    PrintShare("raw features", feat_ms / 1000.0, total_s, "s");
    PrintShare("scalers + PCA fit", fit.features_fit_s, total_s, "s");
    const std::string learners =
        "box learners (" + std::to_string(detector.models().front().regressor().NumTargets()) + ")";
    PrintShare((learners + " fit").c_str(), fit.regression_fit_s, total_s, "s");
    const double scorer_s = std::max(0.0, fit.total_s - fit.features_fit_s - fit.regression_fit_s);
    PrintShare("cluster scorer fit, rest", scorer_s, total_s, "s");
    report["train_1000_s"] = total_s;
    report["objects"] = {{"train", train.size()}, {"held_out", test.size()}};
    report["train_stages_s"] = {{"per_frame", per_frame_ms / 1000.0},
                                {"frustum", frustum_ms / 1000.0},
                                {"ground", ground_ms / 1000.0},
                                {"dbscan_choice", seg_ms / 1000.0},
                                {"raw_features", feat_ms / 1000.0},
                                {"scalers_pca_fit", fit.features_fit_s},
                                {"box_learners_fit", fit.regression_fit_s},
                                {"cluster_scorer_fit_rest", scorer_s}};
    auto write_report = [&] {
        if (json_path.empty()) return;
        WriteFileAtomic(json_path, report.dump(2) + "\n");
        std::printf("wrote %s\n", json_path.c_str());
    };

    if (test.empty()) {
        write_report();
        return 0;
    }
    // Inference as deployed: the trained detector observes the frames again, so that steps 1-3
    // (the cluster choice included) run with the trained models.
    const CollectResult deployed =
        CollectObjects(*dataset, detector, GtProposalConfig{}, InstanceFilter{}, /*threads=*/1);
    if (deployed.objects.size() != collected.objects.size()) {
        throw std::logic_error("bench_pipeline: the second pass found other objects");
    }
    test.clear();
    for (size_t i = n_train; i < deployed.objects.size(); ++i) test.push_back(&deployed.objects[i]);
    const EvalResult eval = EvaluateDetector(detector, test, deployed.times);
    std::vector<double> total, frustum, ground, seg, feat, svr;
    for (const Detection& d : eval.detections) {
        total.push_back(ObjectMs(d.times));
        frustum.push_back(d.times.frustum_ms);
        ground.push_back(d.times.ground_ms);
        seg.push_back(d.times.segmentation_ms);
        feat.push_back(d.times.features_ms);
        svr.push_back(d.times.regression_ms);
    }
    const double median = Median(total);
    std::printf(
        "\ninference on %zu held-out objects [ms per object]: median %.3f, p90 %.3f, "
        "mean %.3f\n",
        test.size(), median, Percentile(total, 0.9),
        std::accumulate(total.begin(), total.end(), 0.0) / double(total.size()));
    std::printf("  medians by stage (shares of their sum):\n");
    const double sum_of_medians =
        Median(frustum) + Median(ground) + Median(seg) + Median(feat) + Median(svr);
    PrintShare("frustum crop", Median(frustum), sum_of_medians, "ms");
    PrintShare("ground removal", Median(ground), sum_of_medians, "ms");
    PrintShare("dbscan + choice", Median(seg), sum_of_medians, "ms");
    PrintShare("features", Median(feat), sum_of_medians, "ms");
    PrintShare(learners.c_str(), Median(svr), sum_of_medians, "ms");
    std::printf("  per frame (not per object): projections %.3f ms, ground plane fit %.3f ms\n",
                eval.projection_per_frame_ms, eval.ground_fit_per_frame_ms);
    std::printf("held-out mean 3D IoU %.3f (a sanity check, not a result)\n",
                eval.metrics.iou3d_mean);
    report["inference_ms_per_object"] = {
        {"median", median},
        {"p90", Percentile(total, 0.9)},
        {"mean", std::accumulate(total.begin(), total.end(), 0.0) / double(total.size())}};
    report["per_frame_ms"] = {
        {"projections", eval.projection_per_frame_ms},
        {"ground_fit", eval.ground_fit_per_frame_ms},
        {"total", eval.projection_per_frame_ms + eval.ground_fit_per_frame_ms}};
    report["stages_ms"] = {{"frustum", Median(frustum)},
                           {"ground", Median(ground)},
                           {"dbscan_choice", Median(seg)},
                           {"features", Median(feat)},
                           {"box_learners", Median(svr)}};
    report["held_out_iou3d_mean"] = eval.metrics.iou3d_mean;
    report["frames_per_s"] = FrameRates(*dataset, detector);
    report["detect_ms_per_frame"] = DetectWithVelocity(dataroot, options, detector);
    // The dnn path runs on its own real data: measured with the default data only.
    if (positional.empty()) {
        report["dnn_frames_per_s"] = DnnFrameRates(detector);
    } else {
        std::printf("detect --proposals dnn: measured with the default data only\n");
        report["dnn_frames_per_s"] = nullptr;
    }
    write_report();
    return 0;
}

}  // namespace
}  // namespace frustum3d

int main(int argc, char** argv) {
    return frustum3d::GuardedMain("bench_pipeline", frustum3d::Run, argc, argv);
}
