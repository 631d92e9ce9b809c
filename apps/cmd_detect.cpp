// frustum3d detect: a trained model on every frame of a dataset, written in the dataset's
// official results format.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "common.hpp"
#include "frustum3d/core/transform.hpp"
#include "frustum3d/datasets/kitti.hpp"
#include "frustum3d/io/model_file.hpp"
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

std::string KittiType(const std::string& detection_class) {
    if (detection_class == "car") return "Car";
    if (detection_class == "truck") return "Truck";
    if (detection_class == "pedestrian") return "Pedestrian";
    if (detection_class == "bicycle") return "Cyclist";
    return "";  // no KITTI type: not written
}

/// One label file per frame (an empty file for a frame without detections, so that an
/// evaluation sees it), in the rectified camera frame of image_2.
void WriteKittiResults(const std::string& dataroot, const std::string& split,
                       const DetectRunResult& run, const std::string& out_dir) {
    std::filesystem::create_directories(out_dir);
    for (const FrameDetections& frame : run.frames) {
        const std::string calib_path = dataroot + "/" + (split.empty() ? "training" : split) +
                                       "/calib/" + frame.token + ".txt";
        const KittiCalib calib = ReadKittiCalib(calib_path);
        std::vector<KittiLabel> labels;
        for (const DetectedObject& object : frame.objects) {
            KittiLabel label;
            label.type = KittiType(object.detection_class);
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

}  // namespace

void RegisterDetect(CLI::App* app) {
    auto* command = app->add_subcommand(
        "detect", "Detect 3D boxes on every frame of a dataset and write them as official results");
    auto data = std::make_shared<DatasetArgs>();
    auto proposals = std::make_shared<ProposalArgs>();
    auto model = std::make_shared<std::string>();
    auto source = std::make_shared<std::string>("gt");
    auto format = std::make_shared<std::string>();
    auto out = std::make_shared<std::string>();
    auto threads = std::make_shared<int>(0);
    auto no_merge = std::make_shared<bool>(false);
    data->Register(command);
    proposals->Register(command);
    command->add_option("--model", *model, "Model file from train")->required();
    command
        ->add_option("--proposals", *source,
                     "2D proposal source: gt = ground-truth boxes projected into the images")
        ->check(CLI::IsMember({"gt"}))
        ->capture_default_str();
    command
        ->add_option("--format", *format,
                     "Results format: nuscenes (one submission JSON) or kitti (a folder of label "
                     "files); default: the dataset's")
        ->check(CLI::IsMember({"nuscenes", "kitti"}));
    command->add_option("--out", *out, "Results file (nuscenes) or folder (kitti)")->required();
    command->add_option("--threads", *threads, "Worker threads (0 = all cores)")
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
        if (results_format == "nuscenes") {
            throw std::invalid_argument("--format nuscenes is not available yet");
        }
        const auto dataset = args.Open();
        const GtProposalConfig gt_config = proposals->config;
        const ProposalFunction propose = [&gt_config](const Frame& frame) {
            GtProposalConfig config = gt_config;
            config.crop_frustums = false;  // the detector crops
            return GenerateGtProposals(frame, config);
        };
        DetectRunConfig config;
        config.threads = *threads;
        config.duplicates.enabled = !*no_merge;
        ProgressBar bar("detecting");
        const DetectRunResult run =
            DetectDataset(*dataset, detector, propose, config,
                          [&bar](size_t done, size_t total) { bar.Update(done, total); });
        WriteKittiResults(args.dataroot, args.split, run, *out);
        const double objects = std::max(1, run.proposals);
        std::printf(
            "%zu frames, %d proposals (%s), %d boxes (%d merged duplicates) in %.2f s; per "
            "object %.3f ms (frustum %.3f, ground %.3f, dbscan %.3f, features %.3f, svr %.3f); "
            "wrote %s\n",
            run.frames.size(), run.proposals, source->c_str(), run.detections, run.merged,
            run.seconds,
            (run.times.frustum_ms + run.times.ground_ms + run.times.segmentation_ms +
             run.times.features_ms + run.times.regression_ms) /
                objects,
            run.times.frustum_ms / objects, run.times.ground_ms / objects,
            run.times.segmentation_ms / objects, run.times.features_ms / objects,
            run.times.regression_ms / objects, out->c_str());
    });
}

}  // namespace frustum3d::cli
