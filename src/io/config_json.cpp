#include "frustum3d/io/config_json.hpp"

#include <stdexcept>
#include <string>
#include <type_traits>

#include "config_json_internal.hpp"
#include "frustum3d/core/detector/config_names.hpp"

namespace frustum3d {
namespace {

using Json = nlohmann::json;

/// Writes each visited field into a JSON object at its path ("ground/method").
struct Writer {
    Json* json;
    template <typename T>
    void operator()(const char* path, const T& value) {
        (*json)[Json::json_pointer(std::string("/") + path)] = value;
    }
    template <typename E, size_t N>
    void Enum(const char* path, const E& value, const EnumName<E> (&names)[N]) {
        (*this)(path, NameOf(value, names));
    }
    template <typename T>
    void Optional(const char* path, const T& value, const T& /*when_absent*/) {
        (*this)(path, value);
    }
    template <typename E, size_t N>
    void OptionalEnum(const char* path, const E& value, const EnumName<E> (&names)[N],
                      const E& /*when_absent*/) {
        Enum(path, value, names);
    }
    template <typename T>
    void Retired(const char* /*path*/, const T& /*off*/, const char* /*what*/) {}
};

/// Reads each visited field from a JSON object, naming the field when it is missing or malformed.
struct Reader {
    const Json* json;
    template <typename T>
    void operator()(const char* path, T& value) {
        const Json::json_pointer pointer(std::string("/") + path);
        if (!json->contains(pointer)) {
            throw std::invalid_argument(std::string("config field '") + path + "' is missing");
        }
        try {
            if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
                value = detail::JsonInteger<T>(json->at(pointer),
                                               std::string("config field '") + path + "'");
            } else {
                value = json->at(pointer).get<T>();
            }
        } catch (const Json::exception& e) {
            throw std::invalid_argument(std::string("config field '") + path + "': " + e.what());
        }
    }
    /// A field that older model files do not have: absent, it takes what those builds did.
    template <typename T>
    void Optional(const char* path, T& value, const T& when_absent) {
        if (json->contains(Json::json_pointer(std::string("/") + path))) {
            (*this)(path, value);
        } else {
            value = when_absent;
        }
    }
    template <typename E, size_t N>
    void OptionalEnum(const char* path, E& value, const EnumName<E> (&names)[N],
                      const E& when_absent) {
        if (json->contains(Json::json_pointer(std::string("/") + path))) {
            Enum(path, value, names);
        } else {
            value = when_absent;
        }
    }
    template <typename E, size_t N>
    void Enum(const char* path, E& value, const EnumName<E> (&names)[N]) {
        std::string name;
        (*this)(path, name);
        try {
            value = ValueOf(name, names);
        } catch (const std::invalid_argument& e) {
            throw std::invalid_argument(std::string("config field '") + path + "': " + e.what());
        }
    }
    /// A setting this build no longer has: files written before its removal hold it, off unless
    /// it was turned on. Off, it reads as nothing; on, the file is refused, since the model would
    /// not run as it was trained.
    template <typename T>
    void Retired(const char* path, const T& off, const char* what) {
        const Json::json_pointer pointer(std::string("/") + path);
        if (!json->contains(pointer) || json->at(pointer) == Json(off)) return;
        throw std::invalid_argument(std::string("config field '") + path + "' is " +
                                    json->at(pointer).dump() + ", but " + what +
                                    " was removed (docs/ACCURACY.md, \"Retired\"): retrain "
                                    "without it");
    }
};

/// A part of the schema that older model files do not have: each field, when absent, keeps the
/// value it has (the defaults of a default-constructed config).
template <typename Visitor>
struct DefaultsWhenAbsent {
    Visitor& v;
    template <typename T>
    void operator()(const char* path, T& value) {
        const std::remove_const_t<T> kept = value;
        v.Optional(path, value, kept);
    }
    template <typename T>
    void Optional(const char* path, T& value, const T& when_absent) {
        v.Optional(path, value, when_absent);
    }
    template <typename E, size_t N>
    void Enum(const char* path, E& value, const EnumName<std::remove_const_t<E>> (&names)[N]) {
        const std::remove_const_t<E> kept = value;
        v.OptionalEnum(path, value, names, kept);
    }
};

/// A learner's part of the schema, under `prefix` ("regression/learner").
template <typename Visitor, typename Learner>
void LearnerVisit(Visitor& v, const std::string& prefix, Learner& l) {
    auto at = [&](const char* name) { return prefix + "/" + name; };
    v(at("kind").c_str(), l.kind);
    v(at("threads").c_str(), l.threads);
    v(at("svr/C").c_str(), l.svr.C);
    v(at("svr/epsilon").c_str(), l.svr.epsilon);
    v(at("svr/gamma").c_str(), l.svr.gamma);
    v(at("svr/tolerance").c_str(), l.svr.tolerance);
    v(at("svr/cache_mb").c_str(), l.svr.cache_mb);
    v(at("grid_search").c_str(), l.grid_search);
    v(at("grid/C").c_str(), l.grid.C);
    v(at("grid/epsilon").c_str(), l.grid.epsilon);
    v(at("grid/gamma_factor").c_str(), l.grid.gamma_factor);
    v(at("grid/folds").c_str(), l.grid.folds);
    v(at("grid/seed").c_str(), l.grid.seed);
    v(at("gbdt/max_rounds").c_str(), l.gbdt.max_rounds);
    v(at("gbdt/learning_rate").c_str(), l.gbdt.learning_rate);
    v(at("gbdt/max_depth").c_str(), l.gbdt.max_depth);
    v(at("gbdt/min_child_weight").c_str(), l.gbdt.min_child_weight);
    v(at("gbdt/subsample").c_str(), l.gbdt.subsample);
    v(at("gbdt/colsample_bytree").c_str(), l.gbdt.colsample_bytree);
    v(at("gbdt/lambda").c_str(), l.gbdt.lambda);
    v(at("gbdt/max_bin").c_str(), l.gbdt.max_bin);
    v(at("gbdt/validation_fraction").c_str(), l.gbdt.validation_fraction);
    v(at("gbdt/early_stopping_rounds").c_str(), l.gbdt.early_stopping_rounds);
    v(at("gbdt/refit_on_all").c_str(), l.gbdt.refit_on_all);
    v(at("gbdt/seed").c_str(), l.gbdt.seed);
}

/// The schema: every field once, for both directions.
template <typename Visitor, typename Config>
void VisitConfig(Visitor& v, Config& c) {
    v("frustum/min_depth", c.frustum.min_depth);
    v("frustum/near_plane", c.frustum.near_plane);
    // Removed within format 8 (issue 38, docs/ACCURACY.md "Retired"): older files hold them, off
    // unless given (heading_snap/min_points, unused without the snap, is ignored).
    v.Retired("frustum/truncated_extension", 0.0, "the crop beyond a truncated box");
    v.Retired("heading_snap/max_difference_deg", 0.0, "the heading snap");
    v.Enum("ground/method", c.ground.method, kGroundMethodNames);
    v("ground/inlier_distance", c.ground.inlier_distance);
    v("ground/max_normal_angle_deg", c.ground.max_normal_angle_deg);
    v("ground/iterations", c.ground.iterations);
    v("ground/sample_points", c.ground.sample_points);
    v("ground/fit_range", c.ground.fit_range);
    v("ground/max_height", c.ground.max_height);
    v("ground/below_margin", c.ground.below_margin);
    v("ground/min_inliers", c.ground.min_inliers);
    v("ground/refine_iterations", c.ground.refine_iterations);
    v("ground/seed", c.ground.seed);
    {  // Added within format 8 with the method "local"; older files are "ransac".
        DefaultsWhenAbsent<Visitor> absent{v};
        auto& l = c.ground.local;
        absent("ground/local/cell_size", l.cell_size);
        absent("ground/local/window", l.window);
        absent("ground/local/range", l.range);
        absent("ground/local/max_offset", l.max_offset);
        absent("ground/local/lowest_points", l.lowest_points);
        absent("ground/local/seed_band", l.seed_band);
        absent("ground/local/fit_band", l.fit_band);
        absent("ground/local/refine_iterations", l.refine_iterations);
        absent("ground/local/min_points", l.min_points);
        absent("ground/local/max_cell_points", l.max_cell_points);
        absent("ground/local/max_normal_angle_deg", l.max_normal_angle_deg);
    }
    v("dbscan/eps", c.dbscan.eps);
    v("dbscan/min_samples", c.dbscan.min_samples);
    v("dbscan/reference_depth", c.dbscan.reference_depth);
    v("dbscan/min_samples_far", c.dbscan.min_samples_far);
    // Added within format 8; older files had one min_samples for every sensor.
    v.Optional("dbscan/reference_scan_points", c.dbscan.reference_scan_points, 0);
    v.Enum("dbscan/algorithm", c.dbscan.algorithm, kDbscanAlgorithmNames);
    v("split/eps_ratio", c.split.eps_ratio);
    v("split/max_growth", c.split.max_growth);
    v.Enum("cluster/rule", c.cluster.rule, kClusterRuleNames);
    v("cluster/min_cluster_share", c.cluster.min_cluster_share);
    v("cluster/normalize_by_depth", c.cluster.normalize_by_depth);
    v("cluster/min_fallback_points", c.cluster.min_fallback_points);
    v("scorer/max_candidates", c.scorer.max_candidates);
    v("scorer/min_candidate_share", c.scorer.min_candidate_share);
    v("scorer/fit_on_right_cluster", c.scorer.fit_on_right_cluster);
    LearnerVisit(v, "scorer/learner", c.scorer.learner);
    v("features/blocks", c.features.blocks);
    v("features/pca_components", c.features.pca_components);
    v("features/esf/samples", c.features.esf.samples);
    v("features/esf/grid", c.features.esf.grid);
    v("features/esf/bins", c.features.esf.bins);
    v("features/esf/seed", c.features.esf.seed);
    v("features/grid/cells", c.features.grid.cells);
    v("features/grid/cell_size", c.features.grid.cell_size);
    v.Enum("frame", c.frame, kObjectFrameNames);
    v("anchor_length", c.anchor_length);
    v("anchor_width", c.anchor_width);
    v("front_choice/min_points", c.front_choice.min_points);
    v("front_choice/min_objects", c.front_choice.min_objects);
    LearnerVisit(v, "front_choice/learner", c.front_choice.learner);
    // Added within format 8; before, the check trained on the in-sample boxes alone.
    v.Optional("front_choice/jitter_copies", c.front_choice.jitter_copies, 0);
    v.Optional("front_choice/jitter_along", c.front_choice.jitter_along, 0.0);
    v.Optional("front_choice/jitter_yaw", c.front_choice.jitter_yaw, 0.0);
    v.Optional("front_choice/jitter_seed", c.front_choice.jitter_seed, uint64_t{1});
    // Added within format 8; before, the outline was the frustum's cluster alone.
    v.Optional("front_choice/scan_growth/reach", c.front_choice.scan_growth.reach, 0.0);
    v.Optional("front_choice/scan_growth/link", c.front_choice.scan_growth.link, 0.4);
    v.Optional("front_choice/scan_growth/min_height", c.front_choice.scan_growth.min_height, 0.0);
    v.Optional("front_choice/scan_growth/truncated_only", c.front_choice.scan_growth.truncated_only,
               true);
    // Added within format 8; older files had no axis check.
    v.Optional("axis_choice/min_points", c.axis_choice.min_points, 0);
    DefaultsWhenAbsent<Visitor> absent{v};
    absent("axis_choice/min_objects", c.axis_choice.min_objects);
    absent("axis_choice/folds", c.axis_choice.folds);
    absent.Enum("axis_choice/lshape/criterion", c.axis_choice.lshape.criterion,
                kLShapeCriterionNames);
    absent("axis_choice/lshape/angle_steps", c.axis_choice.lshape.angle_steps);
    absent("axis_choice/lshape/max_points", c.axis_choice.lshape.max_points);
    absent("axis_choice/lshape/min_distance", c.axis_choice.lshape.min_distance);
    absent("axis_choice/lshape/edge_band", c.axis_choice.lshape.edge_band);
    LearnerVisit(absent, "axis_choice/learner", c.axis_choice.learner);
    v.Optional("projection_fit/max_points", c.projection_fit.max_points, 0);  // within format 8
    absent("projection_fit/search", c.projection_fit.search);
    absent("projection_fit/step", c.projection_fit.step);
    v("box_fit/min_share", c.box_fit.min_share);
    v("box_fit/margin", c.box_fit.margin);
    v("classes", c.classes);
    v("class_settings", c.class_settings);
    v("min_class_objects", c.min_class_objects);
    v.Enum("regression/centre", c.regression.centre, kCentreNames);
    v.Enum("regression/yaw", c.regression.yaw, kYawNames);
    v("regression/threads", c.regression.threads);
    LearnerVisit(v, "regression/learner", c.regression.learner);
}

}  // namespace

