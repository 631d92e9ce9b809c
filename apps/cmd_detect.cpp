// frustum3d detect: a trained model on every frame of a dataset, written in the dataset's
// official results format (the run API's DetectOnDataset, workflows/run.hpp).

#include <cstdio>

#include "common.hpp"
#include "frustum3d/io/model_file.hpp"
#include "frustum3d/viz/eval_outputs.hpp"
#include "frustum3d/workflows/run_options.hpp"
#include "frustum3d/workflows/run_text.hpp"

namespace frustum3d::cli {

void RegisterDetect(CLI::App* app) {
    auto* command = app->add_subcommand(
        "detect",
        "Detect 3D boxes on every frame of a dataset from 2D proposals (ground truth, a detection "
        "file or a built-in 2D detector) and write them as official results");
    auto data = std::make_shared<DatasetFlags>();
    auto model = std::make_shared<std::string>();
    auto flags = std::make_shared<OptionFlags>();
    data->RegisterDataset(command, {});
    command->add_option("--model", *model, "Model file from train")->required();
    data->RegisterSources(command, "");
    flags->Add(command, DetectOptionTable());
    command->callback([=] {
        TrainingRecord record;
        const Detector detector = LoadModel(*model, &record);
        const DetectJob job = DetectJobOf(flags->Values());
        std::unique_ptr<ProposalSource> source;
        DatasetRun run = data->Run(&source, true);
        run.options = WithModelClasses(run.options, record);
        CheckDetectJob(run, job);
        ProgressBar bar("detecting");
        const DetectOutcome outcome = DetectOnDataset(run, detector, *source, job, bar.Callback());
        const std::string proposals = TextOf(data->flags.Values(), "proposals", "gt");
        std::printf("%s", DescribeDetected(outcome, job, proposals).c_str());
        for (const std::string& line : source->SkippedSummary()) {
            std::fprintf(stderr, "%s\n", line.c_str());
        }
        const std::string source_times = source->TimesSummary();
        if (!source_times.empty()) std::printf("%s\n", source_times.c_str());
        if (job.report.empty()) return;
        const ResultsEvaluation evaluation =
            WriteDetectReport(run, outcome, detector, job.out, job.report);
        if (!evaluation.filter_note.empty()) {
            std::fprintf(stderr, "%s\n", evaluation.filter_note.c_str());
        }
        std::printf("%s", evaluation.table.c_str());
        std::printf("wrote the report %s/index.html (with the evaluation's summary JSON)\n",
                    job.report.c_str());
    });
}

}  // namespace frustum3d::cli
