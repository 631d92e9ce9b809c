#pragma once
// What the run API's callers print about a run (run.hpp): the CLI's lines, each ending in a
// newline. Nothing here prints.

#include <string>

#include "frustum3d/workflows/run.hpp"

namespace frustum3d {

/// An observed run's counts, and the proposal source's notes (the CLI's stderr).
std::string DescribeObserved(const DatasetRun& run, const CollectResult& result, size_t instances);

/// The classes training skipped (per-class models), one line each.
std::string DescribeSkipped(const Detector& detector);

/// The right cluster's share on `set` ("eval", "test").
std::string DescribeClusterChoice(const std::string& set, const EvalResult& eval);

/// `eval`'s tables: the paper's Table 1, the breakdown, the learners and the time per object.
std::string EvaluationText(const Evaluation& evaluation, const Detector& detector);

/// `experiment`'s: the test objects left out, the protocol and filters, Tables 1 and 2.
std::string ExperimentText(const Experiment& experiment, const std::string& filters);

/// `train`'s last line: objects, times and the model file written to `out`.
std::string DescribeTraining(const DatasetTraining& trained, const std::string& out);
std::string DescribeTraining(const StoreTraining& trained, size_t stores, const std::string& out);

/// `detect`'s lines (stdout): the outcome's notes, the run (proposals from `source`: "gt",
/// "file", "dnn") with the results written, the tracker's history and the tracks.
std::string DescribeDetected(const DetectOutcome& outcome, const DetectJob& job,
                             const std::string& source);

}  // namespace frustum3d
