// frustum3d detect: a trained model on every frame of a dataset, written in the dataset's
// official results format.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <sstream>

#include "common.hpp"
#include "frustum3d/core/base/text.hpp"
#include "frustum3d/datasets/nuscenes.hpp"
#include "frustum3d/detectors2d/proposal_sources.hpp"
#include "frustum3d/io/model_file.hpp"
#include "frustum3d/io/nuscenes_submission.hpp"
#include "frustum3d/io/staged_output.hpp"
#include "frustum3d/viz/report.hpp"
#include "frustum3d/workflows/detect.hpp"
#include "frustum3d/workflows/results.hpp"

namespace frustum3d::cli {
namespace {

// A time part's tracks start with the scene: with `history`, the samples before the part run as
// the tracker's history (online, as on a vehicle), and only the part's are kept.
DetectRunResult RunDetection(const DatasetArgs& args, const Dataset& dataset,
                             const Detector& detector, const ProposalFunction& propose,
                             const DetectRunConfig& config, bool history, int* history_frames) {
    ProgressBar bar("detecting");
    const auto progress = [&bar](size_t done, size_t total) { bar.Update(done, total); };
    *history_frames = 0;
    if (!history) return DetectDataset(dataset, detector, propose, config, progress);
    DatasetOptions options = args.ToOptions();
    options.time.from_scene_start = true;
    const auto with_earlier = OpenDataset(args.dataset, args.dataroot, options);
    DetectRunResult run = DetectDataset(*with_earlier, detector, propose, config, progress);
    const auto& part = dynamic_cast<const NuScenesDataset&>(dataset).SampleTokens();
    *history_frames = KeepFrames(std::set<std::string>(part.begin(), part.end()), &run);
    return run;
}

// The official evaluation of the results just written, and an HTML report with pictures of the
// frames, in `report_dir` (which appears whole or not at all).
void WriteDetectReport(const DatasetArgs& args, const Dataset& dataset, const Detector& detector,
                       const DetectRunResult& run, const std::string& results,
                       const std::string& results_format, const std::string& report_dir) {
    StagedFolder staged(report_dir);
    const std::string dir = staged.path();
    ReportInputs inputs;
    DatasetArgs unfiltered = args;  // the official evaluation needs every annotation
    unfiltered.classes.clear();
    unfiltered.min_visibility = unfiltered.min_lidar_points = 0;
    unfiltered.max_distance = 0.0;
    if (results_format == "nuscenes") {
        inputs.nuscenes_summary_json = dir + "/nuscenes_summary.json";
        inputs.nuscenes_details_json = dir + "/nuscenes_details.json";
    }
    const std::string summary =
        results_format == "nuscenes" ? inputs.nuscenes_summary_json : dir + "/kitti_summary.json";
    inputs.evaluation_text = EvaluateResults(unfiltered, results, results_format, summary,
                                             inputs.nuscenes_details_json, false);
    if (results_format == "nuscenes") inputs.evaluation_text.clear();  // tables instead
    inputs.gallery_dir = dir + "/frames.gallery";
    RenderDetectionGallery(dataset, detector, run, inputs.gallery_dir);
    WriteReport(inputs, dir);
    staged.Commit();
    std::printf("wrote the report %s/index.html (with the evaluation's summary JSON)\n",
                report_dir.c_str());
}

// Whether the model (or one of its class models) has a trained front check.
bool HasFrontCheck(const Detector& detector) {
    for (const ClassModel& model : detector.models()) {
        if (model.front_chooser().fitted()) return true;
    }
    return false;
}

// Step 5's options: tracking through the scenes' samples, and what it may do to headings.
struct TrackingArgs {
    bool no_track = false;
    bool no_history = false;
    bool heading_votes = false;
    double heading_speed = DetectRunConfig{}.heading_min_speed;
    double pedestrian_heading_speed = DetectRunConfig{}.pedestrian_heading_min_speed;
    double still_significance = TrackerConfig{}.still_significance;
    int past_scans = 5;
    double past_scan_age = PastScanOptions{}.max_age;

    void Register(CLI::App* command) {
        command->add_flag("--no-track", no_track,
                          "Do not associate boxes through each scene's samples (velocities stay 0, "
                          "attributes the class's usual ones)");
        command
            ->add_option(
                "--heading-from-motion", heading_speed,
                "A tracked box moving faster than this [m/s] takes its heading from the "
                "motion's direction (0 = off; pedestrians: --pedestrian-heading-from-motion)")
            ->check(CLI::NonNegativeNumber)
            ->capture_default_str();
        command
            ->add_option("--pedestrian-heading-from-motion", pedestrian_heading_speed,
                         "The same for pedestrians, who walk slower [m/s] (0 = off)")
            ->check(CLI::NonNegativeNumber)
            ->capture_default_str();
        command
            ->add_option("--still-significance", still_significance,
                         "A track's velocity under this many standard errors (from its centres' "
                         "jitter) is written as 0, the object as still (0 = off)")
            ->check(CLI::Range(0.0, 100.0) & FiniteNumber())
            ->capture_default_str();
        command
            ->add_option("--past-scans", past_scans,
                         "nuScenes: measure each box's velocity on at most this many earlier "
                         "LiDAR scans (sweeps, or earlier keyframes where every scan is one) "
                         "within --past-scan-age (0 = off: velocities from the tracks alone)")
            ->check(CLI::Range(0, 50))
            ->capture_default_str();
        command
            ->add_option("--past-scan-age", past_scan_age,
                         "The oldest past scan used, before the frame [s]")
            ->check(CLI::Range(0.01, 10.0) & FiniteNumber())
            ->capture_default_str();
        command->add_flag(
            "--heading-votes", heading_votes,
            "A tracked box, not a pedestrian's, takes the end its track's boxes voted for, "
            "weighted by the front check's evidence (a vehicle model's, train "
            "--front-check-points)");
        command->add_flag(
            "--no-history", no_history,
            "With --time-part: track within the part only (default: the scene's earlier "
            "samples run first as the tracker's history, and only the part is written)");
    }

