#pragma once
// The detector's named options, in one table: each writes one setting of the config schema
// (config_json.hpp) and carries its help text and the values it accepts. The CLI makes its
// --name flags from the table and Python's Detector.train(options={"name": ...}) reads the same
// names; config files and --set reach every setting by its path.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "frustum3d/core/detector/detector_config.hpp"

namespace frustum3d {

struct DetectorOption {
    enum class Group {
        kSegmentation,  ///< steps 1-2: frustum, ground, DBSCAN, split
        kFeatures,      ///< step 3
        kRegression,    ///< step 4: learners, encodings, the box checks
        kModels,        ///< per-class models
    };

    std::string name;  ///< "eps": the CLI's --eps, Python's options={"eps": ...}
    std::string path;  ///< "dbscan/eps": the setting it writes
    std::string help;
    Group group = Group::kSegmentation;
    std::vector<std::string> choices;        ///< the words accepted (empty: any value of the type)
    std::vector<std::string> choice_values;  ///< the JSON each choice writes (empty: the word)
    std::optional<double> min;               ///< numbers: the least value accepted
    std::optional<double> max;               ///< numbers: the greatest value accepted
    bool above_min = false;                  ///< numbers: min itself is refused
    std::string flag_value;                  ///< not empty: a flag, which writes this JSON
    /// Text -> the setting's JSON when it is not the text itself (e.g. a list of names); throws
    /// std::invalid_argument for text it refuses.
    std::string (*to_json)(const std::string& text) = nullptr;

    bool IsFlag() const { return !flag_value.empty(); }
};

/// Every named option, in the order of the CLI's help.
const std::vector<DetectorOption>& DetectorOptions();

/// The option called `name` (without "--"). Throws std::invalid_argument naming the known ones.
const DetectorOption& DetectorOptionNamed(const std::string& name);

/// The "path=json" assignment (WithSettings') that the option given `text` makes (a flag: its
/// flag_value, whatever the text). Throws std::invalid_argument, naming --name, for a word not
/// among the choices or a number outside [min, max]; the setting's type is checked when the
/// assignment is applied.
std::string AssignmentOf(const DetectorOption& option, const std::string& text);

/// The option's value in `config` as a user would write it (for help texts; flags: "").
std::string ValueText(const DetectorOption& option, const DetectorConfig& config);

/// ValueText in DetectorConfig{}, from one JSON of the defaults made once (the CLI's help).
std::string DefaultText(const DetectorOption& option);

/// What the option's value is, for help texts: "INT", "FLOAT", "BOOL" or "TEXT" (the setting's
/// type in the schema; lists and choices are TEXT), with its range ("FLOAT:[0,0.99]",
/// "FLOAT:>0", "INT:>=1"); flags: "".
std::string ValueKind(const DetectorOption& option);

/// `config` with the named options applied in order: (name, text) pairs as the CLI's --name text.
/// Throws std::invalid_argument naming the option for an unknown name or a refused value.
DetectorConfig WithOptions(DetectorConfig config,
                           const std::vector<std::pair<std::string, std::string>>& options);

/// DetectorConfig{} (`paper`: DetectorConfig::Paper()) with the named options given applied
/// (WithOptions) and the object frame's rule: in another frame the front and axis checks are
/// off unless their options are given (CheckDetectorConfig then refuses them), and the front
/// check's growth options (which serve it) are refused with std::invalid_argument.
DetectorConfig ConfigOfOptions(bool paper,
                               const std::vector<std::pair<std::string, std::string>>& given);

/// The title of the group in help texts ("Step 3: features").
std::string GroupTitle(DetectorOption::Group group);

/// Why `text` is refused for the option (empty: it is not): its own rule, then the setting's
/// type against the schema. The message does not name the option.
std::string Refusal(const DetectorOption& option, const std::string& text);

/// Whether training from an observation store may change the setting at `path`: step 4's
/// learners and encodings, the box fit, the 2D-3D constraint, the axis check and the class
/// minimum. Steps 1-3 ran when the store was observed, so everything else is fixed by it.
bool IsTrainingSetting(const std::string& path);

}  // namespace frustum3d
