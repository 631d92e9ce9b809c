// frustum3d observe | train | eval: the paper's pipeline on a dataset (the run API's calls,
// workflows/run.hpp, with what they report printed).

#include <cstdio>

#include "frustum3d/io/model_file.hpp"
#include "frustum3d/io/observation_store.hpp"
#include "frustum3d/viz/eval_outputs.hpp"
#include "frustum3d/workflows/run_options.hpp"
#include "frustum3d/workflows/run_text.hpp"
#include "run_args.hpp"

namespace frustum3d::cli {
namespace {

void RegisterObserve(CLI::App* app) {
    auto* command = app->add_subcommand(
        "observe",
        "Run steps 1-3 (frustum, ground, DBSCAN, cluster cues, features) on a dataset's objects "
        "once and write them as an observation store (.npy arrays + index.json) for train "
        "--observations; --shard K/N observes scene shard K of N (0-based), for N separate "
        "processes or machines");
    auto args = std::make_shared<RunArgs>();
    auto detector_args = std::make_shared<DetectorArgs>();
    args->Register(command);
    detector_args->Register(command);
    args->data.flags.Add(command, ObserveOptionTable());
    command->callback([args, detector_args] {
        const OptionValues values = args->data.flags.Values();
        const std::string shard = TextOf(values, "shard", "0/1"), out = TextOf(values, "out");
        const auto k_n = ShardOf(shard);
        if (!k_n)
            throw CLI::ValidationError("--shard", "'" + shard + "': expected K/N with 0 <= K < N");
        const auto [k, n] = *k_n;
        std::unique_ptr<ProposalSource> source;
        const DatasetRun run = args->Run(&source);
        const auto dataset = OpenDataset(run);
        ProgressBar bar("observing frames");
        const DetectorConfig config =
            detector_args->ToConfig(run.threads, run.options.filter.classes);
        const ShardObservation observed = ObserveShard(run, *dataset, config, k, n, bar.Callback());
        const ObservationStore& store = observed.store;
        std::fputs(DescribeObserved(run, observed.observed, store.objects.size()).c_str(), stderr);
        WriteObservationStore(out, store);
        std::printf("observed %zu objects of %d frames (shard %d/%d); wrote %s\n",
                    store.objects.size(), observed.observed.frames, k, n, out.c_str());
    });
}

void RegisterTrain(CLI::App* app) {
    auto* command =
        app->add_subcommand("train",
                            "Train a detector on a dataset's objects (ground-truth proposals, or "
                            "detector proposals matched to the ground truth), or on observation "
                            "stores");
    auto args = std::make_shared<RunArgs>();
    auto detector_args = std::make_shared<DetectorArgs>();
    args->Register(command);
    detector_args->Register(command);
    args->data.flags.Add(command, TrainOptionTable());
    for (const char* name : {"--dataset", "--dataroot"}) {
        command->get_option(name)->required(false)->excludes("--observations");
    }
    command->callback([args, detector_args] {
        const OptionValues values = args->data.flags.Values();
        const std::string out = TextOf(values, "out");
        const std::vector<std::string> stores = ListOf(values, "observations");
        if (!stores.empty()) {
            const int threads = int(IntOf(values, "threads", 0));
            const StoreTraining trained =
                TrainOnStores(stores, detector_args->StoreSettings(), threads);
            std::printf("%s", DescribeSkipped(trained.detector).c_str());
            SaveModel(out, trained.detector, trained.record);
            std::printf("%s", DescribeTraining(trained, stores.size(), out).c_str());
            return;
        }
        if (!Given(values, "dataset") || !Given(values, "dataroot")) {
            throw CLI::RequiredError("--dataset and --dataroot (or --observations)");
        }
        std::unique_ptr<ProposalSource> source;
        const DatasetRun run = args->Run(&source);
        const auto dataset = OpenDataset(run);
        const DetectorConfig config =
            detector_args->ToConfig(run.threads, run.options.filter.classes);
        ProgressBar bar("observing frames");
        const DatasetTraining trained = TrainOnDataset(run, *dataset, config, bar.Callback());
        const size_t instances = size_t(trained.record.instances);
        std::fputs(DescribeObserved(run, trained.observed, instances).c_str(), stderr);
        std::printf("%s", DescribeSkipped(trained.detector).c_str());
        SaveModel(out, trained.detector, trained.record);
        std::printf("%s", DescribeTraining(trained, out).c_str());
    });
}

void RegisterEval(CLI::App* app) {
    auto* command = app->add_subcommand("eval",
                                        "Evaluate a model on a dataset's objects with the paper's "
                                        "metrics (R², IoU, ATE, ASE, AOE, times)");
    auto args = std::make_shared<RunArgs>();
    args->Register(command);
    args->data.flags.Add(command, EvalOptionTable());
    command->callback([args] {
        const OptionValues values = args->data.flags.Values();
        const std::string model = TextOf(values, "model");
        const Detector detector = LoadModel(model);
        std::unique_ptr<ProposalSource> source;
        const DatasetRun run = args->Run(&source);
        const auto dataset = OpenDataset(run);
        ProgressBar bar("observing frames");
        const Evaluation evaluation = EvaluateOnDataset(run, *dataset, detector, bar.Callback());
        std::fputs(DescribeObserved(run, evaluation.observed, evaluation.objects.size()).c_str(),
                   stderr);
        std::printf("%s", EvaluationText(evaluation, detector).c_str());
        std::printf("%s", DescribeClusterChoice("eval", evaluation.eval).c_str());
        RunInfo info = InfoOf(run, "eval");
        info.model = model;
        const EvalOutputs outputs{TextOf(values, "out"), TextOf(values, "report")};
        std::printf("%s", DescribeWritten(WriteEvalOutputs(outputs, info, evaluation.eval, detector,
                                                           *dataset, evaluation.objects))
                              .c_str());
    });
}

}  // namespace

void RegisterExperiment(CLI::App* app);

void RegisterPipeline(CLI::App* app) {
    RegisterObserve(app);
    RegisterTrain(app);
    RegisterEval(app);
    RegisterExperiment(app);
}

}  // namespace frustum3d::cli
