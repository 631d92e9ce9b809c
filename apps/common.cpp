#include "common.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <set>

#include "frustum3d/proposals/detection_files.hpp"

namespace frustum3d::cli {

const CLI::Validator& FiniteNumber() {
    static const CLI::Validator validator(
        [](std::string& text) {
            double value = 0.0;
            const bool number = CLI::detail::lexical_cast(text, value);
            return number && std::isfinite(value) ? std::string()
                                                  : "expected a finite number, got " + text;
        },
        "FINITE");
    return validator;
}

void DatasetArgs::Register(CLI::App* command, bool with_filters) {
    command->add_option("--dataset", dataset, "Dataset format")
        ->required()
        ->check(CLI::IsMember({"kitti", "nuscenes"}));
    command->add_option("--dataroot", dataroot, "Dataset root folder")
        ->required()
        ->check(CLI::ExistingDirectory);
    command
        ->add_option("--version", version,
                     "nuScenes version folder (v1.0-mini, v1.0-trainval, ...)")
        ->capture_default_str();
    auto* split_option = command->add_option(
        "--split", split,
        "nuScenes: mini_train, mini_val, train, val, test or a splits.json key; KITTI: training "
        "(default) or testing");
    command->add_option("--scenes", scenes, "Explicit nuScenes scene names (comma separated)")
        ->delimiter(',')
        ->excludes(split_option);
    command
        ->add_option("--time-part", time_part,
                     "nuScenes: only this part of each scene in time, by experiment --protocol "
                     "time's rule (the first 80 % of the samples train, 5 dropped, the rest test; "
                     "val-train / val-test split the train part again)")
        ->check(CLI::IsMember(TimePartNames()));
    if (!with_filters) return;
    command
        ->add_option("--classes", classes,
                     classes.empty() ? "Detection classes to keep, e.g. car,truck (default all)"
                                     : "Detection classes to keep, e.g. car,truck")
        ->delimiter(',')
        ->capture_default_str();
    command
        ->add_option("--min-visibility", min_visibility,
                     "Keep nuScenes visibility level >= this (1-4)")
        ->check(CLI::Range(0, 4));
    command
        ->add_option("--min-lidar-points", min_lidar_points,
                     "Keep annotations with num_lidar_pts >= this")
        ->check(CLI::NonNegativeNumber);
    command
        ->add_option("--max-distance", max_distance,
                     "Keep annotations within this BEV range of the LiDAR [m] (0 = all)")
        ->check(CLI::NonNegativeNumber);
}

DatasetOptions DatasetArgs::ToOptions() const {
    DatasetOptions options;
    options.version = version;
    options.split = split;
    options.scenes = scenes;
    options.time.part = time_part;
    options.filter.classes = classes;
    options.filter.min_visibility = min_visibility;
    options.filter.min_lidar_points = min_lidar_points;
    options.filter.max_distance =
        max_distance > 0.0 ? max_distance : std::numeric_limits<double>::infinity();
    options.past_scans = past_scans;
    return options;
}

std::unique_ptr<Dataset> DatasetArgs::Open() const {
    return OpenDataset(dataset, dataroot, ToOptions());
}

void ProposalArgs::Register(CLI::App* command) {
    command
        ->add_option("--min-depth", config.frustum.min_depth,
                     "Frustum points must be this far in front of the camera [m]")
        ->capture_default_str();
    command
        ->add_option("--near-plane", config.frustum.near_plane,
                     "Ground-truth boxes are clipped to this camera depth before projection [m]")
        ->capture_default_str();
    command->add_flag("--all-cameras", config.all_cameras,
                      "One proposal per camera that sees an object (default: the camera with the "
                      "largest visible 2D box)");
}

void ProposalSourceArgs::Register(CLI::App* command, const std::string& purpose) {
    command
        ->add_option("--proposals", source,
                     "2D proposal source " + purpose +
                         ": gt = ground-truth boxes projected into the images; file = "
                         "--detections; dnn = the YOLO model of --detector on the images "
                         "(detector boxes are matched to the ground truth by 2D IoU >= 0.5)")
        ->check(CLI::IsMember({"gt", "file", "dnn"}))
        ->capture_default_str();
    command->add_option("--detections", detections,
                        "--proposals file: a folder of KITTI 2D detection files (<frame>.txt) or "
                        "a COCO-style results JSON");
    command->add_option("--detections-format", detections_format, "auto, kitti or coco")
        ->check(CLI::IsMember({"auto", "kitti", "coco"}))
        ->capture_default_str();
    command
        ->add_option("--detector", detector_files,
                     "--proposals dnn: Darknet CFG,WEIGHTS or an ONNX file (YOLO family, COCO "
                     "classes)")
        ->delimiter(',');
    command->add_option("--dnn-input-width", dnn.input_width,
                        "Network input width [px] (0 = the model's); a multiple of 32");
    command->add_flag("--dnn-fit-aspect", dnn.fit_aspect,
                      "Input height from the image's aspect ratio (fully convolutional models)");
    command->add_option("--dnn-confidence", dnn.confidence_threshold, "2D score threshold")
        ->capture_default_str();
    command->add_option("--dnn-threads", dnn.threads, "OpenCV threads for the 2D detector")
        ->capture_default_str();
    command->add_option("--class-map", class_map,
                        "Detector class names to ours, e.g. \"motorbike=motorcycle,van=car\" "
                        "(on top of the COCO and KITTI defaults; \"name=\" drops a name)");
    command->add_option("--min-score", min_score, "Drop 2D detections below this score")
        ->capture_default_str();
}

ProposalSourceOptions ProposalSourceArgs::ToOptions(const GtProposalConfig& gt) const {
    ProposalSourceOptions options;
    options.kind = ParseProposalKind(source);
    options.gt = gt;
    options.gt.crop_frustums = false;  // the detector crops (and times) the frustums
    options.detections.crop_frustums = false;
    options.detections.min_score = min_score;
    options.class_map = class_map;
    if (options.kind == ProposalKind::kFile) {
        if (detections.empty()) throw std::invalid_argument("--proposals file needs --detections");
        options.file.path = detections;
        options.file.format = ParseDetectionFileFormat(detections_format);
        options.file.missing_is_empty = true;
    }
    if (options.kind == ProposalKind::kDnn) {
        options.dnn = dnn;
        if (detector_files.size() == 2) {
            options.dnn.darknet_cfg = detector_files[0];
            options.dnn.darknet_weights = detector_files[1];
        } else if (detector_files.size() == 1) {
            options.dnn.onnx = detector_files[0];
        } else {
            throw std::invalid_argument(
                "--proposals dnn needs --detector CFG,WEIGHTS (Darknet) or --detector MODEL.onnx");
        }
    }
    return options;
}

ProgressBar::ProgressBar(std::string label)
    : label_(std::move(label)), enabled_(::isatty(STDERR_FILENO) == 1) {}

ProgressBar::~ProgressBar() {
    if (enabled_ && last_permille_ >= 0) std::fputc('\n', stderr);
}

void ProgressBar::Update(size_t done, size_t total) {
    if (!enabled_ || total == 0) return;
    const int permille = int(1000 * done / total);
    if (permille == last_permille_) return;
    last_permille_ = permille;
    constexpr int kWidth = 40;
    const int filled = permille * kWidth / 1000;
    std::fprintf(stderr, "\r%s [%.*s%*s] %zu/%zu", label_.c_str(), filled,
                 "########################################", kWidth - filled, "", done, total);
    std::fflush(stderr);
}

}  // namespace frustum3d::cli
