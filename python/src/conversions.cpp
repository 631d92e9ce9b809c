// numpy and Python values <-> the library's types, with the checks that make bad input a clear
// Python exception instead of a wrong answer.

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "binding.hpp"
#include "frustum3d/datasets/frame.hpp"

namespace frustum3d::python {
namespace {

std::string ShapeOf(const py::array& a) {
    std::string out = "(";
    for (py::ssize_t d = 0; d < a.ndim(); ++d) {
        out += (d > 0 ? ", " : "") + std::to_string(a.shape(d));
    }
    return out + (a.ndim() == 1 ? ",)" : ")");
}

std::string DtypeOf(const py::array& a) { return py::str(a.dtype()).cast<std::string>(); }

py::array AsArray(py::handle value) { return py::module_::import("numpy").attr("asarray")(value); }

// Numbers of any real dtype (bool, complex, strings and objects are refused), as given.
py::array RealArrayOf(py::handle value, const char* what) {
    const py::array a = AsArray(value);
    const char kind = a.dtype().kind();
    if (kind != 'f' && kind != 'i' && kind != 'u') {
        throw py::type_error(std::string(what) + ": expected real numbers, got dtype " +
                             DtypeOf(a));
    }
    return a;
}

// `a` (of a real dtype, its shape checked) as C-contiguous float64. Converted by the constructor,
// not ensure(): a failed copy (MemoryError for a huge broadcast array) is raised, not a null array.
py::array_t<double, py::array::c_style> DoublesOf(const py::array& a) {
    return py::array_t<double, py::array::c_style | py::array::forcecast>(a);
}

// The frame whose points `a` views in place (Frame.points), or null.
const Frame* ViewedFrame(const py::array& a) {
    const py::handle base = a.base();
    if (!base || !py::isinstance<Frame>(base)) return nullptr;
    const Frame& frame = base.cast<const Frame&>();
    const bool whole = a.data() == frame.points.data() && a.shape(0) == frame.points.cols() &&
                       a.shape(1) == 3 && a.strides(0) == 3 * py::ssize_t(sizeof(float)) &&
                       a.strides(1) == py::ssize_t(sizeof(float));
    return whole ? &frame : nullptr;
}

void CheckFinite(const PointsView& points, const char* what) {
    if (points.allFinite()) return;
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
        if (!points.col(i).allFinite()) {
            throw py::value_error(std::string(what) + ": point " + std::to_string(i) +
                                  " is not finite (x, y, z = " + std::to_string(points(0, i)) +
                                  ", " + std::to_string(points(1, i)) + ", " +
                                  std::to_string(points(2, i)) + ")");
        }
    }
}

}  // namespace

std::string PathOf(py::handle path) {
    return py::module_::import("os").attr("fspath")(path).cast<std::string>();
}

py::object FromJson(const std::string& text) {
    return py::module_::import("json").attr("loads")(py::str(text));
}

std::string ToJson(py::handle value) {
    return py::module_::import("json")
        .attr("dumps")(value, py::arg("allow_nan") = false)
        .cast<std::string>();
}

