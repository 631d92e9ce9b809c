#pragma once
// io-internal: the configuration schema on nlohmann::json values (config_json.hpp has the text
// API).

#include <nlohmann/json.hpp>

#include "frustum3d/core/detector.hpp"

namespace frustum3d::detail {

nlohmann::json ConfigToJson(const DetectorConfig& config);
/// Throws std::invalid_argument naming the first missing or malformed field.
DetectorConfig ConfigFromJson(const nlohmann::json& json);

}  // namespace frustum3d::detail
