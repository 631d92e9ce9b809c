// frustum3d experiment: train and test on one dataset, split by the paper's protocol, by time or
// by scene (the run API's RunExperiment, workflows/run.hpp).

#include <cstdio>

#include "frustum3d/core/base/text.hpp"
#include "frustum3d/viz/eval_outputs.hpp"
#include "frustum3d/workflows/metrics_report.hpp"
#include "run_args.hpp"

namespace frustum3d::cli {
namespace {

struct ExperimentArgs {
    std::string protocol = "paper";
    ProtocolConfig config;
    std::vector<std::string> also_train;
    EvalOutputs outputs;

    void Register(CLI::App* command) {
        command
            ->add_option("--protocol", protocol,
                         "paper: random split of instances (as the paper; the same car may be in "
                         "both sets); time: in every scene the first --train-fraction of the "
                         "samples train, --gap samples are dropped, the rest test; scene: split "
                         "by scene")
            ->check(CLI::IsMember(ProtocolNames()))
            ->capture_default_str();
        command->add_option("--seed", config.seed, "Seed of the paper protocol's random split")
            ->capture_default_str();
        command
            ->add_option("--train-fraction", config.train_fraction,
                         "Paper protocol: share of instances for training; time protocol: share "
                         "of each scene's samples")
            ->check(CLI::Range(0.05, 0.95))
            ->capture_default_str();
        command
            ->add_option("--gap", config.gap,
                         "Time protocol: samples dropped between the training and the test part")
            ->check(CLI::NonNegativeNumber)
            ->capture_default_str();
        command->add_flag("--validation", config.validation,
                          "Time protocol, for choosing settings: split the training part again "
                          "by the same rule and test on its later part (the test part is never "
                          "read)");
        command
            ->add_option("--train-scenes", config.train_scenes, "Scene protocol: training scenes")
            ->delimiter(',');
        command->add_option("--test-scenes", config.test_scenes, "Scene protocol: test scenes")
            ->delimiter(',');
        command->add_option("--also-train", also_train,
                            "Observation stores (`observe --out`) of other datasets whose "
                            "objects join the training part, e.g. another sensor's drive; "
                            "observed with the same steps 1-3 settings");
        command->add_option("--out", outputs.metrics_path,
                            "Metrics JSON of the test set to write (with METRICS.objects.json "
                            "and METRICS.gallery/ beside it, for `report`)");
        command->add_option("--report", outputs.report_dir,
                            "Folder for the HTML report of the test set (index.html) and its "
                            "inputs (replaced as a whole once complete)");
    }
};

void PrintExperiment(const Experiment& experiment, const std::string& filters) {
    for (const auto& [name, count] : experiment.unserved) {
        std::printf("left out of the test set: %d objects of class %s (no trained model)\n", count,
                    name.c_str());
    }
    const EvalResult& test = experiment.test;
    std::printf("protocol: %s\nfilters: %s\n\n", experiment.protocol.description.c_str(),
                filters.c_str());
    std::printf("%s\n", Table1({{"train", &experiment.train}, {"test", &test}}).c_str());
    std::printf("Test set: %s\n", BreakdownTable(test).c_str());
    std::printf("%s", Table2(experiment.protocol.split.train, experiment.times, test).c_str());
}

}  // namespace

void RegisterExperiment(CLI::App* app) {
    auto* command = app->add_subcommand(
        "experiment",
        "Train and test on one dataset: the paper's protocol, split by time or by scene");
    auto args = std::make_shared<RunArgs>();
    auto detector_args = std::make_shared<DetectorArgs>();
    auto experiment_args = std::make_shared<ExperimentArgs>();
    args->Register(command);
    detector_args->Register(command);
    experiment_args->Register(command);
    command->callback([=] {
        ProtocolConfig protocol = experiment_args->config;
        protocol.kind = ProtocolKindOf(experiment_args->protocol);
        std::unique_ptr<ProposalSource> source;
        const DatasetRun run = args->Run(&source);
        const auto dataset = args->data.Open();
        Detector detector(detector_args->ToConfig(args->threads, args->data.classes));
        const CollectResult collected = Observe(run, *dataset, detector);
        std::vector<std::string> notes;
        const std::vector<TrainingSample> extra =
            SamplesOfStores(experiment_args->also_train, detector.config(), &notes);
        for (const std::string& note : notes) std::fprintf(stderr, "%s\n", note.c_str());
        const Experiment experiment =
            RunExperiment(*dataset, collected, protocol, extra, &detector);
        std::fprintf(stderr, "protocol %s: %zu train, %zu test objects\n",
                     experiment.protocol.description.c_str(),
                     experiment.protocol.split.train.size(), experiment.protocol.split.test.size());
        PrintSkipped(detector);
        PrintExperiment(experiment, run.filter.Describe());
        std::printf("%s", LearnerTable(detector).c_str());
        PrintClusterChoice("test", experiment.test);
        std::printf("fallbacks on test: %d no cluster, %d no points\n", experiment.test.fallbacks,
                    experiment.test.empties);
        PrintWritten(WriteEvalOutputs(experiment_args->outputs,
                                      InfoOf(run, experiment.protocol.description), experiment.test,
                                      detector, *dataset, experiment.protocol.split.test));
    });
}

}  // namespace frustum3d::cli
