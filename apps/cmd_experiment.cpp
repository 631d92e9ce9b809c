// frustum3d experiment: train and test on one dataset, split by the paper's protocol, by time or
// by scene (the run API's RunExperiment, workflows/run.hpp).

#include <cstdio>

#include "frustum3d/viz/eval_outputs.hpp"
#include "frustum3d/workflows/run_options.hpp"
#include "frustum3d/workflows/run_text.hpp"
#include "run_args.hpp"

namespace frustum3d::cli {

void RegisterExperiment(CLI::App* app) {
    auto* command = app->add_subcommand(
        "experiment",
        "Train and test on one dataset: the paper's protocol, split by time or by scene");
    auto args = std::make_shared<RunArgs>();
    auto detector_args = std::make_shared<DetectorArgs>();
    args->Register(command);
    detector_args->Register(command);
    args->data.flags.Add(command, ExperimentOptionTable());
    command->callback([=] {
        const OptionValues values = args->data.flags.Values();
        const ProtocolConfig protocol = ProtocolConfigOf(values);
        std::unique_ptr<ProposalSource> source;
        const DatasetRun run = args->Run(&source);
        const auto dataset = OpenDataset(run);
        Detector detector(detector_args->ToConfig(run.threads, run.options.filter.classes));
        ProgressBar bar("observing frames");
        const CollectResult collected = ObserveRun(run, *dataset, detector, {}, bar.Callback());
        std::fputs(DescribeObserved(run, collected, collected.objects.size()).c_str(), stderr);
        std::vector<std::string> notes;
        const std::vector<TrainingSample> extra =
            SamplesOfStores(ListOf(values, "also-train"), detector.config(), &notes);
        for (const std::string& note : notes) std::fprintf(stderr, "%s\n", note.c_str());
        const Experiment experiment =
            RunExperiment(*dataset, collected, protocol, extra, &detector);
        std::fprintf(stderr, "protocol %s: %zu train, %zu test objects\n",
                     experiment.protocol.description.c_str(),
                     experiment.protocol.split.train.size(), experiment.protocol.split.test.size());
        std::printf("%s", DescribeSkipped(detector).c_str());
        std::printf("%s", ExperimentText(experiment, run.filter.Describe()).c_str());
        std::printf("%s", LearnerTable(detector).c_str());
        std::printf("%s", DescribeClusterChoice("test", experiment.test).c_str());
        std::printf("fallbacks on test: %d no cluster, %d no points\n", experiment.test.fallbacks,
                    experiment.test.empties);
        const EvalOutputs outputs{TextOf(values, "out"), TextOf(values, "report")};
        const WrittenEvalOutputs written =
            WriteEvalOutputs(outputs, InfoOf(run, experiment.protocol.description), experiment.test,
                             detector, *dataset, experiment.protocol.split.test);
        std::printf("%s", DescribeWritten(written).c_str());
    });
}

}  // namespace frustum3d::cli
