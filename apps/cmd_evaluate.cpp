// frustum3d evaluate: a detection results file scored against a dataset's ground truth.

#include <cstdio>

#include "common.hpp"
#include "frustum3d/datasets/dataset_options.hpp"
#include "frustum3d/workflows/results.hpp"
#include "frustum3d/workflows/run_options.hpp"

namespace frustum3d::cli {

void RegisterEvaluate(CLI::App* app) {
    auto* command = app->add_subcommand(
        "evaluate",
        "Score a detection results file against a dataset's ground truth: the nuScenes detection "
        "metrics (mAP, ATE, ASE, AOE, AVE, AAE, NDS; config detection_cvpr_2019) or KITTI AP "
        "(2D, BEV, 3D, AOS; R11 and R40) as the official devkits compute them");
    auto flags = std::make_shared<OptionFlags>();
    flags->Add(command, DatasetOptionTable(/*with_filters=*/false));
    flags->Add(command, EvaluateOptionTable());
    command->callback([flags] {
        const OptionValues values = flags->Values();
        const std::string out = TextOf(values, "out"), details = TextOf(values, "details");
        const ResultsEvaluation evaluation =
            EvaluateResultsTo(*OpenDatasetOf(values), TextOf(values, "results"),
                              TextOf(values, "format"), out, details);
        if (!evaluation.filter_note.empty()) {
            std::fprintf(stderr, "%s\n", evaluation.filter_note.c_str());
        }
        std::printf("%s", evaluation.table.c_str());
        if (!out.empty()) std::printf("wrote %s\n", out.c_str());
        if (!details.empty() && !evaluation.details_json.empty()) {
            std::printf("wrote %s\n", details.c_str());
        }
    });
}

}  // namespace frustum3d::cli
