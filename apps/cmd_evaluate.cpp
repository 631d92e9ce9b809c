// frustum3d evaluate: a detection results file scored against a dataset's ground truth.

#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include "common.hpp"
#include "frustum3d/datasets/kitti.hpp"
#include "frustum3d/datasets/nuscenes.hpp"
#include "frustum3d/datasets/nuscenes_ground_truth.hpp"
#include "frustum3d/eval/kitti_eval.hpp"
#include "frustum3d/eval/nuscenes_detection.hpp"
#include "frustum3d/io/files.hpp"
#include "frustum3d/io/nuscenes_submission.hpp"

namespace frustum3d::cli {

EvaluateOutputs EvaluateResults(const DatasetArgs& data, const std::string& results,
                                const std::string& format, const std::string& out,
                                const std::string& details) {
    EvaluateOutputs outputs;
    if (format == "kitti") {
        if (data.dataset != "kitti") {
            throw std::invalid_argument("--format kitti needs --dataset kitti");
        }
        const std::string labels = KittiDataset(data.dataroot, data.ToOptions()).LabelDir();
        const KittiEvalResult result =
            EvaluateKittiFolders(labels, results, ListKittiLabelIds(labels), KittiEvalConfig{});
        outputs.table = FormatKittiEvalTable(result);
        std::printf("%s", outputs.table.c_str());
        if (!out.empty()) {
            WriteFileAtomic(out, KittiEvalJson(result));
            std::printf("wrote %s\n", out.c_str());
        }
        return outputs;
    }
    if (data.dataset != "nuscenes") {
        throw std::invalid_argument("--format nuscenes needs --dataset nuscenes");
    }
    const NuScenesDataset dataset(data.dataroot, data.ToOptions());
    const NuScenesDetectionConfig config;
    const auto samples = NuScenesEvalSamples(dataset);
    NuScenesSubmissionCheck check;
    check.sample_tokens = dataset.SampleTokens();
    check.max_boxes_per_sample = config.max_boxes_per_sample;
    const NuScenesSubmission submission = ReadNuScenesSubmission(results, check);
    const NuScenesDetectionResult result = EvaluateNuScenesDetection(samples, submission, config);
    std::fprintf(stderr,
                 "%zu samples; ground truth %zu boxes -> %zu in range -> %zu with points -> "
                 "%zu outside bike racks; predictions %zu -> %zu in range -> %zu\n",
                 samples.size(), result.gt_filter.total, result.gt_filter.after_range,
                 result.gt_filter.after_points, result.gt_filter.after_bike_racks,
                 result.pred_filter.total, result.pred_filter.after_range,
                 result.pred_filter.after_bike_racks);
    outputs.table = NuScenesSummaryTable(result);
    std::printf("%s", outputs.table.c_str());
    if (!out.empty()) {
        WriteFileAtomic(out, NuScenesSummaryJson(result));
        std::printf("wrote %s\n", out.c_str());
    }
    if (!details.empty()) {
        WriteFileAtomic(details, NuScenesDetailsJson(result));
        std::printf("wrote %s\n", details.c_str());
    }
    return outputs;
}

void RegisterEvaluate(CLI::App* app) {
    auto* command = app->add_subcommand(
        "evaluate",
        "Score a detection results file against a dataset's ground truth: the nuScenes detection "
        "metrics (mAP, ATE, ASE, AOE, AVE, AAE, NDS; config detection_cvpr_2019) or KITTI AP "
        "(2D, BEV, 3D, AOS; R11 and R40) as the official devkits compute them");
    auto data = std::make_shared<DatasetArgs>();
    auto results = std::make_shared<std::string>();
    auto format = std::make_shared<std::string>();
    auto out = std::make_shared<std::string>();
    auto details = std::make_shared<std::string>();
    data->Register(command, /*with_filters=*/false);
    command
        ->add_option("--results", *results,
                     "Results: a nuScenes submission JSON {meta, results} with every sample of "
                     "the split, or a folder of KITTI label files with scores (a frame without "
                     "a file has no detections)")
        ->required()
        ->check(CLI::ExistingPath);
    command->add_option("--format", *format, "Results format (default: the dataset's)")
        ->check(CLI::IsMember({"nuscenes", "kitti"}));
    command->add_option("--out", *out,
                        "Summary JSON to write (nuScenes: the devkit's metrics_summary.json "
                        "fields; KITTI: AP per class, metric and difficulty, R11 and R40)");
    command->add_option("--details", *details,
                        "nuScenes: curves JSON to write (metrics_details.json: recall, precision, "
                        "confidence and TP errors at 101 recall points per class and threshold)");
    command->callback([data, results, format, out, details] {
        EvaluateResults(*data, *results, format->empty() ? data->dataset : *format, *out, *details);
    });
}

}  // namespace frustum3d::cli
