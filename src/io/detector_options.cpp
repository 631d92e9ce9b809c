#include "frustum3d/io/detector_options.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "frustum3d/core/base/text.hpp"
#include "frustum3d/core/detector/config_names.hpp"
#include "frustum3d/core/features/features.hpp"
#include "frustum3d/core/learners/learner.hpp"
#include "frustum3d/io/config_json.hpp"

namespace frustum3d {
namespace {

using Json = nlohmann::json;
using Group = DetectorOption::Group;

std::string FeatureBlocksJson(const std::string& spec) {
    return Json(FeatureBlocksOf(spec)).dump();
}

DetectorOption Value(std::string name, std::string path, Group group, std::string help,
                     std::optional<double> min = std::nullopt,
                     std::optional<double> max = std::nullopt) {
    DetectorOption option;
    option.name = std::move(name);
    option.path = std::move(path);
    option.group = group;
    option.help = std::move(help);
    option.min = min;
    option.max = max;
    return option;
}

DetectorOption Choice(std::string name, std::string path, Group group, std::string help,
                      std::vector<std::string> choices,
                      std::vector<std::string> choice_values = {}) {
    DetectorOption option = Value(std::move(name), std::move(path), group, std::move(help));
    option.choices = std::move(choices);
    option.choice_values = std::move(choice_values);
    return option;
}

DetectorOption Flag(std::string name, std::string path, Group group, std::string help,
                    std::string value) {
    DetectorOption option = Value(std::move(name), std::move(path), group, std::move(help));
    option.flag_value = std::move(value);
    return option;
}

DetectorOption Positive(DetectorOption option) {
    option.min = 0.0;
    option.above_min = true;
    return option;
}

std::vector<DetectorOption> SegmentationOptions() {
    const Group g = Group::kSegmentation;
    return {
        Choice("cluster-rule", "cluster/rule", g, "Which DBSCAN cluster is the object",
               NamesOf(kClusterRuleNames)),
        Choice("fit-cluster", "scorer/fit_on_right_cluster", g,
               "Learned rule, training: fit the box learners on each object's right cluster (the "
               "one holding most of its true box's points) or on the chosen one",
               {"right", "chosen"}, {"true", "false"}),
        Choice("ground", "ground/method", g,
               "Ground removal: ransac = one plane per frame (the paper's); local = that plane, "
               "then a plane per 5 m cell fitted on the lowest points near it (ground that is not "
               "one plane: a raised lot, a hill), heights counting from the ground at the object; "
               "none",
               NamesOf(kGroundMethodNames)),
        Positive(Value("eps", "dbscan/eps", g, "DBSCAN radius [m]")),
        Value("min-samples", "dbscan/min_samples", g,
              "DBSCAN core point neighbours (self included)", 1.0),
        Value("range-adaptive", "dbscan/reference_depth", g,
              "DBSCAN: beyond this depth, min-samples shrinks as 1/depth^2 (point density) [m] "
              "(0 = off)",
              0.0),
        Value("min-samples-far", "dbscan/min_samples_far", g,
              "DBSCAN: the floor of the range-adapted min-samples", 1.0),
        Value("reference-scan-points", "dbscan/reference_scan_points", g,
              "DBSCAN: a scan of fewer points (a sparser LiDAR) scales min-samples by its share "
              "of this many, down to --min-samples-far (0 = off)",
              0.0),
        Value("split-eps-ratio", "split/eps_ratio", g,
              "A cluster too large for one object is segmented again with this share of the "
              "DBSCAN radius (0 = off, the paper)",
              0.0, 0.99),
        Positive(Value(
            "split-growth", "split/max_growth", g,
            "A cluster is too large when its extent along its principal axis passes this many "
            "typical lengths of its class, or across it typical widths")),
    };
}

std::vector<DetectorOption> FeatureOptions() {
    const Group g = Group::kFeatures;
    DetectorOption blocks = Value("features", "features/blocks", g,
                                  "Feature blocks: paper (= esf,statistics) or block names "
                                  "joined by commas (" +
                                      Join(FeatureBlockNames()) + ")");
    blocks.to_json = &FeatureBlocksJson;
    return {
        blocks,
        Value("esf-samples", "features/esf/samples", g, "ESF point triplets per object", 1.0),
        Value("esf-grid", "features/esf/grid", g,
              "ESF occupancy grid: voxels along each side of the object's cube", 2.0, 256.0),
        Value("esf-bins", "features/esf/bins", g, "ESF bins per histogram (10 histograms)", 1.0,
              1024.0),
        Value("grid-cells", "features/grid/cells", g,
              "BEV grid block: cells along each side of the square around the cluster's BEV "
              "centroid",
              1.0, 64.0),
        Positive(
            Value("grid-cell-size", "features/grid/cell_size", g, "BEV grid block: cell side [m]")),
    };
}

std::vector<DetectorOption> BoxCheckOptions() {
    const Group g = Group::kRegression;
    return {
        Value("front-check-points", "front_choice/min_points", g,
              "The learned front check: a vehicle's cluster of at least this many points may turn "
              "its box end for end when its cabin's setbacks, its outline and its place say the "
              "learned heading points backwards (0 = off, as the paper; per-class models with "
              "class settings, the default, check vehicles only: docs/ACCURACY.md)",
              0.0),
        Value("axis-check-points", "axis_choice/min_points", g,
              "The axis check: a vehicle's cluster of at least this many points takes the axis "
              "of one of its bird's-eye-view rectangle's edges instead of the learned one when "
              "boosted trees, from the fit's shape, quality and place, expect it nearer the truth "
              "(0 = off, as the paper; per-class models check vehicles only)",
              0.0),
        Choice("axis-check-criterion", "axis_choice/lshape/criterion", g,
               "The rectangle fit's criterion for --axis-check-points (Zhang et al. 2017): the "
               "smallest area, the points closest to the edges, or the least variance of their "
               "distances to them",
               NamesOf(kLShapeCriterionNames)),
        Value("projection-fit-points", "projection_fit/max_points", g,
              "The 2D-3D box constraint: a cluster of fewer points takes the depth along its ray "
              "at which its box projects onto its 2D box (0 = off, as the paper)",
              0.0),
        Value("front-check-reach", "front_choice/scan_growth/reach", g,
              "The front check reads a cluster the image's border cuts together with the scan "
              "points joined to it beyond the frustum, up to this far from its centroid [m] (0 = "
              "the cluster alone)",
              0.0, 50.0),
        Value("front-check-link", "front_choice/scan_growth/link", g,
              "The longest gap a chain of scan points bridges for --front-check-reach [m]", 0.01,
              5.0),
        Value("front-check-grow-height", "front_choice/scan_growth/min_height", g,
              "Only scan points this far above the ground join --front-check-reach's chains [m]: "
              "a kerb or pavement would link every parked car",
              0.0, 3.0),
        Flag("front-check-grow-all", "front_choice/scan_growth/truncated_only", g,
             "Grow every cluster through the scan for --front-check-reach, not only the cut ones",
             "false"),
        Value("box-fit", "box_fit/min_share", g,
              "Move each box along its viewing ray until it holds this share of its cluster's "
              "points in bird's-eye view (0 = off, the paper's)",
              0.0, 1.0),
        Value("box-fit-margin", "box_fit/margin", g,
              "Grow the box by this much for --box-fit's test [m]", 0.0, 10.0),
    };
}

std::vector<DetectorOption> RegressionOptions() {
    const Group g = Group::kRegression;
    return {
        Choice("centre", "regression/centre", g,
               "Regress the centre absolutely (paper) or from the cluster centroid",
               NamesOf(kCentreNames)),
        Choice("yaw", "regression/yaw", g,
               "Regress yaw as a raw angle (paper), as sin and cos, or as the axis (sin and cos of "
               "twice the angle) with its direction from sin and cos",
               NamesOf(kYawNames)),
        Choice("frame", "frame", g,
               "Describe and regress the object in the LiDAR frame (paper) or in its own frame: "
               "the frustum's ray along +x, heights from the ground",
               NamesOf(kObjectFrameNames)),
        Choice("learner", "regression/learner/kind", g, "Learner of every box target",
               LearnerKinds()),
        Choice("scorer-learner", "scorer/learner/kind", g, "Learner of the cluster scorer",
               LearnerKinds()),
        Positive(Value("C", "regression/learner/svr/C", g, "SVR penalty")),
        Value("epsilon", "regression/learner/svr/epsilon", g, "SVR tube half-width", 0.0),
        Value("gamma", "regression/learner/svr/gamma", g, "RBF gamma (0 = 'scale')", 0.0),
        Flag("grid-search", "regression/learner/grid_search", g,
             "SVR: choose C, epsilon, gamma per target by 5-fold CV", "true"),
        Value("gbdt-rounds", "regression/learner/gbdt/max_rounds", g,
              "GBDT: boosting rounds at most (early stopping on a 15 % fold chooses fewer)", 1.0),
        Value("gbdt-depth", "regression/learner/gbdt/max_depth", g, "GBDT: tree depth", 1.0),
        Positive(Value("gbdt-eta", "regression/learner/gbdt/learning_rate", g,
                       "GBDT: learning rate (shrinkage)")),
    };
}

std::vector<DetectorOption> ModelOptions() {
    const Group g = Group::kModels;
    return {
        Flag("no-class-settings", "class_settings", g,
             "Per-class models: every class with the options' segmentation settings (default: "
             "pedestrians, cycles, cones and barriers get their own)",
             "false"),
        Value("min-class-objects", "min_class_objects", g,
              "Per-class models: a class with fewer training objects is skipped (and reported)",
              1.0),
    };
}

std::vector<DetectorOption> AllOptions() {
    std::vector<DetectorOption> all = SegmentationOptions();
    for (auto part : {FeatureOptions(), RegressionOptions(), BoxCheckOptions(), ModelOptions()}) {
        all.insert(all.end(), part.begin(), part.end());
    }
    return all;
}

// 1 rather than 1.0, 0.99 as 0.99.
std::string NumberText(double value) {
    if (value == std::floor(value) && std::abs(value) < 1e15) return std::to_string(int64_t(value));
    return Json(value).dump();
}

}  // namespace

const std::vector<DetectorOption>& DetectorOptions() {
    static const std::vector<DetectorOption> options = AllOptions();
    return options;
}

const DetectorOption& DetectorOptionNamed(const std::string& name) {
    for (const DetectorOption& option : DetectorOptions()) {
        if (option.name == name) return option;
    }
    std::vector<std::string> names;
    for (const DetectorOption& option : DetectorOptions()) names.push_back(option.name);
    throw std::invalid_argument("no detector option '" + name + "' (the options: " + Join(names) +
                                ")");
}

std::string AssignmentOf(const DetectorOption& option, const std::string& text) {
    const auto fail = [&](const std::string& what) {
        throw std::invalid_argument("--" + option.name + " " + text + ": " + what);
    };
    if (option.IsFlag()) return option.path + "=" + option.flag_value;
    if (!option.choices.empty()) {
        const auto found = std::find(option.choices.begin(), option.choices.end(), text);
        if (found == option.choices.end()) fail("expected one of " + Join(option.choices));
        const size_t index = static_cast<size_t>(found - option.choices.begin());
        const std::string value =
            option.choice_values.empty() ? Json(text).dump() : option.choice_values[index];
        return option.path + "=" + value;
    }
    if (option.to_json != nullptr) {
        try {
            return option.path + "=" + option.to_json(text);
        } catch (const std::invalid_argument& e) {
            fail(e.what());
        }
    }
    if (option.min || option.max) {
        const Json value = Json::parse(text, nullptr, /*allow_exceptions=*/false);
        if (!value.is_number() || !std::isfinite(value.get<double>())) fail("expected a number");
        const double number = value.get<double>();
        if (option.min && (number < *option.min || (option.above_min && number == *option.min))) {
            fail((option.above_min ? "expected more than " : "expected at least ") +
                 NumberText(*option.min));
        }
        if (option.max && number > *option.max) fail("expected at most " + NumberText(*option.max));
    }
    return option.path + "=" + text;
}

namespace {

// DetectorConfig{} as JSON, made once: every help text and kind reads it.
const Json& DefaultsJson() {
    static const Json json = Json::parse(DetectorConfigJson(DetectorConfig{}));
    return json;
}

std::string ValueTextIn(const DetectorOption& option, const Json& json) {
    if (option.IsFlag()) return "";
    const Json& value = json.at(Json::json_pointer("/" + option.path));
    if (!option.choice_values.empty()) {
        for (size_t i = 0; i < option.choice_values.size(); ++i) {
            if (Json::parse(option.choice_values[i]) == value) return option.choices[i];
        }
    }
    if (value.is_string()) return value.get<std::string>();
    if (value.is_array()) {
        std::vector<std::string> words;
        for (const Json& word : value)
            words.push_back(word.is_string() ? word.get<std::string>() : word.dump());
        return Join(words, ",");
    }
    return value.dump();
}

}  // namespace

std::string ValueText(const DetectorOption& option, const DetectorConfig& config) {
    return ValueTextIn(option, Json::parse(DetectorConfigJson(config)));
}

std::string DefaultText(const DetectorOption& option) {
    return ValueTextIn(option, DefaultsJson());
}

std::string ValueKind(const DetectorOption& option) {
    if (option.IsFlag()) return "";
    const Json& value = DefaultsJson().at(Json::json_pointer("/" + option.path));
    if (!option.choices.empty() || option.to_json != nullptr || value.is_string() ||
        value.is_array()) {
        return "TEXT";
    }
    if (value.is_boolean()) return "BOOL";
    std::string kind = value.is_number_integer() ? "INT" : "FLOAT";
    if (option.min && option.max) {
        return kind + ":[" + NumberText(*option.min) + "," + NumberText(*option.max) + "]";
    }
    if (option.min) return kind + (option.above_min ? ":>" : ":>=") + NumberText(*option.min);
    if (option.max) return kind + ":<=" + NumberText(*option.max);
    return kind;
}

DetectorConfig WithOptions(DetectorConfig config,
                           const std::vector<std::pair<std::string, std::string>>& options) {
    std::vector<std::string> assignments;
    for (const auto& [name, text] : options) {
        assignments.push_back(AssignmentOf(DetectorOptionNamed(name), text));
    }
    return WithSettings(std::move(config), assignments);
}

DetectorConfig ConfigOfOptions(bool paper,
                               const std::vector<std::pair<std::string, std::string>>& given) {
    DetectorConfig config = WithOptions(paper ? DetectorConfig::Paper() : DetectorConfig{}, given);
    if (config.frame == ObjectFrame::kObject) return config;
    const auto is_given = [&given](const std::string& name) {
        return std::any_of(given.begin(), given.end(),
                           [&name](const auto& option) { return option.first == name; });
    };
    if (!is_given("front-check-points")) config.front_choice.min_points = 0;
    if (!is_given("axis-check-points")) config.axis_choice.min_points = 0;
    for (const char* growth : {"front-check-reach", "front-check-link", "front-check-grow-height",
                               "front-check-grow-all"}) {
        if (is_given(growth)) {
            throw std::invalid_argument("--" + std::string(growth) +
                                        " needs --frame object (the front check's)");
        }
    }
    return config;
}

std::string GroupTitle(DetectorOption::Group group) {
    switch (group) {
        case Group::kSegmentation:
            return "Steps 1-2: frustum, ground, DBSCAN";
        case Group::kFeatures:
            return "Step 3: features";
        case Group::kRegression:
            return "Step 4: learners and the box checks";
        case Group::kModels:
            return "Models";
    }
    return "Detector";
}

std::string Refusal(const DetectorOption& option, const std::string& text) {
    try {
        WithSettings(DetectorConfig{}, {AssignmentOf(option, text)});
    } catch (const std::invalid_argument& e) {
        const std::string message = e.what(), named = "--" + option.name + " ";
        return message.starts_with(named) ? message.substr(named.size()) : message;
    }
    return {};
}

bool IsTrainingSetting(const std::string& path) {
    for (const char* prefix :
         {"regression/", "scorer/learner/", "box_fit/", "projection_fit/", "axis_choice/"}) {
        if (path.starts_with(prefix)) return true;
    }
    return path == "min_class_objects";
}

}  // namespace frustum3d
