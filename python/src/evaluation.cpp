// evaluate_nuscenes / evaluate_kitti: `frustum3d evaluate` of a results file, returning the summary
// JSON it writes (--out) as a dict. The scoring is the library's EvaluateResultsFile.

#include <pybind11/stl.h>

#include "binding.hpp"
#include "frustum3d/datasets/dataset_options.hpp"
#include "frustum3d/workflows/results.hpp"

namespace frustum3d::python {
namespace {

// The dataset to score against: a Dataset, or a root folder opened as `evaluate` opens it (no
// annotation filters: the official evaluations need every annotation).
std::shared_ptr<const Dataset> GroundTruthOf(const std::string& name, py::handle dataset,
                                             const DatasetOptions& options, bool options_given) {
    if (py::isinstance<PyDataset>(dataset)) {
        if (options_given) {
            throw py::value_error(
                "version, split, scenes and time_part apply to a dataset root "
                "folder, not to an opened Dataset");
        }
        const auto& d = dataset.cast<const PyDataset&>();
        if (d.name != name) {
            throw py::value_error("evaluate_" + name + " needs a " + name + " dataset, got " +
                                  d.name);
        }
        return d.dataset;
    }
    const std::string root = PathOf(dataset);
    py::gil_scoped_release release;
    return OpenDataset(name, root, options);
}

py::object Score(const std::string& name, py::handle dataset, py::handle results,
                 const DatasetOptions& options, bool options_given, bool return_details) {
    const std::shared_ptr<const Dataset> truth =
        GroundTruthOf(name, dataset, options, options_given);
    const std::string file = PathOf(results);
    ResultsEvaluation evaluation;
    {
        py::gil_scoped_release release;
        evaluation = EvaluateResultsFile(*truth, file, name);
    }
    py::object summary = FromJson(evaluation.summary_json);
    if (!return_details) return summary;
    return py::make_tuple(summary, FromJson(evaluation.details_json));
}

}  // namespace

void BindEvaluation(py::module_& m) {
    m.def(
        "evaluate_nuscenes",
        [](py::handle dataset, py::handle results, py::object version, py::object split,
           py::object scenes, py::object time_part, bool return_details) {
            OptionValues values;  // the CLI's names (DatasetOptionsOf)
            if (!version.is_none()) {
                values["version"] = {CastOf<std::string>(version, "version", "a str")};
            }
            if (!split.is_none()) values["split"] = {CastOf<std::string>(split, "split", "a str")};
            if (!scenes.is_none()) {
                values["scenes"] =
                    CastOf<std::vector<std::string>>(scenes, "scenes", "a list of names");
            }
            if (!time_part.is_none()) {
                values["time-part"] = {CastOf<std::string>(time_part, "time_part", "a str")};
            }
            const DatasetOptions options = DatasetOptionsOf(values);
            const bool given = !values.empty();
            return Score("nuscenes", dataset, results, options, given, return_details);
        },
        py::arg("dataset"), py::arg("results"), py::kw_only(), py::arg("version") = py::none(),
        py::arg("split") = py::none(), py::arg("scenes") = py::none(),
        py::arg("time_part") = py::none(), py::arg("return_details") = false,
        "`frustum3d evaluate --format nuscenes`: scores a detection submission JSON (every sample "
        "of the split) with the official nuScenes detection metrics against `dataset` (a Dataset "
        "opened without annotation filters, or its root folder with version / split / scenes / "
        "time_part). Returns the summary `--out` writes (metrics_summary.json's fields, NaN as "
        "None) and, with return_details, also the curves of `--details`.");
    m.def(
        "evaluate_kitti",
        [](py::handle dataset, py::handle results, py::object split) {
            OptionValues values;
            if (!split.is_none()) values["split"] = {CastOf<std::string>(split, "split", "a str")};
            return Score("kitti", dataset, results, DatasetOptionsOf(values), !values.empty(),
                         false);
        },
        py::arg("dataset"), py::arg("results"), py::kw_only(), py::arg("split") = py::none(),
        "`frustum3d evaluate --format kitti`: scores a folder of KITTI label files with scores "
        "against the dataset's label_2 (a Dataset or its root folder) as the official devkit: "
        "returns the AP summary `--out` writes (R11 and R40, per class, metric and difficulty).");
}

}  // namespace frustum3d::python
