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

    /// The options given (name, text), in the table's order.
    std::vector<std::pair<std::string, std::string>> GivenOptions() const;
};

/// Options shared by observe, train, eval and experiment: the dataset, its proposals, the
/// paper's filters and the threads.
struct RunArgs {
    DatasetFlags data;

    void Register(CLI::App* command);
    /// The run (a proposal source made into `source` when not gt).
    DatasetRun Run(std::unique_ptr<ProposalSource>* source) const { return data.Run(source); }
};

}  // namespace frustum3d::cli
