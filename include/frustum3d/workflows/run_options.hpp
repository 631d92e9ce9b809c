#pragma once
// The named options of the run API's commands beyond the dataset's, the proposals' and the
// detector's: the run's threads and filters, `detect`'s, `experiment`'s and `evaluate`'s, each
// once in a table (option_table.hpp) with what they make (a DatasetRun, a DetectJob, a
// ProtocolConfig). The CLI makes its flags from the tables.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "frustum3d/io/option_table.hpp"
#include "frustum3d/workflows/run.hpp"

namespace frustum3d {

/// --paper-filters and --threads (observe, train, eval, experiment).
std::vector<OptionSpec> RunOptionTable();

/// The run of the dataset's, the ground-truth proposals' and RunOptionTable's options given,
/// over `base` (DatasetOptionsOf); no proposal source (detectors2d's ProposalSourceOptionsOf).
DatasetRun DatasetRunOf(const OptionValues& values, DatasetOptions base = {});

/// `observe`'s --shard K/N and --out, `train`'s --out and --observations, `eval`'s --model,
/// --out and --report.
std::vector<OptionSpec> ObserveOptionTable();
std::vector<OptionSpec> TrainOptionTable();
std::vector<OptionSpec> EvalOptionTable();

/// --shard "K/N" (0 <= K < N) as numbers; nullopt for text that is not one.
std::optional<std::pair<int, int>> ShardOf(const std::string& text);

/// --format, --out, --report, --threads, --tracks, step 5's tracking options and --no-merge.
std::vector<OptionSpec> DetectOptionTable();
DetectJob DetectJobOf(const OptionValues& values);

/// --protocol, --seed, --train-fraction, --gap, --validation, --train-scenes, --test-scenes and
/// --also-train, --out and --report (read with ListOf / TextOf).
std::vector<OptionSpec> ExperimentOptionTable();
ProtocolConfig ProtocolConfigOf(const OptionValues& values);

/// `evaluate`'s --results, --format, --out and --details (EvaluateResultsTo's arguments).
std::vector<OptionSpec> EvaluateOptionTable();

}  // namespace frustum3d