namespace detail {

Json ConfigToJson(const DetectorConfig& config) {
    Json json = Json::object();
    Writer writer{&json};
    VisitConfig(writer, config);
    return json;
}

DetectorConfig ConfigFromJson(const Json& json) {
    DetectorConfig config;
    Reader reader{&json};
    VisitConfig(reader, config);
    return config;
}

}  // namespace detail

std::string DetectorConfigJson(const DetectorConfig& config) {
    return detail::ConfigToJson(config).dump(2);
}

DetectorConfig DetectorConfigFromJson(const std::string& text) {
    Json json;
    try {
        json = Json::parse(text);
    } catch (const Json::exception& e) {  // parse_error, or out_of_range for 1e999
        throw std::invalid_argument(std::string("config: not valid JSON: ") + e.what());
    }
    return detail::ConfigFromJson(json);
}

DetectorConfig WithSettings(DetectorConfig config, const std::vector<std::string>& assignments) {
    if (assignments.empty()) return config;
    const Json schema = detail::ConfigToJson(config);  // the fields' types
    Json json = schema;
    for (const std::string& assignment : assignments) {
        const auto fail = [&](const std::string& what) {
            throw std::invalid_argument("setting '" + assignment + "': " + what);
        };
        const size_t equals = assignment.find('=');
        if (equals == std::string::npos || equals == 0) fail("expected PATH=VALUE");
        const std::string path = assignment.substr(0, equals);
        const std::string text = assignment.substr(equals + 1);
        Json::json_pointer pointer;
        try {
            pointer = Json::json_pointer("/" + path);
        } catch (const Json::exception&) {
            fail("not a setting's path");
        }
        if (!schema.contains(pointer) || schema[pointer].is_object()) {
            fail("no setting " + path + " (the paths are those of the model file's \"config\")");
        }
        Json value = Json::parse(text, nullptr, /*allow_exceptions=*/false);
        if (value.is_discarded()) value = text;  // a bare word: an enum's name
        const Json& old = schema[pointer];
        const bool same_kind = (old.is_number() && value.is_number()) ||
                               old.type() == value.type() || (old.is_null() && !value.is_object());
        if (!same_kind) fail(std::string("expected a value of type ") + old.type_name());
        if (old.is_number_integer() && !value.is_number_integer()) fail("expected an integer");
        json[pointer] = value;
    }
    try {
        return detail::ConfigFromJson(json);
    } catch (const std::invalid_argument& e) {
        std::string joined;
        for (const std::string& a : assignments) joined += (joined.empty() ? "" : ", ") + a;
        throw std::invalid_argument("settings " + joined + ": " + e.what());
    }
}

}  // namespace frustum3d
