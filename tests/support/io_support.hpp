#pragma once
// Helpers for the tests of io and the layers above it.

#include <string>

#include "frustum3d/io/errors.hpp"
#include "testing_support.hpp"

namespace frustum3d::testing {

/// The message of the DatasetError `fn` throws (empty when it throws none).
template <typename Fn>
std::string DatasetErrorOf(Fn&& fn) {
    try {
        fn();
    } catch (const DatasetError& e) {
        return e.what();
    }
    return {};
}

}  // namespace frustum3d::testing
