// frustum3d observe | train | eval: the paper's pipeline on a dataset (the run API's calls,
// workflows/run.hpp, with what they report printed).

#include <cstdio>

#include "frustum3d/io/model_file.hpp"
#include "frustum3d/io/observation_store.hpp"
#include "frustum3d/viz/eval_outputs.hpp"
#include "frustum3d/workflows/metrics_report.hpp"
#include "run_args.hpp"

namespace frustum3d::cli {
namespace {

/// Shard "K/N" (0 <= K < N) as numbers.
std::pair<int, int> ParseShard(const std::string& text) {
    const size_t slash = text.find('/');
    try {
        if (slash == std::string::npos) throw std::invalid_argument("no slash");
        size_t used = 0;
        const int k = std::stoi(text.substr(0, slash), &used);
        if (used != slash) throw std::invalid_argument("K");
        const int n = std::stoi(text.substr(slash + 1), &used);
        if (used != text.size() - slash - 1 || n < 1 || k < 0 || k >= n)
            throw std::invalid_argument("range");
        return {k, n};
    } catch (const std::exception&) {
        throw CLI::ValidationError("--shard", "'" + text + "': expected K/N with 0 <= K < N");
    }
}

void RegisterObserve(CLI::App* app) {
    auto* command = app->add_subcommand(
        "observe",
        "Run steps 1-3 (frustum, ground, DBSCAN, cluster cues, features) on a dataset's objects "
        "once and write them as an observation store (.npy arrays + index.json) for train "
        "--observations; --shard K/N observes scene shard K of N (0-based), for N separate "
        "processes or machines");
    auto args = std::make_shared<RunArgs>();
    auto detector_args = std::make_shared<DetectorArgs>();
    auto out = std::make_shared<std::string>();
    auto shard = std::make_shared<std::string>("0/1");
    args->Register(command);
    detector_args->Register(command);
    command
        ->add_option("--shard", *shard,
                     "Scene shard K/N: scene i (by sorted name) is in shard i mod N")
        ->capture_default_str();
    command->add_option("--out", *out, "Store folder to write (replaced once complete)")
        ->required();
    command->callback([args, detector_args, out, shard] {
        const auto [k, n] = ParseShard(*shard);
        std::unique_ptr<ProposalSource> source;
        const DatasetRun run = args->Run(&source);
        const auto dataset = args->data.Open();
        ProgressBar bar("observing frames");
        const ShardObservation observed =
            ObserveShard(run, *dataset, detector_args->ToConfig(args->threads, args->data.classes),
                         k, n, [&bar](size_t done, size_t total) { bar.Update(done, total); });
        PrintObserved(run, observed.observed, observed.store.objects.size());
        const ObservationStore& store = observed.store;
        WriteObservationStore(*out, store);
        std::printf("observed %zu objects of %d frames (shard %d/%d); wrote %s\n",
                    store.objects.size(), observed.observed.frames, k, n, out->c_str());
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
    auto out = std::make_shared<std::string>();
    auto stores = std::make_shared<std::vector<std::string>>();
    args->Register(command);
    detector_args->Register(command);
    command->add_option("--out", *out, "Model file to write")->required();
    auto* from_stores =
        command
            ->add_option("--observations", *stores,
                         "Train on these observation stores (from observe; shards merge) instead "
                         "of observing a dataset; only step 4's options apply")
            ->check(CLI::ExistingDirectory);
    for (const char* name : {"--dataset", "--dataroot"}) {
        command->get_option(name)->required(false)->excludes(from_stores);
    }
    command->callback([args, detector_args, out, stores] {
        if (!stores->empty()) {
            const StoreTraining trained =
                TrainOnStores(*stores, detector_args->StoreSettings(), args->threads);
            PrintSkipped(trained.detector);
            SaveModel(*out, trained.detector, trained.record);
            std::printf(
                "read %zu observed objects from %zu store(s) in %.2f s; trained in %.2f s "
                "(features %.2f s, %s %.2f s); wrote %s\n",
                trained.objects, stores->size(), trained.read_s, trained.record.seconds,
                trained.features_s, trained.detector.config().regression.learner.kind.c_str(),
                trained.regression_s, out->c_str());
            return;
        }
        if (args->data.dataset.empty() || args->data.dataroot.empty()) {
            throw CLI::RequiredError("--dataset and --dataroot (or --observations)");
        }
        std::unique_ptr<ProposalSource> source;
        const DatasetRun run = args->Run(&source);
        const auto dataset = args->data.Open();
        const DetectorConfig config = detector_args->ToConfig(args->threads, args->data.classes);
        ProgressBar bar("observing frames");
        const DatasetTraining trained = TrainOnDataset(
            run, *dataset, config, [&bar](size_t done, size_t total) { bar.Update(done, total); });
        PrintObserved(run, trained.observed, size_t(trained.record.instances));
        PrintSkipped(trained.detector);
        SaveModel(*out, trained.detector, trained.record);
        std::printf("trained on %d objects in %.2f s (features %.2f s, %s %.2f s); wrote %s\n",
                    trained.record.instances, trained.record.seconds, trained.features_s,
                    trained.detector.config().regression.learner.kind.c_str(), trained.regression_s,
                    out->c_str());
    });
}

void RegisterEval(CLI::App* app) {
    auto* command = app->add_subcommand("eval",
                                        "Evaluate a model on a dataset's objects with the paper's "
                                        "metrics (R², IoU, ATE, ASE, AOE, times)");
    auto args = std::make_shared<RunArgs>();
    auto model = std::make_shared<std::string>();
    auto outputs = std::make_shared<EvalOutputs>();
    args->Register(command);
    command->add_option("--model", *model, "Model file from train")->required();
    command->add_option("--out", outputs->metrics_path,
                        "Metrics JSON to write (with METRICS.objects.json and METRICS.gallery/ "
                        "beside it, for `report`)");
    command->add_option("--report", outputs->report_dir,
                        "Folder for the HTML report (index.html) and its inputs (replaced as a "
                        "whole once complete)");
    command->callback([args, model, outputs] {
        TrainingRecord record;
        const Detector detector = LoadModel(*model, &record);
        std::unique_ptr<ProposalSource> source;
        const DatasetRun run = args->Run(&source);
        const auto dataset = args->data.Open();
        ProgressBar bar("observing frames");
        const Evaluation evaluation =
            EvaluateOnDataset(run, *dataset, detector,
                              [&bar](size_t done, size_t total) { bar.Update(done, total); });
        PrintObserved(run, evaluation.observed, evaluation.objects.size());
        const EvalResult& eval = evaluation.eval;
        const std::vector<const ObjectRecord*>& objects = evaluation.objects;
        std::printf("%s", Table1({{"eval", &eval}}).c_str());
        std::printf("\n%s", BreakdownTable(eval).c_str());
        std::printf("\n%s", LearnerTable(detector).c_str());
        if (objects.empty()) {
            std::printf("\nno objects, so no time per object\n");
        } else {
            std::printf(
                "\nper object: %.3f +- %.3f ms (frustum %.3f, ground %.3f, dbscan %.3f, "
                "features %.3f, regression %.3f); fallbacks: %d no cluster, %d no points\n",
                eval.total.mean, eval.total.std, eval.frustum.mean, eval.ground.mean,
                eval.segmentation.mean, eval.features.mean, eval.regression.mean, eval.fallbacks,
                eval.empties);
        }
        PrintClusterChoice("eval", eval);
        RunInfo info = InfoOf(run, "eval");
        info.model = *model;
        PrintWritten(WriteEvalOutputs(*outputs, info, eval, detector, *dataset, objects));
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
