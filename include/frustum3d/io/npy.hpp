#pragma once
// NumPy's .npy format (version 1.0, C order, little endian) for the arrays numpy users read
// directly: float64 ('<f8'), int32 ('<i4') and int64 ('<i8').

#include <cstdint>
#include <string>
#include <vector>

namespace frustum3d {

struct NpyArray {
    std::string descr;           ///< '<f8', '<i4' or '<i8'
    std::vector<int64_t> shape;  ///< C order
    std::vector<double> f8;      ///< the values when descr is '<f8'
    std::vector<int64_t> ints;   ///< the values when descr is '<i4' or '<i8'

    int64_t Count() const;  ///< the product of the shape (1 for a scalar)
};

/// The header (magic, version, dictionary, padding) of an array of `descr` and `shape`; the
/// payload follows it: the values in C order, little endian.
std::string NpyHeader(const std::string& descr, const std::vector<int64_t>& shape);

/// The file's bytes for `values` of `shape` (C order). Throws std::invalid_argument when the
/// count does not match the shape.
std::string NpyBytes(const std::vector<double>& values, const std::vector<int64_t>& shape);
/// The same for integers, written as `descr` ('<i4' or '<i8'; int32 values must fit).
std::string NpyBytes(const std::vector<int64_t>& values, const std::vector<int64_t>& shape,
                     const std::string& descr);

/// Parses a .npy file's bytes. Throws DatasetError naming `path` for a bad magic, header, dtype,
/// Fortran order, or a payload shorter or longer than the shape says.
NpyArray ParseNpy(const std::string& bytes, const std::string& path);

}  // namespace frustum3d
