#pragma once
// io-internal: the configuration schema on nlohmann::json values (config_json.hpp has the text
// API).

#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "frustum3d/core/detector/detector.hpp"

namespace frustum3d::detail {

/// `json` as the integer type T. It must be a JSON integer within T's range: nlohmann's get<int>
/// of 1e308 is undefined behaviour and of 2^40 wraps. Throws std::invalid_argument naming
/// `field` otherwise.
template <typename T>
T JsonInteger(const nlohmann::json& json, const std::string& field) {
    using Limits = std::numeric_limits<T>;
    if (json.is_number_unsigned() && json.get<uint64_t>() <= uint64_t(Limits::max())) {
        return T(json.get<uint64_t>());
    }
    if (json.is_number_integer() && !json.is_number_unsigned()) {
        const int64_t value = json.get<int64_t>();
        constexpr bool kWide = uint64_t(Limits::max()) >= uint64_t(INT64_MAX);
        if (value >= int64_t(Limits::min()) && (kWide || value <= int64_t(Limits::max()))) {
            return T(value);
        }
    }
    throw std::invalid_argument(field + " " + json.dump() + " is not an integer from " +
                                std::to_string(Limits::min()) + " to " +
                                std::to_string(Limits::max()));
}

nlohmann::json ConfigToJson(const DetectorConfig& config);
/// Throws std::invalid_argument naming the first missing or malformed field.
DetectorConfig ConfigFromJson(const nlohmann::json& json);

}  // namespace frustum3d::detail
