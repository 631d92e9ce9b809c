#pragma once
// The detector configuration as JSON, in one place: the model file, the metrics JSON and the
// report all use this schema. Every field of DetectorConfig appears, grouped by stage:
//   {"frustum": {...}, "ground": {...}, "dbscan": {...}, "cluster": {...},
//    "features": {"blocks": [...], "pca_components": k, "esf": {...}},
//    "regression": {"centre", "yaw", "threads", "learner": {"kind", "svr", "grid_search", "grid"}}}
// with enum values by their names (config_names.hpp).

#include <string>
#include <vector>

#include "frustum3d/core/detector/detector.hpp"

namespace frustum3d {

/// The configuration as JSON text (2-space indent).
std::string DetectorConfigJson(const DetectorConfig& config);

/// The configuration from JSON text. Every field must be present with the right type; throws
/// std::invalid_argument naming the first missing or malformed one.
DetectorConfig DetectorConfigFromJson(const std::string& text);

/// `config` with settings changed by "path=value" assignments (the CLI's --set, applied in
/// order): the path names a field of the schema above ("ground/local/cell_size"), the value is
/// JSON (2.5, true, [1, 2], "name") or else taken as a string (an enum's name, "local"). Throws
/// std::invalid_argument naming the assignment for no '=', a path that is not a field, a value
/// of another type than the field's, or a value the schema refuses.
DetectorConfig WithSettings(DetectorConfig config, const std::vector<std::string>& assignments);

}  // namespace frustum3d
