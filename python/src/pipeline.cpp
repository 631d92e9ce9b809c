#include "pipeline.hpp"

#include <stdexcept>
#include <utility>
#include <vector>

#include "frustum3d/core/text.hpp"
#include "frustum3d/core/timer.hpp"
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
    const RunInfo info = InfoOf(run, "");
    record->dataset = info.dataset;
    record->dataroot = info.dataroot;
    record->version = info.version;
    record->split = info.split;
    record->classes = info.classes;
    record->filters = info.filters;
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

}  // namespace frustum3d::python
