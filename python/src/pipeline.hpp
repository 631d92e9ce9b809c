#pragma once
// What the CLI's `train` and `eval` do on a dataset (apps/cmd_pipeline.cpp), on the public
// library API, for the Python module. No pybind11 here: plain C++ the module calls with the GIL
// released.

#include <string>

#include "frustum3d/core/detector.hpp"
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

}  // namespace frustum3d::python
