#pragma once
// Shared by the sources of the frustum3d Python module: the Python-side types and the conversions
// between numpy / Python values and the library's types. The binding only converts; every
// computation is the library's.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <string>
#include <vector>

#include "frustum3d/core/detector/detector.hpp"
#include "frustum3d/datasets/dataset.hpp"
#include "frustum3d/io/model_file.hpp"
#include "frustum3d/workflows/run.hpp"

namespace frustum3d::python {

namespace py = pybind11;

/// A dataset as opened, with what opened it: training re-opens it with its classes' filter, as the
/// CLI's --classes filters the dataset it trains on.
struct PyDataset {
    std::string name;
    std::string root;
    DatasetOptions options;
    std::shared_ptr<const Dataset> dataset;
};

/// A detector, how it was trained (written again by save()) and its model file, if any.
struct PyDetector {
    Detector detector;
    TrainingRecord record;
    std::string path;  ///< loaded from or last saved to
};

void BindErrors(py::module_& m);
void BindDatasets(py::module_& m);
void BindDetector(py::module_& m);
void BindEvaluation(py::module_& m);
void BindTracker(py::module_& m);
void BindDistributed(py::module_& m);

// ------------------------------------------------------------------------------ runs

/// The defaults (or the paper's method) with the fields of `config` (a dict in the model file's
/// "config" schema, possibly partial, or None) overlaid; a field the schema lacks is an error.
DetectorConfig ConfigOf(py::handle config, bool paper);

/// A dataset run as the CLI's options make it: the dataset re-opened with `classes` as its
/// annotation filter (the CLI's --classes) when it was opened with another.
struct Run {
    std::shared_ptr<const Dataset> owner;
    DatasetRun run;
};
Run RunOf(const PyDataset& data, const std::vector<std::string>& classes, bool paper_filters,
          bool all_cameras, py::handle min_depth, py::handle near_plane, int threads);
/// The classes a run keeps: those given (a name or a list), else the dataset's filter, else
/// `fallback`.
std::vector<std::string> RunClasses(const PyDataset& data, py::handle classes,
                                    std::vector<std::string> fallback);

// ------------------------------------------------------------------------------ conversions

/// A path argument (str or os.PathLike) as a string.
std::string PathOf(py::handle path);
/// `value` as a T (a number, a str, a list of str: the caller includes pybind11/stl.h for those),
/// else a TypeError naming `what` and `expected` (pybind11's own cast_error is a RuntimeError that
/// names neither).
template <typename T>
T CastOf(py::handle value, const std::string& what, const char* expected) {
    try {
        return value.cast<T>();
    } catch (const py::cast_error&) {
        throw py::type_error(what + ": expected " + expected + ", got " +
                             py::str(py::type::of(value).attr("__name__")).cast<std::string>() +
                             " " + py::repr(value).cast<std::string>().substr(0, 80));
    }
}
/// JSON text as Python values (json.loads), and back (json.dumps).
py::object FromJson(const std::string& text);
std::string ToJson(py::handle value);

/// The x, y, z columns of an (N, >=3) float32 array as a view of the library's 3 x N points.
/// Arrays whose x, y, z of a point are adjacent floats (C-contiguous (N, 3) or (N, 4), a frame's
/// own points, row slices) are used in place; any other layout is copied once into `storage`.
/// The view lives as long as the array and `storage`. Throws TypeError / ValueError naming
/// `what` for another dtype, shape or a non-finite coordinate.
PointsView PointsOf(py::handle array, Points* storage, const char* what = "points");

/// A rows x cols matrix of real numbers (any real dtype, or nested lists; rows < 0: any number
/// of rows, [] for none), finite unless require_finite is false.
Eigen::MatrixXd MatrixOf(py::handle value, int rows, int cols, const char* what,
                         bool require_finite = true);
/// A length-n vector of finite real numbers, and of non-negative integers (integer dtypes only).
Eigen::VectorXd VectorOf(py::handle value, py::ssize_t n, const char* what);
std::vector<int> IndicesOf(py::handle value, py::ssize_t n, const char* what);
/// None (n empty names), one name for all n, or n names; TypeError / ValueError otherwise.
std::vector<std::string> ClassesOf(py::handle classes, size_t n);
/// A 4 x 4 rigid or affine transform (last row 0, 0, 0, 1).
Transform TransformOf(py::handle value, const char* what);

/// Cameras given as Camera objects or dicts {K, T_cam_lidar, width, height | image_size}, one or a
/// list.
std::vector<PinholeCamera> CamerasOf(py::handle cameras);

/// numpy copies of the library's small matrices and vectors.
py::array_t<double> ToNumpy(const Eigen::MatrixXd& matrix);
py::array_t<double> ToNumpy(const std::vector<double>& values);
py::array_t<double> ToNumpy(const Transform& transform);

/// An int vector as a numpy array that owns it (moved, not copied).
py::array_t<int> ToNumpy(std::vector<int>&& values);

/// Boxes as an (M, 7) array [x, y, z, dx, dy, dz, yaw] (OpenPCDet's layout: dx = l along the
/// heading, dy = w across it, dz = h).
py::array_t<double> BoxesToNumpy(const std::vector<Box3D>& boxes);

}  // namespace frustum3d::python
