#pragma once
// core-internal: integers from the doubles of a loaded model's parameters. Casting a double out
// of the integer's range is undefined behaviour, so a damaged file must be refused first.

#include <limits>
#include <stdexcept>
#include <string>

namespace frustum3d::detail {

/// `value` as the integer type T (int or int32_t). Throws std::invalid_argument naming `what`
/// when it is not a number within T's range.
template <typename T>
T CheckedInteger(double value, const char* what) {
    static_assert(sizeof(T) <= 4, "exact bounds need an integer narrower than a double's mantissa");
    if (!(value >= double(std::numeric_limits<T>::min()) &&
          value <= double(std::numeric_limits<T>::max()))) {
        throw std::invalid_argument(std::string(what) + " " + std::to_string(value) +
                                    " is not an integer in range");
    }
    return T(value);
}

}  // namespace frustum3d::detail
