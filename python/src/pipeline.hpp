#pragma once
// What the CLI's `train` and `eval` do on a dataset (apps/cmd_pipeline.cpp), on the public
// library API, for the Python module. No pybind11 here: plain C++ the module calls with the GIL
// released.

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "frustum3d/core/detector/detector.hpp"
#include "frustum3d/datasets/dataset.hpp"
#include "frustum3d/io/model_file.hpp"
#include "frustum3d/proposals/proposal.hpp"
#include "frustum3d/workflows/workflows.hpp"

namespace frustum3d::python {

/// A dataset and the options of a run on it, as the CLI's dataset, proposal and filter options.
struct DatasetRun {
    const Dataset* dataset = nullptr;
    std::string name;  ///< "kitti" | "nuscenes"
    std::string root;
    DatasetOptions options;  ///< its classes filter is the run's classes
    GtProposalConfig proposals;
    InstanceFilter filter;
    int threads = 0;  ///< 0 = every core
};

/// `train`: observes every ground-truth object of the run's dataset (only what the fit reads is
/// kept) and fits a detector of `config`; `record` receives the training record the CLI writes.
/// Throws std::invalid_argument without training objects.
Detector TrainOnDataset(const DatasetRun& run, const DetectorConfig& config,
                        TrainingRecord* record);

/// The metrics JSON and the per-object JSON that `eval --out METRICS.json` writes (METRICS.json
/// and METRICS.objects.json), for `model` (its file name, for the record) on the run's dataset.
struct EvalJson {
    std::string metrics;
    std::string objects;
};
EvalJson EvaluateOnDataset(const DatasetRun& run, const Detector& detector,
                           const std::string& model);

/// What `observe --shard K/N` reports.
struct ShardObservation {
    size_t objects = 0;
    int frames = 0;
    int proposals = 0;
    double seconds = 0.0;
};

/// `observe --shard shard/shards --out out`: steps 1-3 of `config` on the ground-truth objects of
/// the run's scenes of that shard, written as an observation store (atomically: a store appears
/// at `out` whole or not at all). `progress(done, total)` follows the frames; when `failure` is
/// not empty once they are done, nothing is written and std::runtime_error says it.
ShardObservation ObserveShard(const DatasetRun& run, const DetectorConfig& config, int shard,
                              int shards, const std::string& out,
                              const std::function<void(size_t, size_t)>& progress = {},
                              const std::string* failure = nullptr);

/// The stores of `dirs` (shards) merged into one, written to `out` (atomically); returns its
/// object count. Throws DatasetError naming the folders when they do not merge.
size_t MergeStores(const std::vector<std::string>& dirs, const std::string& out);

/// `train --observations dirs`: the stores merged, the detector of their configuration with
/// `settings` ("path=value", step 4's only, as the CLI's --set) trained on their samples and
/// written to `out`.
struct StoreTraining {
    DetectorConfig config;  ///< what was trained
    size_t objects = 0;
    double read_s = 0.0, seconds = 0.0, features_s = 0.0, regression_s = 0.0;
    std::vector<SkippedClass> skipped;
};
/// The configuration a store trains with: its own with step 4's `settings` laid over (throws
/// std::invalid_argument naming a setting of steps 1-3) and `threads`.
DetectorConfig StoreTrainingConfig(const DetectorConfig& store,
                                   const std::vector<std::string>& settings, int threads);
StoreTraining TrainOnStores(const std::vector<std::string>& dirs,
                            const std::vector<std::string>& settings, int threads,
                            const std::string& out);

}  // namespace frustum3d::python
