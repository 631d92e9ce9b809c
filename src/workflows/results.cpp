#include "frustum3d/workflows/results.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

#include "frustum3d/core/detector/detection_classes.hpp"
#include "frustum3d/core/geometry/transform.hpp"
#include "frustum3d/datasets/nuscenes.hpp"
#include "frustum3d/datasets/nuscenes_ground_truth.hpp"
#include "frustum3d/eval/kitti_eval.hpp"
#include "frustum3d/eval/nuscenes_detection.hpp"
#include "frustum3d/io/files.hpp"
#include "frustum3d/io/nuscenes_submission.hpp"
#include "frustum3d/io/staged_output.hpp"

namespace frustum3d {

void WriteKittiResults(const KittiDataset& dataset, const DetectRunResult& run,
                       const std::string& out_dir) {
    StagedFolder staged(out_dir);  // no stale result file of an earlier run survives
    for (const FrameDetections& frame : run.frames) {
        const KittiCalib calib = ReadKittiCalib(dataset.CalibPath(frame.token));
        const Eigen::Vector3d lidar_in_rect = calib.T_rect_velo().translation();
        std::vector<KittiLabel> labels;
        for (const DetectedObject& object : frame.objects) {
            KittiLabel label;
            label.type = KittiTypeOf(object.detection_class);
            if (label.type.empty()) continue;
            label.truncation = -1.0;  // unknown, as in KITTI result files
            label.occlusion = -1;
            label.bbox = object.box2d;
            LidarBoxToKittiLabel(object.detection.box, calib, &label);
            // The observation angle: the heading relative to the ray to the box, seen from the
            // LiDAR as KITTI's labels are (within 0.01 rad on the shared frames; from the
            // camera origin, up to 0.03 rad off for near cars).
            const Eigen::Vector3d ray = label.location - lidar_in_rect;
            label.alpha = WrapAngle(label.rotation_y - std::atan2(ray.x(), ray.z()));
            label.score = object.detection.score;
            labels.push_back(label);
        }
        WriteKittiLabels(staged.path() + "/" + frame.token + ".txt", labels);
    }
    staged.Commit();
}

void WriteNuScenesResults(const DetectRunResult& run, const std::string& path) {
    NuScenesSubmission submission;
    submission.meta.use_camera = true;
    submission.meta.use_lidar = true;
    for (const FrameDetections& frame : run.frames) {
        NuScenesSampleBoxes sample;
        sample.sample_token = frame.token;
        for (const DetectedObject& object : frame.objects) {
            if (!IsDetectionClass(object.detection_class)) continue;
            sample.boxes.push_back(SubmissionBoxFromLidar(
                object.detection.box, frame.T_global_lidar, frame.token, object.detection_class,
                object.detection.score, object.velocity_global,
                AttributeFromSpeed(object.detection_class, object.velocity_global.norm(),
                                   object.velocity_known)));
        }
        submission.results.push_back(std::move(sample));
    }
    WriteNuScenesSubmission(path, submission);
}

const std::vector<std::string>& NuScenesTrackingClasses() {
    static const std::vector<std::string> names = {"bicycle",    "bus",     "car",  "motorcycle",
                                                   "pedestrian", "trailer", "truck"};
    return names;
}

void WriteNuScenesTracks(const DetectRunResult& run, const std::string& path) {
    const std::vector<std::string>& classes = NuScenesTrackingClasses();
    nlohmann::ordered_json results = nlohmann::ordered_json::object();
    for (const FrameDetections& frame : run.frames) {
        nlohmann::ordered_json boxes = nlohmann::ordered_json::array();
        for (const DetectedObject& object : frame.objects) {
            if (object.track_id < 0 || std::find(classes.begin(), classes.end(),
                                                 object.detection_class) == classes.end()) {
                continue;
            }
            const NuScenesBox box = SubmissionBoxFromLidar(
                object.detection.box, frame.T_global_lidar, frame.token, object.detection_class,
                object.detection.score, object.velocity_global);
            const auto& t = box.translation;
            const auto& s = box.size;
            const auto& r = box.rotation;
            boxes.push_back({{"sample_token", frame.token},
                             {"translation", {t.x(), t.y(), t.z()}},
                             {"size", {s.x(), s.y(), s.z()}},
                             {"rotation", {r[0], r[1], r[2], r[3]}},
                             {"velocity", {box.velocity.x(), box.velocity.y()}},
                             {"tracking_id", std::to_string(object.track_id)},
                             {"tracking_name", object.detection_class},
                             {"tracking_score", box.detection_score}});
        }
        results[frame.token] = std::move(boxes);
    }
    nlohmann::ordered_json json;
    json["meta"] = {{"use_camera", true},
                    {"use_lidar", true},
                    {"use_radar", false},
                    {"use_map", false},
                    {"use_external", false}};
    json["results"] = std::move(results);
    WriteFileAtomic(path, json.dump());
}

std::string DescribeTracks(const DetectRunResult& run) {
    std::set<int> ids;
    int moving = 0, known = 0;
    for (const FrameDetections& frame : run.frames) {
        for (const DetectedObject& o : frame.objects) {
            if (o.track_id >= 0) ids.insert(o.track_id);
            known += o.velocity_known;
            moving += o.velocity_known && o.velocity_global.norm() > kVehicleMovingSpeed;
        }
    }
    char line[256];
    std::snprintf(line, sizeof line,
                  "tracks: %zu through the scenes' samples; %d boxes with a velocity, %d of them "
                  "faster than %.1f m/s",
                  ids.size(), known, moving, kVehicleMovingSpeed);
    return line;
}

std::string DescribeDetectRun(const DetectRunResult& run, const std::string& source) {
    char line[512];
    std::snprintf(line, sizeof line,
                  "%zu frames, %d proposals (%s), %d boxes (%d merged duplicates) in %.2f s "
                  "(%.1f ms per frame)",
                  run.frames.size(), run.proposals, source.c_str(), run.detections, run.merged,
                  run.seconds,
                  1000.0 * run.seconds / double(std::max<size_t>(1, run.frames.size())));
    std::string out = line;
    for (const auto& [name, count] : run.unserved) {
        out += "; " + std::to_string(count) + " proposals of class " + name +
               " skipped (the model has no trained " + name + " model)";
    }
    if (run.proposals == 0) return out + "; no proposals, so no stage times";
    const StageTimes& t = run.times;
    const double n = run.proposals;
    std::snprintf(
        line, sizeof line,
        "; per object %.3f ms (frustum %.3f, ground %.3f, dbscan %.3f, features %.3f, "
        "regression %.3f)",
        (t.frustum_ms + t.ground_ms + t.segmentation_ms + t.features_ms + t.regression_ms) / n,
        t.frustum_ms / n, t.ground_ms / n, t.segmentation_ms / n, t.features_ms / n,
        t.regression_ms / n);
    out += line;
    if (t.motion_ms > 0.0 && run.detections > 0) {
        // Per box after merging, the boxes it measured, with the frames' indexing of the scans.
        std::snprintf(line, sizeof line, "; velocity from past scans %.3f ms per box",
                      t.motion_ms / run.detections);
        out += line;
    }
    return out;
}

namespace {

ResultsEvaluation EvaluateKitti(const KittiDataset& dataset, const std::string& results) {
    const std::string labels = dataset.LabelDir();
    const KittiEvalResult result =
        EvaluateKittiFolders(labels, results, ListKittiLabelIds(labels), KittiEvalConfig{});
    ResultsEvaluation evaluation;
    evaluation.table = FormatKittiEvalTable(result);
    evaluation.summary_json = KittiEvalJson(result);
    return evaluation;
}

ResultsEvaluation EvaluateNuScenes(const NuScenesDataset& dataset, const std::string& results) {
    const NuScenesDetectionConfig config;
    const auto samples = NuScenesEvalSamples(dataset);
    NuScenesSubmissionCheck check;
    check.sample_tokens = dataset.SampleTokens();
    check.max_boxes_per_sample = config.max_boxes_per_sample;
    const NuScenesSubmission submission = ReadNuScenesSubmission(results, check);
    const NuScenesDetectionResult result = EvaluateNuScenesDetection(samples, submission, config);
    ResultsEvaluation evaluation;
    char note[512];
    std::snprintf(note, sizeof note,
                  "%zu samples; ground truth %zu boxes -> %zu in range -> %zu with points -> "
                  "%zu outside bike racks; predictions %zu -> %zu in range -> %zu",
                  samples.size(), result.gt_filter.total, result.gt_filter.after_range,
                  result.gt_filter.after_points, result.gt_filter.after_bike_racks,
                  result.pred_filter.total, result.pred_filter.after_range,
                  result.pred_filter.after_bike_racks);
    evaluation.filter_note = note;
    evaluation.table = NuScenesSummaryTable(result);
    evaluation.summary_json = NuScenesSummaryJson(result);
    evaluation.details_json = NuScenesDetailsJson(result);
    return evaluation;
}

}  // namespace

ResultsEvaluation EvaluateResultsFile(const Dataset& dataset, const std::string& results,
                                      const std::string& format) {
    if (format == "kitti") {
        const auto* kitti = dynamic_cast<const KittiDataset*>(&dataset);
        if (kitti == nullptr) throw std::invalid_argument("--format kitti needs --dataset kitti");
        return EvaluateKitti(*kitti, results);
    }
    if (format == "nuscenes") {
        const auto* nuscenes = dynamic_cast<const NuScenesDataset*>(&dataset);
        if (nuscenes == nullptr) {
            throw std::invalid_argument("--format nuscenes needs --dataset nuscenes");
        }
        return EvaluateNuScenes(*nuscenes, results);
    }
    throw std::invalid_argument("unknown results format '" + format + "' (nuscenes, kitti)");
}

ResultsEvaluation EvaluateResultsTo(const Dataset& dataset, const std::string& results,
                                    const std::string& format, const std::string& out,
                                    const std::string& details) {
    ResultsEvaluation evaluation =
        EvaluateResultsFile(dataset, results, format.empty() ? dataset.Name() : format);
    if (!out.empty()) WriteFileAtomic(out, evaluation.summary_json);
    if (!details.empty() && !evaluation.details_json.empty()) {
        WriteFileAtomic(details, evaluation.details_json);
    }
    return evaluation;
}

}  // namespace frustum3d
