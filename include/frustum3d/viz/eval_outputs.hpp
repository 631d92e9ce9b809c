#pragma once
// What `eval --out/--report` and `experiment --out/--report` write for one evaluated set: the
// metrics JSON, the per-object records beside it, a gallery of its best, median and worst
// objects and, with a report folder, the HTML report; and `detect --report`'s report.

#include <string>
#include <vector>

#include "frustum3d/workflows/metrics_report.hpp"
#include "frustum3d/workflows/results.hpp"
#include "frustum3d/workflows/run.hpp"
#include "frustum3d/workflows/workflows.hpp"

namespace frustum3d {

struct EvalOutputs {
    std::string metrics_path;  ///< the metrics JSON to write (empty: none beside the report)
    std::string report_dir;    ///< the report folder, replaced whole (empty: no report)
};

/// The paths written (empty when not written), for the caller to report.
struct WrittenEvalOutputs {
    std::string metrics, objects, gallery, report_index;
};

/// Writes `outputs` for `objects` of `dataset` evaluated as `eval` by `detector`. The gallery is
/// rendered once, beside the first metrics file; the report folder appears whole (StagedFolder)
/// or not at all. Throws on a failed write, leaving no partial output under the final names.
WrittenEvalOutputs WriteEvalOutputs(const EvalOutputs& outputs, const RunInfo& info,
                                    const EvalResult& eval, const Detector& detector,
                                    const Dataset& dataset,
                                    const std::vector<const ObjectRecord*>& objects);

/// What was written, one line each ("wrote ...").
std::string DescribeWritten(const WrittenEvalOutputs& written);

/// `detect --report`: the official evaluation of the results file `results` against every
/// annotation of the run's dataset (its filters off) and an HTML report with pictures of the
/// frames, in `dir` (which appears whole or not at all, with the evaluation's summary JSON).
/// Returns the evaluation, for the caller to print its table and note.
ResultsEvaluation WriteDetectReport(const DatasetRun& run, const DetectOutcome& outcome,
                                    const Detector& detector, const std::string& results,
                                    const std::string& dir);

}  // namespace frustum3d
