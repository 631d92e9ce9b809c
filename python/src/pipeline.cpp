#include "pipeline.hpp"

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "frustum3d/core/base/text.hpp"
#include "frustum3d/core/base/timer.hpp"
#include "frustum3d/io/config_json.hpp"
#include "frustum3d/io/errors.hpp"
#include "frustum3d/io/observation_store.hpp"
#include "frustum3d/workflows/report.hpp"

namespace frustum3d::python {
namespace {

// The CLI's RunArgs::Info: split or scene list, classes and filters, as the files record them.
RunInfo InfoOf(const DatasetRun& run, const std::string& protocol) {
    RunInfo info;
    info.dataset = run.name;
    info.dataroot = run.root;
    if (run.name == "nuscenes") info.version = run.options.version;
    info.split =
        !run.options.scenes.empty() ? "scenes:" + Join(run.options.scenes, ",") : run.options.split;
    info.classes = Join(run.options.filter.classes, ",");
    info.filters = run.filter.Describe();
    info.protocol = protocol;
    return info;
}

// The CLI's RecordOf: the run's dataset, split, classes and filters (no instances, no time).
TrainingRecord RecordOf(const DatasetRun& run) {
    const RunInfo info = InfoOf(run, "");
    TrainingRecord record;
    record.dataset = info.dataset;
    record.dataroot = info.dataroot;
    record.version = info.version;
    record.split = info.split;
    record.classes = info.classes;
    record.filters = info.filters;
    return record;
}

ObservationStore ReadAndMerge(const std::vector<std::string>& dirs) {
    std::vector<ObservationStore> stores;
    for (const std::string& dir : dirs) stores.push_back(ReadObservationStore(dir));
    try {
        return MergeObservationStores(std::move(stores));
    } catch (const std::invalid_argument& e) {
        throw DatasetError(Join(dirs, ", "), e.what());
    }
}

}  // namespace

Detector TrainOnDataset(const DatasetRun& run, const DetectorConfig& config,
                        TrainingRecord* record) {
    Detector detector(config);
    CollectOptions options;
    options.samples_only = true;
    CollectResult collected = CollectObjects(*run.dataset, detector, run.proposals, run.filter,
                                             run.threads, {}, {}, options);
    std::vector<TrainingSample> samples;
    samples.reserve(collected.objects.size());
    for (ObjectRecord& o : collected.objects) samples.push_back(std::move(o.sample));
    collected.objects.clear();
    if (samples.empty()) throw std::invalid_argument("training: no training objects");
    const Stopwatch watch;
    detector.Fit(samples);
    *record = RecordOf(run);
    record->instances = int(samples.size());
    record->seconds = watch.Seconds();
    return detector;
}

EvalJson EvaluateOnDataset(const DatasetRun& run, const Detector& detector,
                           const std::string& model) {
    const CollectResult collected =
        CollectObjects(*run.dataset, detector, run.proposals, run.filter, run.threads);
    const auto objects = AllObjects(collected.objects);
    const EvalResult eval = EvaluateDetector(detector, objects, collected.times);
    RunInfo info = InfoOf(run, "eval");
    info.model = model;
    return {MetricsJson(info, eval, detector), ObjectsJson(objects, eval)};
}

ShardObservation ObserveShard(const DatasetRun& run, const DetectorConfig& config, int shard,
                              int shards, const std::string& out,
                              const std::function<void(size_t, size_t)>& progress,
                              const std::string* failure) {
    const Detector detector(config);
    CollectOptions options;
    options.samples_only = true;
    options.shard = shard;
    options.shards = shards;
    CollectResult collected = CollectObjects(*run.dataset, detector, run.proposals, run.filter,
                                             run.threads, progress, {}, options);
    if (failure != nullptr && !failure->empty()) {
        throw std::runtime_error("observe: shard " + std::to_string(shard) + "/" +
                                 std::to_string(shards) + ": " + *failure);
    }
    const ObservationStore store =
        StoreOfObjects(detector.config(), RecordOf(run), shard, shards, &collected.objects);
    WriteObservationStore(out, store);
    return {store.objects.size(), collected.frames, collected.proposals, collected.seconds};
}

size_t MergeStores(const std::vector<std::string>& dirs, const std::string& out) {
    const ObservationStore merged = ReadAndMerge(dirs);
    WriteObservationStore(out, merged);
    return merged.objects.size();
}

DetectorConfig StoreTrainingConfig(const DetectorConfig& store,
                                   const std::vector<std::string>& settings, int threads) {
    for (const std::string& setting : settings) {
        // Step 4's settings only (the CLI's rule for train --observations --set): steps 1-3 ran
        // when the store was observed.
        const bool step4 =
            setting.starts_with("regression/") || setting.starts_with("scorer/learner/") ||
            setting.starts_with("box_fit/") || setting.starts_with("projection_fit/") ||
            setting.starts_with("axis_choice/min_points=") ||
            setting.starts_with("axis_choice/lshape/criterion=") ||
            setting.starts_with("min_class_objects=");
        if (!step4) {
            throw std::invalid_argument("setting " + setting +
                                        " is fixed by the observation store (steps 1-3 ran with "
                                        "it): observe again to change it");
        }
    }
    DetectorConfig config = WithSettings(store, settings);
    config.regression.threads = threads;
    return config;
}

StoreTraining TrainOnStores(const std::vector<std::string>& dirs,
                            const std::vector<std::string>& settings, int threads,
                            const std::string& out) {
    const Stopwatch watch;
    ObservationStore store = ReadAndMerge(dirs);
    StoreTraining result;
    result.read_s = watch.Seconds();
    result.objects = store.samples.size();
    if (store.samples.empty()) throw DatasetError(Join(dirs, ", "), "holds no observed objects");
    Detector detector(StoreTrainingConfig(store.config, settings, threads));
    const Stopwatch fit_watch;
    detector.Fit(store.samples, &result.features_s, &result.regression_s);
    result.seconds = fit_watch.Seconds();
    TrainingRecord record = store.source;
    record.instances = int(store.samples.size());
    record.seconds = result.seconds;
    SaveModel(out, detector, record);
    result.config = detector.config();
    result.skipped = detector.skipped();
    return result;
}

}  // namespace frustum3d::python