    void Apply(DetectRunConfig* config, DatasetArgs* args) const {
        args->past_scans = {past_scans, past_scan_age};
        config->scan_velocity = past_scans > 0;
        config->track = !no_track;
        config->heading_min_speed = heading_speed;
        config->pedestrian_heading_min_speed = pedestrian_heading_speed;
        config->heading_votes = heading_votes;
        config->tracker.still_significance = still_significance;
    }
};

}  // namespace

void RegisterDetect(CLI::App* app) {
    auto* command = app->add_subcommand(
        "detect",
        "Detect 3D boxes on every frame of a dataset from 2D proposals (ground truth, a detection "
        "file or a built-in 2D detector) and write them as official results");
    auto data = std::make_shared<DatasetArgs>();
    auto proposals = std::make_shared<ProposalArgs>();
    auto model = std::make_shared<std::string>();
    auto sources = std::make_shared<ProposalSourceArgs>();
    auto format = std::make_shared<std::string>();
    auto out = std::make_shared<std::string>();
    auto report = std::make_shared<std::string>();
    auto threads = std::make_shared<int>(0);
    auto no_merge = std::make_shared<bool>(false);
    auto tracking = std::make_shared<TrackingArgs>();
    auto tracks = std::make_shared<std::string>();
    data->Register(command);
    proposals->Register(command);
    command->add_option("--model", *model, "Model file from train")->required();
    sources->Register(command, "");
    command
        ->add_option("--format", *format,
                     "Results format: nuscenes (one submission JSON) or kitti (a folder of label "
                     "files); default: the dataset's")
        ->check(CLI::IsMember({"nuscenes", "kitti"}));
    command
        ->add_option("--out", *out,
                     "Results file (nuscenes) or folder (kitti; replaced as a whole once complete)")
        ->required();
    command->add_option(
        "--report", *report,
        "Also evaluate the results officially and write an HTML report with "
        "pictures of the frames to this folder (replaced as a whole once complete)");
    command->add_option("--threads", *threads, "Frames in parallel (0 = all cores)")
        ->check(CLI::NonNegativeNumber);
    command->add_option("--tracks", *tracks,
                        "nuScenes: also write the tracks as a nuScenes tracking submission");
    tracking->Register(command);
    command->add_flag("--no-merge", *no_merge,
                      "Keep every proposal's box (default: one box per object where several "
                      "cameras saw it)");
    command->callback([=] {
        TrainingRecord record;
        const Detector detector = LoadModel(*model, &record);
        DatasetArgs args = *data;
        if (args.classes.empty()) args.classes = SplitList(record.classes);
        const std::string results_format = format->empty() ? args.dataset : *format;
        if (results_format != args.dataset) {
            throw std::invalid_argument("--format " + results_format + " needs a " +
                                        results_format + " dataset");
        }
        DetectRunConfig config;
        tracking->Apply(&config, &args);
        const auto dataset = args.Open();

        const ProposalSourceOptions options = sources->ToOptions(proposals->config);
        const std::unique_ptr<ProposalSource> proposal_source = MakeProposalSource(options);
        proposal_source->CheckDataset(*dataset);
        const ProposalFunction propose = ProposalsOfClasses(*proposal_source, args.classes);
        config.threads = *threads;
        config.duplicates.enabled = !*no_merge;
        if (!tracks->empty() && (tracking->no_track || results_format != "nuscenes")) {
            throw std::invalid_argument(
                "--tracks needs nuScenes results and tracking (no --no-track)");
        }
        if (tracking->heading_votes && tracking->no_track) {
            throw std::invalid_argument("--heading-votes needs tracking (no --no-track)");
        }
        if (tracking->heading_votes && !HasFrontCheck(detector)) {
            std::printf(
                "note: the model has no front check (too few training objects, or train "
                "--front-check-points 0): the heading "
                "votes count boxes alone\n");
        }
        const bool with_history = config.track && !args.time_part.empty() && !tracking->no_history;
        int history_frames = 0;
        const DetectRunResult run =
            RunDetection(args, *dataset, detector, propose, config, with_history, &history_frames);
        if (results_format == "kitti") {
            WriteKittiResults(dynamic_cast<const KittiDataset&>(*dataset), run, *out);
        } else {
            WriteNuScenesResults(run, *out);
            if (!tracks->empty()) WriteNuScenesTracks(run, *tracks);
        }
        std::printf("%s; wrote %s\n", DescribeDetectRun(run, sources->source).c_str(),
                    out->c_str());
        if (history_frames > 0) {
            std::printf(
                "%d earlier samples ran first as the tracker's history (not written; the "
                "wall time above includes them, the per-object times do not)\n",
                history_frames);
        }
        if (config.track) {
            std::printf("%s%s\n", DescribeTracks(run).c_str(),
                        tracks->empty() ? "" : ("; wrote " + *tracks).c_str());
        }
        for (const std::string& line : proposal_source->SkippedSummary()) {
            std::fprintf(stderr, "%s\n", line.c_str());
        }
        const std::string source_times = proposal_source->TimesSummary();
        if (!source_times.empty()) std::printf("%s\n", source_times.c_str());
        if (!report->empty()) {
            WriteDetectReport(args, *dataset, detector, run, *out, results_format, *report);
        }
    });
}

}  // namespace frustum3d::cli