PointsView PointsOf(py::handle value, Points* storage, const char* what) {
    if (!py::isinstance<py::array>(value)) {
        throw py::type_error(std::string(what) +
                             ": expected a numpy float32 array of shape (N, 3+), got " +
                             py::str(py::type::of(value).attr("__name__")).cast<std::string>());
    }
    const auto a = py::reinterpret_borrow<py::array>(value);
    if (!py::isinstance<py::array_t<float>>(a)) {
        throw py::type_error(std::string(what) + ": expected dtype float32, got " + DtypeOf(a) +
                             " (convert with .astype(numpy.float32))");
    }
    if (a.ndim() != 2 || a.shape(1) < 3) {
        throw py::value_error(std::string(what) +
                              ": expected shape (N, 3+) with x, y, z first, got " + ShapeOf(a));
    }
    if (a.shape(0) > std::numeric_limits<int>::max()) {
        throw py::value_error(std::string(what) + ": " + std::to_string(a.shape(0)) +
                              " points, more than the 2^31 - 1 that point indices hold");
    }
    if (const Frame* frame = ViewedFrame(a)) return frame->points;  // validated when loaded
    constexpr py::ssize_t kFloat = sizeof(float);
    const bool misaligned = reinterpret_cast<std::uintptr_t>(a.data()) % alignof(float) != 0;
    if (misaligned || a.strides(0) < 0 || a.strides(1) < 0 || a.strides(0) % kFloat ||
        a.strides(1) % kFloat) {
        // Reversed or byte-offset views: one contiguous copy of the x, y, z columns first. A copy
        // always (numpy.array), not ascontiguousarray, which returns a one-row array as it is,
        // its negative stride too, and this would recurse for ever.
        const py::object xyz =
            a[py::make_tuple(py::slice(py::none(), py::none(), py::none()), py::slice(0, 3, 1))];
        const py::object contiguous =
            py::module_::import("numpy").attr("array")(xyz, py::arg("order") = "C");
        *storage = PointsOf(contiguous, storage, what);  // a view of `contiguous`, which dies here
        return *storage;
    }
    // Point i, coordinate r is at data[i * stride0 + r * stride1]: a 3 x N column-major block
    // with outer stride stride0 and inner stride stride1. With stride1 = 1 (any C-contiguous
    // (N, 3+) array) that is the view's own layout, used in place, unless every row is the same
    // floats (stride0 = 0, a broadcast point), which Eigen::Ref would read as stride 3.
    const auto* data = static_cast<const float*>(a.data());
    const Eigen::Index n = a.shape(0), outer = a.strides(0) / kFloat, inner = a.strides(1) / kFloat;
    if (inner == 1 && (outer != 0 || n <= 1)) {
        const Eigen::Map<const Points, Eigen::Unaligned, Eigen::OuterStride<>> in_place(
            data, 3, n, Eigen::OuterStride<>(outer));
        CheckFinite(in_place, what);
        return in_place;
    }
    using Stride = Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic>;
    *storage = Eigen::Map<const Points, Eigen::Unaligned, Stride>(data, 3, n, Stride(outer, inner));
    CheckFinite(*storage, what);
    return *storage;
}

Eigen::MatrixXd MatrixOf(py::handle value, int rows, int cols, const char* what,
                         bool require_finite) {
    const py::array given = RealArrayOf(value, what);
    // [] (or (0, cols)) for no rows; (3, 0) is not, and neither is (0, cols + 1).
    const bool none =
        given.size() == 0 && (given.ndim() == 1 || (given.ndim() == 2 && given.shape(1) == cols));
    if (rows < 0 && none) return Eigen::MatrixXd(0, cols);
    if (given.ndim() != 2 || (rows >= 0 && given.shape(0) != rows) || given.shape(1) != cols) {
        throw py::value_error(std::string(what) + ": expected shape (" +
                              (rows >= 0 ? std::to_string(rows) : std::string("M")) + ", " +
                              std::to_string(cols) + "), got " + ShapeOf(given));
    }
    const auto a = DoublesOf(given);
    const Eigen::MatrixXd m =
        Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
            a.data(), a.shape(0), a.shape(1));
    for (Eigen::Index r = 0; r < m.rows() && require_finite; ++r) {
        if (!m.row(r).allFinite()) {
            throw py::value_error(std::string(what) + ": row " + std::to_string(r) +
                                  " is not finite");
        }
    }
    return m;
}

Eigen::VectorXd VectorOf(py::handle value, py::ssize_t n, const char* what) {
    const py::array given = RealArrayOf(value, what);
    if (given.ndim() != 1 || given.shape(0) != n) {
        throw py::value_error(std::string(what) + ": expected shape (" + std::to_string(n) +
                              ",), one per box, got " + ShapeOf(given));
    }
    const auto a = DoublesOf(given);
    const Eigen::VectorXd v = Eigen::Map<const Eigen::VectorXd>(a.data(), n);
    for (py::ssize_t i = 0; i < n; ++i) {
        if (!std::isfinite(v[i])) {
            throw py::value_error(std::string(what) + ": value " + std::to_string(i) +
                                  " is not finite");
        }
    }
    return v;
}

