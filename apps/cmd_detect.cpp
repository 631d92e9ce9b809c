// frustum3d detect: a trained model on every frame of a dataset, written in the dataset's
// official results format.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "common.hpp"
#include "frustum3d/core/detection_classes.hpp"
#include "frustum3d/core/transform.hpp"
#include "frustum3d/datasets/kitti.hpp"
#include "frustum3d/detectors2d/proposal_sources.hpp"
#include "frustum3d/io/files.hpp"
#include "frustum3d/io/model_file.hpp"
#include "frustum3d/io/nuscenes_submission.hpp"
#include "frustum3d/viz/report.hpp"
#include "frustum3d/workflows/detect.hpp"

namespace frustum3d::cli {
namespace {

std::vector<std::string> SplitCommas(const std::string& text) {
    std::vector<std::string> items;
    std::stringstream stream(text);
    std::string item;
    while (std::getline(stream, item, ',')) {
        if (!item.empty()) items.push_back(item);
    }
    return items;
}

/// One label file per frame (an empty file for a frame without detections, so that an
/// evaluation sees it), in the rectified camera frame of image_2.
void WriteKittiResults(const KittiDataset& dataset, const DetectRunResult& run,
                       const std::string& out_dir) {
    std::filesystem::create_directories(out_dir);
    for (const FrameDetections& frame : run.frames) {
        const KittiCalib calib = ReadKittiCalib(dataset.CalibPath(frame.token));
        std::vector<KittiLabel> labels;
        for (const DetectedObject& object : frame.objects) {
            KittiLabel label;
            label.type = KittiTypeOf(object.detection_class);
            if (label.type.empty()) continue;
            label.truncation = -1.0;  // unknown, as in KITTI result files
            label.occlusion = -1;
            label.bbox = object.box2d;
            LidarBoxToKittiLabel(object.detection.box, calib, &label);
            label.alpha =
                WrapAngle(label.rotation_y - std::atan2(label.location.x(), label.location.z()));
            label.score = object.detection.score;
            labels.push_back(label);
        }
        WriteKittiLabels(out_dir + "/" + frame.token + ".txt", labels);
    }
}

/// One submission for the whole run, in the global frame: velocity 0 (one frame gives none),
/// the class's usual attribute, the box's score.
void WriteNuScenesResults(const DetectRunResult& run, const std::string& path) {
    NuScenesSubmission submission;
    submission.meta.use_camera = true;
    submission.meta.use_lidar = true;
    for (const FrameDetections& frame : run.frames) {
        NuScenesSampleBoxes sample;
        sample.sample_token = frame.token;
        for (const DetectedObject& object : frame.objects) {
            if (!IsDetectionClass(object.detection_class)) continue;
            sample.boxes.push_back(
                SubmissionBoxFromLidar(object.detection.box, frame.T_global_lidar, frame.token,
                                       object.detection_class, object.detection.score));
        }
        submission.results.push_back(std::move(sample));
    }
    WriteNuScenesSubmission(path, submission);
}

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
    data->Register(command);
    proposals->Register(command);
    command->add_option("--model", *model, "Model file from train")->required();
    sources->Register(command, "");
    command
        ->add_option("--format", *format,
                     "Results format: nuscenes (one submission JSON) or kitti (a folder of label "
                     "files); default: the dataset's")
        ->check(CLI::IsMember({"nuscenes", "kitti"}));
    command->add_option("--out", *out, "Results file (nuscenes) or folder (kitti)")->required();
    command->add_option("--report", *report,
                        "Also evaluate the results officially and write an HTML report with "
                        "pictures of the frames to this folder");
    command->add_option("--threads", *threads, "Frames in parallel (0 = all cores)")
        ->check(CLI::NonNegativeNumber);
    command->add_flag("--no-merge", *no_merge,
                      "Keep every proposal's box (default: one box per object where several "
                      "cameras or proposals saw it)");
    command->callback([=] {
        TrainingRecord record;
        const Detector detector = LoadModel(*model, &record);
        DatasetArgs args = *data;
        if (args.classes.empty()) args.classes = SplitCommas(record.classes);
        const std::string results_format = format->empty() ? args.dataset : *format;
        if (results_format != args.dataset) {
            throw std::invalid_argument("--format " + results_format + " needs a " +
                                        results_format + " dataset");
        }
        const auto dataset = args.Open();

        const ProposalSourceOptions options = sources->ToOptions(proposals->config);
        const std::unique_ptr<ProposalSource> proposal_source = MakeProposalSource(options);
        proposal_source->CheckDataset(*dataset);
        const ProposalFunction propose = ProposalsOfClasses(*proposal_source, args.classes);
        DetectRunConfig config;
        // One 2D network at a time: its own threads do the work (OpenCV's are process-wide).
        config.threads = options.kind == ProposalKind::kDnn ? 1 : *threads;
        config.duplicates.enabled = !*no_merge;
        ProgressBar bar("detecting");
        const DetectRunResult run =
            DetectDataset(*dataset, detector, propose, config,
                          [&bar](size_t done, size_t total) { bar.Update(done, total); });
        if (results_format == "kitti") {
            WriteKittiResults(dynamic_cast<const KittiDataset&>(*dataset), run, *out);
        } else {
            WriteNuScenesResults(run, *out);
        }
        const double objects = std::max(1, run.proposals);
        std::printf(
            "%zu frames, %d proposals (%s), %d boxes (%d merged duplicates) in %.2f s "
            "(%.1f ms per frame); per object %.3f ms (frustum %.3f, ground %.3f, dbscan %.3f, "
            "features %.3f, svr %.3f); wrote %s\n",
            run.frames.size(), run.proposals, sources->source.c_str(), run.detections, run.merged,
            run.seconds, 1000.0 * run.seconds / std::max<size_t>(1, run.frames.size()),
            (run.times.frustum_ms + run.times.ground_ms + run.times.segmentation_ms +
             run.times.features_ms + run.times.regression_ms) /
                objects,
            run.times.frustum_ms / objects, run.times.ground_ms / objects,
            run.times.segmentation_ms / objects, run.times.features_ms / objects,
            run.times.regression_ms / objects, out->c_str());
        if (!report->empty()) {
            ReportInputs inputs;
            DatasetArgs unfiltered = args;  // the official evaluation needs every annotation
            unfiltered.classes.clear();
            unfiltered.min_visibility = unfiltered.min_lidar_points = 0;
            unfiltered.max_distance = 0.0;
            if (results_format == "nuscenes") {
                inputs.nuscenes_summary_json = *report + "/nuscenes_summary.json";
                inputs.nuscenes_details_json = *report + "/nuscenes_details.json";
            }
            const std::string summary = results_format == "nuscenes"
                                            ? inputs.nuscenes_summary_json
                                            : *report + "/kitti_summary.json";
            inputs.evaluation_text = EvaluateResults(unfiltered, *out, results_format, summary,
                                                     inputs.nuscenes_details_json)
                                         .table;
            if (results_format == "nuscenes") inputs.evaluation_text.clear();  // tables instead
            inputs.gallery_dir = *report + "/frames.gallery";
            RenderDetectionGallery(*dataset, detector, run, inputs.gallery_dir);
            WriteReport(inputs, *report);
            std::printf("wrote the report %s/index.html\n", report->c_str());
        }
    });
}

}  // namespace frustum3d::cli
