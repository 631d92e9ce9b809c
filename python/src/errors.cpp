// The library's errors as Python exceptions, with the CLI's messages. std::invalid_argument is
// pybind11's ValueError and other std::exceptions its RuntimeError; DatasetError (a file and its
// problem) becomes frustum3d.DatasetError, a RuntimeError, or, when the named file does not exist,
// frustum3d.MissingFileError, which is both a DatasetError and a FileNotFoundError.

#include "frustum3d/io/errors.hpp"

#include <filesystem>
#include <system_error>

#include "binding.hpp"

namespace frustum3d::python {

void BindErrors(py::module_& m) {
    // Created once and kept for the interpreter's life (the module holds them too).
    static PyObject* dataset_error = PyErr_NewExceptionWithDoc(
        "frustum3d.DatasetError",
        "A dataset, model or results file is missing or damaged; the message starts with its path.",
        PyExc_RuntimeError, nullptr);
    static PyObject* missing_error = [] {
        const py::tuple bases =
            py::make_tuple(py::handle(dataset_error), py::handle(PyExc_FileNotFoundError));
        return PyErr_NewExceptionWithDoc("frustum3d.MissingFileError",
                                         "A DatasetError for a file or folder that does not exist.",
                                         bases.ptr(), nullptr);
    }();
    if (dataset_error == nullptr || missing_error == nullptr) throw py::error_already_set();
    m.attr("DatasetError") = py::handle(dataset_error);
    m.attr("MissingFileError") = py::handle(missing_error);
    py::register_exception_translator([](std::exception_ptr error) {
        try {
            if (error) std::rethrow_exception(error);
        } catch (const DatasetError& e) {
            std::error_code ignored;
            const bool missing = !e.path().empty() && !std::filesystem::exists(e.path(), ignored);
            PyErr_SetString(missing ? missing_error : dataset_error, e.what());
        }
    });
}

}  // namespace frustum3d::python
