#pragma once
// One run API for the CLI (apps/) and the Python module: a dataset run's options in one struct,
// and what `observe`, `train` (from a dataset or from observation stores), `eval`, `experiment`
// and `detect` do with them. Nothing here prints; results carry what the callers report.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "frustum3d/core/detector/detector.hpp"
#include "frustum3d/datasets/dataset.hpp"
#include "frustum3d/io/model_file.hpp"
#include "frustum3d/io/observation_store.hpp"
#include "frustum3d/proposals/proposal.hpp"
#include "frustum3d/proposals/proposal_source.hpp"
#include "frustum3d/workflows/detect.hpp"
#include "frustum3d/workflows/metrics_report.hpp"
#include "frustum3d/workflows/workflows.hpp"

namespace frustum3d {

/// A dataset and how a run reads it: the CLI's dataset, proposal and filter options, Python's
/// open_dataset and train / evaluate arguments.
struct DatasetRun {
    std::string name;        ///< "kitti" | "nuscenes"
    std::string root;        ///< the dataset's folder
    DatasetOptions options;  ///< its filter's classes are the run's classes
    GtProposalConfig proposals;
    InstanceFilter filter;
    int threads = 0;  ///< 0 = every core
    /// Detector proposals (a file, a 2D detector), matched to the ground truth; null: the
    /// ground truth projected into the images. Must outlive the run's calls.
    const ProposalSource* source = nullptr;
};

/// OpenDataset of the run's dataset with its options.
std::unique_ptr<Dataset> OpenDataset(const DatasetRun& run);

/// The run as the metrics JSON records it (`protocol`: "eval", the split's description).
RunInfo InfoOf(const DatasetRun& run, const std::string& protocol);

/// The run as a model file records its training data.
TrainingRecord RecordOf(const DatasetRun& run, int instances = 0, double seconds = 0.0);

/// The proposals of `source` whose class is one of `classes` (all when empty): a model answers
/// only the classes it was trained for. `source` must outlive the function.
ProposalFunction ProposalsOfClasses(const ProposalSource& source,
                                    const std::vector<std::string>& classes);

/// Steps 1-3 on every instance of the run's dataset (CollectObjects with the run's proposals:
/// detector proposals of the run's classes when it has a source).
CollectResult ObserveRun(const DatasetRun& run, const Dataset& dataset, const Detector& detector,
                         const CollectOptions& options = {},
                         const std::function<void(size_t, size_t)>& progress = {});

/// `train`: a detector of `config` fitted on the run's objects (only what the fit reads is kept
/// of each). Throws std::invalid_argument without training objects.
struct DatasetTraining {
    Detector detector;
    TrainingRecord record;   ///< for the model file
    CollectResult observed;  ///< counts and times (no objects)
    double features_s = 0.0, regression_s = 0.0;
};
DatasetTraining TrainOnDataset(const DatasetRun& run, const Dataset& dataset,
                               const DetectorConfig& config,
                               const std::function<void(size_t, size_t)>& progress = {});

/// `observe --shard shard/shards`: steps 1-3 of `config` on the run's objects of the scenes of
/// that shard, as an observation store (for WriteObservationStore).
struct ShardObservation {
    ObservationStore store;
    CollectResult observed;  ///< counts and times (its objects moved into the store)
};
ShardObservation ObserveShard(const DatasetRun& run, const Dataset& dataset,
                              const DetectorConfig& config, int shard, int shards,
                              const std::function<void(size_t, size_t)>& progress = {});

/// `eval`: `detector` on every object of the run, with the metrics against the ground truth.
/// `objects` point into `observed`: move an Evaluation, never copy it.
struct Evaluation {
    CollectResult observed;
    std::vector<const ObjectRecord*> objects;  ///< into observed.objects
    EvalResult eval;
};
Evaluation EvaluateOnDataset(const DatasetRun& run, const Dataset& dataset,
                             const Detector& detector,
                             const std::function<void(size_t, size_t)>& progress = {});

/// The stores of `dirs` (shards, or several datasets observed alike) as one. Throws DatasetError
/// naming the folders when they do not merge.
ObservationStore ReadStores(const std::vector<std::string>& dirs);

/// The configuration a store trains with: its own, with `settings` ("path=value", WithSettings')
/// laid over and `threads`. Only settings of step 4 apply (IsTrainingSetting); others throw
/// std::invalid_argument naming them, as does the axis check on a store without outlines.
DetectorConfig StoreTrainingConfig(const DetectorConfig& store,
                                   const std::vector<std::string>& settings, int threads);

/// `train --observations`: the stores' samples fitted with StoreTrainingConfig.
struct StoreTraining {
    Detector detector;
    TrainingRecord record;  ///< the stores' source, with the count and the fit's time
    size_t objects = 0;
    double read_s = 0.0, features_s = 0.0, regression_s = 0.0;
};
StoreTraining TrainOnStores(const std::vector<std::string>& dirs,
                            const std::vector<std::string>& settings, int threads);

/// Samples of other datasets' stores to train beside a run's objects (`experiment
/// --also-train`): each must have been observed with `config`'s steps 1-3 (ObservedAlike), or
/// DatasetError names it. `notes` receives one line per store.
std::vector<TrainingSample> SamplesOfStores(const std::vector<std::string>& dirs,
                                            const DetectorConfig& config,
                                            std::vector<std::string>* notes);

/// How `experiment` splits the objects into training and test parts.
struct ProtocolConfig {
    enum class Kind { kPaper, kTime, kScene };
    Kind kind = Kind::kPaper;
    uint64_t seed = 0;            ///< paper: the random split's
    double train_fraction = 0.8;  ///< paper: of instances; time: of each scene's samples
    int gap = 5;                  ///< time: samples dropped between the parts
    bool validation = false;      ///< time: split the training part again (test never read)
    std::vector<std::string> train_scenes, test_scenes;  ///< scene (empty: the dataset's split)
};

/// The protocol's name ("paper", "time", "scene") and back; throws std::invalid_argument for
/// another name.
std::vector<std::string> ProtocolNames();
ProtocolConfig::Kind ProtocolKindOf(const std::string& name);

/// The split and its description ("time (first 80 % of each scene's samples train, ...)").
struct ProtocolSplit {
    ObjectSplit split;
    std::string description;
};
ProtocolSplit SplitByProtocol(const Dataset& dataset, const std::vector<ObjectRecord>& objects,
                              const ProtocolConfig& protocol);

/// `experiment` after observing: split, train `detector` on the training part (and `extra`),
/// and evaluate both parts on the classes it serves.
struct Experiment {
    ProtocolSplit protocol;  ///< split.train / split.test: the served objects
    TrainTimes times;
    EvalResult train, test;
    std::map<std::string, int> unserved;  ///< test objects per class without a trained model
};
Experiment RunExperiment(const Dataset& dataset, const CollectResult& observed,
                         const ProtocolConfig& protocol, const std::vector<TrainingSample>& extra,
                         Detector* detector);

/// The classes a model serves ("car,truck" in its record) when `options` names none.
DatasetOptions WithModelClasses(DatasetOptions options, const TrainingRecord& record);

/// `detect`'s settings beyond the dataset and its proposals (run_options.hpp's DetectJobOf).
struct DetectJob {
    DetectRunConfig config;
    std::string format;   ///< "nuscenes" | "kitti"; empty: the dataset's
    std::string out;      ///< the results file (nuscenes) or folder (kitti), written whole
    std::string tracks;   ///< also the tracks as a nuScenes tracking submission (empty: none)
    std::string report;   ///< a report folder (viz/eval_outputs.hpp's WriteDetectReport)
    bool history = true;  ///< a time part's earlier samples run first as the tracker's history
    PastScanOptions past_scans{5, PastScanOptions{}.max_age};  ///< config.scan_velocity's
};

/// The job's results format on the run's dataset. Throws std::invalid_argument, before any data
/// is read, for a format of another dataset, --tracks without nuScenes results or tracking, and
/// --heading-votes without tracking.
std::string CheckDetectJob(const DatasetRun& run, const DetectJob& job);

/// `detect`: `detector` on every frame of the run's dataset (opened with the job's past scans)
/// from `source`'s proposals of the run's classes, tracked as the job says (a time part's tracks
/// start with the scene: with `history`, its earlier samples run first and only the part's are
/// kept), and the results (and tracks) written.
struct DetectOutcome {
    std::unique_ptr<Dataset> dataset;  ///< the dataset detected on
    DetectRunResult run;
    std::string format;              ///< the results' format
    int history_frames = 0;          ///< earlier samples run as the tracker's history
    std::vector<std::string> notes;  ///< for the user (e.g. heading votes without front check)
};
DetectOutcome DetectOnDataset(DatasetRun run, const Detector& detector,
                              const ProposalSource& source, const DetectJob& job,
                              const std::function<void(size_t, size_t)>& progress = {});

}  // namespace frustum3d
