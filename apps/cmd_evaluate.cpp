// frustum3d evaluate: a detection results file scored against a dataset's ground truth.

#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include "common.hpp"
#include "frustum3d/io/files.hpp"
#include "frustum3d/workflows/results.hpp"

namespace frustum3d::cli {

std::string EvaluateResults(const DatasetArgs& data, const std::string& results,
                            const std::string& format, const std::string& out,
                            const std::string& details, bool announce) {
    const ResultsEvaluation evaluation =
        EvaluateResultsFile(*data.Open(), results, format.empty() ? data.dataset : format);
    if (!evaluation.filter_note.empty())
        std::fprintf(stderr, "%s\n", evaluation.filter_note.c_str());
    std::printf("%s", evaluation.table.c_str());
    if (!out.empty()) {
        WriteFileAtomic(out, evaluation.summary_json);
        if (announce) std::printf("wrote %s\n", out.c_str());
    }
    if (!details.empty() && !evaluation.details_json.empty()) {
        WriteFileAtomic(details, evaluation.details_json);
        if (announce) std::printf("wrote %s\n", details.c_str());
    }
    return evaluation.table;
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
        EvaluateResults(*data, *results, *format, *out, *details);
    });
}

}  // namespace frustum3d::cli