std::vector<int> IndicesOf(py::handle value, py::ssize_t n, const char* what) {
    const py::array a = AsArray(value);
    const char kind = a.dtype().kind();
    if (kind != 'i' && kind != 'u') {
        throw py::type_error(std::string(what) + ": expected integers, got dtype " + DtypeOf(a));
    }
    if (a.ndim() != 1 || a.shape(0) != n) {
        throw py::value_error(std::string(what) + ": expected shape (" + std::to_string(n) +
                              ",), one per box, got " + ShapeOf(a));
    }
    const py::array_t<long long, py::array::c_style | py::array::forcecast> ints(a);
    std::vector<int> out(static_cast<size_t>(n));
    for (py::ssize_t i = 0; i < n; ++i) {
        const long long v = ints.at(i);
        if (v < 0 || v > 1 << 30) {
            throw py::value_error(std::string(what) + ": index " + std::to_string(v) +
                                  " out of range");
        }
        out[size_t(i)] = int(v);
    }
    return out;
}

Transform TransformOf(py::handle value, const char* what) {
    const Eigen::MatrixXd m = MatrixOf(value, 4, 4, what);
    if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) {
        throw py::value_error(std::string(what) +
                              ": the last row of a 4x4 transform must be 0 0 0 1");
    }
    Transform t;
    t.matrix() = m;
    return t;
}

py::array_t<double> ToNumpy(const Eigen::MatrixXd& matrix) {
    py::array_t<double> out({matrix.rows(), matrix.cols()});
    auto view = out.mutable_unchecked<2>();
    for (Eigen::Index r = 0; r < matrix.rows(); ++r) {
        for (Eigen::Index c = 0; c < matrix.cols(); ++c) view(r, c) = matrix(r, c);
    }
    return out;
}

py::array_t<double> ToNumpy(const std::vector<double>& values) {
    return py::array_t<double>(py::ssize_t(values.size()), values.data());
}

py::array_t<double> ToNumpy(const Transform& transform) {
    return ToNumpy(Eigen::MatrixXd(transform.matrix()));
}

py::array_t<int> ToNumpy(std::vector<int>&& values) {
    auto* owned = new std::vector<int>(std::move(values));
    const py::capsule owner(owned, [](void* p) { delete static_cast<std::vector<int>*>(p); });
    return py::array_t<int>(py::ssize_t(owned->size()), owned->data(), owner);
}

py::array_t<double> BoxesToNumpy(const std::vector<Box3D>& boxes) {
    py::array_t<double> out({py::ssize_t(boxes.size()), py::ssize_t(7)});
    auto view = out.mutable_unchecked<2>();
    for (size_t i = 0; i < boxes.size(); ++i) {
        const Box3D& b = boxes[i];
        const double row[7] = {b.center.x(), b.center.y(), b.center.z(), b.l, b.w, b.h, b.yaw};
        for (py::ssize_t c = 0; c < 7; ++c) view(py::ssize_t(i), c) = row[c];
    }
    return out;
}

std::vector<std::string> ClassesOf(py::handle classes, size_t n) {
    if (classes.is_none()) return std::vector<std::string>(n);
    if (py::isinstance<py::str>(classes)) {
        return std::vector<std::string>(n, classes.cast<std::string>());
    }
    std::vector<std::string> out;
    for (const py::handle c : py::iter(classes)) {
        if (!py::isinstance<py::str>(c)) throw py::type_error("classes: expected strings");
        if (out.size() == n) {  // read no further: the iterable may not end
            throw py::value_error("classes: expected " + std::to_string(n) +
                                  " names, one per box, got more");
        }
        out.push_back(c.cast<std::string>());
    }
    if (out.size() != n) {
        throw py::value_error("classes: expected " + std::to_string(n) +
                              " names, one per box, got " + std::to_string(out.size()));
    }
    return out;
}

}  // namespace frustum3d::python
