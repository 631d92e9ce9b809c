#pragma once
// What observe, train, eval and experiment share: the detector's options, made from the
// library's table (DetectorOptions: each --name writes one setting of the config schema) with
// --paper, --shared-model and --set; the run's dataset and proposal options; and their reports.

#include <CLI/CLI.hpp>
#include <string>
#include <utility>
#include <vector>

#include "common.hpp"
#include "frustum3d/io/detector_options.hpp"
#include "frustum3d/viz/eval_outputs.hpp"

namespace frustum3d::cli {

/// Defaults come from DetectorConfig{}; with --paper the base is DetectorConfig::Paper(), and the
/// options given change it.
struct DetectorArgs {
    bool paper = false;
    bool shared_model = false;
    std::vector<std::string> settings;  ///< --set PATH=VALUE, applied last

    void Register(CLI::App* command);
    /// The configuration for `classes` (one model per class unless --shared-model), checked by
    /// CheckDetectorConfig before any data is read.
    DetectorConfig ToConfig(int threads, const std::vector<std::string>& classes) const;
    /// Training from an observation store: the assignments of the options given and --set, for
    /// StoreTrainingConfig. Throws CLI::ValidationError for an option of steps 1-3, which ran
    /// when the store was observed.
    std::vector<std::string> StoreSettings() const;

  private:
    struct Named {
        const DetectorOption* option;
        CLI::Option* cli;
        std::string text;
    };
    std::vector<Named> named_;  // one per DetectorOptions(), in order; text is --name's value

    bool Given(const std::string& name) const;
    /// The assignments of the options given, in the table's order.
    std::vector<std::string> GivenAssignments() const;
};

/// Options shared by observe, train, eval and experiment: the dataset, its proposals, the
/// paper's filters and the threads.
struct RunArgs {
    DatasetArgs data;
    ProposalArgs proposals;
    ProposalSourceArgs sources;
    bool paper_filters = false;
    int threads = 0;

    void Register(CLI::App* command);
    /// The run (a proposal source made into `source` when not gt).
    DatasetRun Run(std::unique_ptr<ProposalSource>* source) const;
};

/// The counts of an observed run (and the proposal source's notes) on stderr.
void PrintObserved(const DatasetRun& run, const CollectResult& result, size_t instances);

/// ObserveRun with a progress bar, and its counts (and the proposal source's notes) on stderr.
CollectResult Observe(const DatasetRun& run, const Dataset& dataset, const Detector& detector,
                      const CollectOptions& options = {});

/// Says which classes training skipped (per-class models).
void PrintSkipped(const Detector& detector);

/// The right cluster's share on `set` ("eval", "test").
void PrintClusterChoice(const char* set, const EvalResult& eval);

/// What WriteEvalOutputs wrote, one line each.
void PrintWritten(const WrittenEvalOutputs& written);

}  // namespace frustum3d::cli
