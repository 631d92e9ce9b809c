#pragma once
// JSON values the project writes everywhere (nlohmann::ordered_json keeps the written order).

#include <cmath>
#include <nlohmann/json.hpp>

namespace frustum3d {

/// A number, or null for NaN and infinities: JSON has neither (an empty set's mean, an AP the
/// devkit leaves undefined).
inline nlohmann::ordered_json JsonNumber(double value) {
    return std::isfinite(value) ? nlohmann::ordered_json(value) : nlohmann::ordered_json(nullptr);
}

}  // namespace frustum3d
