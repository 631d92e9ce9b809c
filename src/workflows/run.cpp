#include "frustum3d/workflows/run.hpp"

#include <iterator>
#include <set>
#include <stdexcept>
#include <utility>

#include "frustum3d/core/base/text.hpp"
#include "frustum3d/core/base/timer.hpp"
#include "frustum3d/io/config_json.hpp"
#include "frustum3d/io/detector_options.hpp"
#include "frustum3d/io/errors.hpp"

namespace frustum3d {
namespace {

// Percent of a fraction, as the descriptions print it.
int Percent(double fraction) { return int(fraction * 100 + 0.5); }

// The path of a "path=value" assignment.
std::string PathOf(const std::string& assignment) {
    return assignment.substr(0, assignment.find('='));
}

}  // namespace

std::unique_ptr<Dataset> OpenDataset(const DatasetRun& run) {
    return OpenDataset(run.name, run.root, run.options);
}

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

TrainingRecord RecordOf(const DatasetRun& run, int instances, double seconds) {
    const RunInfo info = InfoOf(run, "");
    TrainingRecord record;
    record.dataset = info.dataset;
    record.dataroot = info.dataroot;
    record.version = info.version;
    record.split = info.split;
    record.classes = info.classes;
    record.filters = info.filters;
    record.instances = instances;
    record.seconds = seconds;
    return record;
}

ProposalFunction ProposalsOfClasses(const ProposalSource& source,
                                    const std::vector<std::string>& classes) {
    return [&source,
            wanted = std::set<std::string>(classes.begin(), classes.end())](const Frame& frame) {
        std::vector<Proposal> kept;
        for (Proposal& p : source.Propose(frame)) {
            if (wanted.empty() || wanted.count(p.detection_class)) kept.push_back(std::move(p));
        }
        return kept;
    };
}

CollectResult ObserveRun(const DatasetRun& run, const Dataset& dataset, const Detector& detector,
                         const CollectOptions& options,
                         const std::function<void(size_t, size_t)>& progress) {
    ProposalFunction propose;
    if (run.source != nullptr) {
        run.source->CheckDataset(dataset);
        propose = ProposalsOfClasses(*run.source, run.options.filter.classes);
    }
    return CollectObjects(dataset, detector, run.proposals, run.filter, run.threads, progress,
                          propose, options);
}

DatasetTraining TrainOnDataset(const DatasetRun& run, const Dataset& dataset,
                               const DetectorConfig& config,
                               const std::function<void(size_t, size_t)>& progress) {
    DatasetTraining result{Detector(config), {}, {}, 0.0, 0.0};
    CollectOptions options;
    options.samples_only = true;  // no points kept: 10^5+ objects fit
    result.observed = ObserveRun(run, dataset, result.detector, options, progress);
    std::vector<TrainingSample> samples;
    samples.reserve(result.observed.objects.size());
    for (ObjectRecord& o : result.observed.objects) samples.push_back(std::move(o.sample));
    result.observed.objects = {};
    if (samples.empty()) throw std::invalid_argument("training: no training objects");
    const Stopwatch watch;
    result.detector.Fit(samples, &result.features_s, &result.regression_s);
    result.record = RecordOf(run, int(samples.size()), watch.Seconds());
    return result;
}

ShardObservation ObserveShard(const DatasetRun& run, const Dataset& dataset,
                              const DetectorConfig& config, int shard, int shards,
                              const std::function<void(size_t, size_t)>& progress) {
    const Detector detector(config);
    CollectOptions options;
    options.samples_only = true;
    options.shard = shard;
    options.shards = shards;
    ShardObservation result;
    result.observed = ObserveRun(run, dataset, detector, options, progress);
    result.store =
        StoreOfObjects(detector.config(), RecordOf(run), shard, shards, &result.observed.objects);
    return result;
}

Evaluation EvaluateOnDataset(const DatasetRun& run, const Dataset& dataset,
                             const Detector& detector,
                             const std::function<void(size_t, size_t)>& progress) {
    Evaluation result;
    result.observed = ObserveRun(run, dataset, detector, {}, progress);
    result.objects = AllObjects(result.observed.objects);
    result.eval = EvaluateDetector(detector, result.objects, result.observed.times);
    return result;
}

ObservationStore ReadStores(const std::vector<std::string>& dirs) {
    std::vector<ObservationStore> stores;
    for (const std::string& dir : dirs) stores.push_back(ReadObservationStore(dir));
    try {
        return MergeObservationStores(std::move(stores));
    } catch (const std::invalid_argument& e) {
        throw DatasetError(Join(dirs, ", "), e.what());
    }
}

DetectorConfig StoreTrainingConfig(const DetectorConfig& store,
                                   const std::vector<std::string>& settings, int threads) {
    for (const std::string& setting : settings) {
        if (!IsTrainingSetting(PathOf(setting))) {
            throw std::invalid_argument("setting " + setting +
                                        " is fixed by the observation store (steps 1-3 ran with "
                                        "it): observe again to change it");
        }
    }
    DetectorConfig config = WithSettings(store, settings);
    // The axis check reads the outlines, which a store observed with both checks off lacks.
    if (config.axis_choice.min_points > 0 && !KeepsOutlines(store)) {
        throw std::invalid_argument(
            "the axis check (axis_choice/min_points > 0) needs outlines, which this store has "
            "none of (observed with both checks off)");
    }
    config.regression.threads = threads;
    return config;
}

StoreTraining TrainOnStores(const std::vector<std::string>& dirs,
                            const std::vector<std::string>& settings, int threads) {
    const Stopwatch watch;
    ObservationStore store = ReadStores(dirs);
    const double read_s = watch.Seconds();
    if (store.samples.empty()) throw DatasetError(Join(dirs, ", "), "holds no observed objects");
    StoreTraining result{Detector(StoreTrainingConfig(store.config, settings, threads)),
                         store.source,
                         store.samples.size(),
                         read_s,
                         0.0,
                         0.0};
    const Stopwatch fit_watch;
    result.detector.Fit(store.samples, &result.features_s, &result.regression_s);
    result.record.instances = int(store.samples.size());
    result.record.seconds = fit_watch.Seconds();
    return result;
}

std::vector<TrainingSample> SamplesOfStores(const std::vector<std::string>& dirs,
                                            const DetectorConfig& config,
                                            std::vector<std::string>* notes) {
    std::vector<TrainingSample> samples;
    for (const std::string& dir : dirs) {
        ObservationStore store = ReadObservationStore(dir);
        if (!ObservedAlike(store.config, config)) {
            throw DatasetError(dir,
                               "was observed with other steps 1-3 settings than this run's "
                               "(observe it again with the same options)");
        }
        if (notes != nullptr) {
            notes->push_back("also training on " + std::to_string(store.samples.size()) +
                             " objects of " + dir + " (" + store.source.dataroot + ")");
        }
        samples.insert(samples.end(), std::make_move_iterator(store.samples.begin()),
                       std::make_move_iterator(store.samples.end()));
    }
    return samples;
}

std::vector<std::string> ProtocolNames() { return {"paper", "time", "scene"}; }

ProtocolConfig::Kind ProtocolKindOf(const std::string& name) {
    if (name == "paper") return ProtocolConfig::Kind::kPaper;
    if (name == "time") return ProtocolConfig::Kind::kTime;
    if (name == "scene") return ProtocolConfig::Kind::kScene;
    throw std::invalid_argument("protocol '" + name + "': expected one of " +
                                Join(ProtocolNames()));
}

ProtocolSplit SplitByProtocol(const Dataset& dataset, const std::vector<ObjectRecord>& objects,
                              const ProtocolConfig& protocol) {
    using Kind = ProtocolConfig::Kind;
    if (protocol.validation && protocol.kind != Kind::kTime) {
        throw std::invalid_argument("--validation needs --protocol time");
    }
    const int percent = Percent(protocol.train_fraction);
    ProtocolSplit result;
    if (protocol.kind == Kind::kPaper) {
        result.split = SplitRandomly(objects, protocol.train_fraction, protocol.seed);
        result.description = "paper (random " + std::to_string(percent) + "/" +
                             std::to_string(100 - percent) + " split of instances, seed " +
                             std::to_string(protocol.seed) + ")";
    } else if (protocol.kind == Kind::kTime) {
        result.split = SplitByTime(objects, protocol.train_fraction, protocol.gap);
        result.description = "time (first " + std::to_string(percent) +
                             " % of each scene's samples train, " + std::to_string(protocol.gap) +
                             " dropped, the rest test)";
        if (protocol.validation) {
            result.split = SplitByTime(result.split.train, protocol.train_fraction, protocol.gap);
            result.description = "time, validation (" + result.description +
                                 "; its training part split again by the same rule)";
        }
    } else {
        const SceneLists lists =
            ResolveSceneSplit(dataset, protocol.train_scenes, protocol.test_scenes);
        result.split = SplitByScene(objects, lists.train, lists.test);
        result.description =
            "scene (train: " + Join(lists.train, ",") + "; test: " + Join(lists.test, ",") + ")";
    }
    return result;
}

Experiment RunExperiment(const Dataset& dataset, const CollectResult& observed,
                         const ProtocolConfig& protocol, const std::vector<TrainingSample>& extra,
                         Detector* detector) {
    Experiment result;
    result.protocol = SplitByProtocol(dataset, observed.objects, protocol);
    ObjectSplit& split = result.protocol.split;
    result.times = TrainDetector(split.train, extra, detector);
    split.train = ServedObjects(*detector, split.train);
    split.test = ServedObjects(*detector, split.test, &result.unserved);
    result.train = EvaluateDetector(*detector, split.train, observed.times);
    result.test = EvaluateDetector(*detector, split.test, observed.times);
    return result;
}

}  // namespace frustum3d
