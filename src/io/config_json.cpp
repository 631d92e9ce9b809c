#include "frustum3d/io/config_json.hpp"

#include <stdexcept>

#include "config_json_internal.hpp"
#include "frustum3d/core/config_names.hpp"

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
            value = json->at(pointer).get<T>();
        } catch (const Json::exception& e) {
            throw std::invalid_argument(std::string("config field '") + path + "': " + e.what());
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
};

/// The learner part of the schema.
template <typename Visitor, typename Learner>
void LearnerVisit(Visitor& v, Learner& l) {
    v("regression/learner/kind", l.kind);
    v("regression/learner/threads", l.threads);
    v("regression/learner/svr/C", l.svr.C);
    v("regression/learner/svr/epsilon", l.svr.epsilon);
    v("regression/learner/svr/gamma", l.svr.gamma);
    v("regression/learner/svr/tolerance", l.svr.tolerance);
    v("regression/learner/svr/cache_mb", l.svr.cache_mb);
    v("regression/learner/grid_search", l.grid_search);
    v("regression/learner/grid/C", l.grid.C);
    v("regression/learner/grid/epsilon", l.grid.epsilon);
    v("regression/learner/grid/gamma_factor", l.grid.gamma_factor);
    v("regression/learner/grid/folds", l.grid.folds);
    v("regression/learner/grid/seed", l.grid.seed);
}

/// The schema: every field once, for both directions.
template <typename Visitor, typename Config>
void VisitConfig(Visitor& v, Config& c) {
    v("frustum/min_depth", c.frustum.min_depth);
    v("frustum/near_plane", c.frustum.near_plane);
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
    v("dbscan/eps", c.dbscan.eps);
    v("dbscan/min_samples", c.dbscan.min_samples);
    v("dbscan/reference_depth", c.dbscan.reference_depth);
    v("dbscan/min_samples_far", c.dbscan.min_samples_far);
    v.Enum("dbscan/algorithm", c.dbscan.algorithm, kDbscanAlgorithmNames);
    v.Enum("cluster/rule", c.cluster.rule, kClusterRuleNames);
    v("cluster/min_cluster_share", c.cluster.min_cluster_share);
    v("cluster/normalize_by_depth", c.cluster.normalize_by_depth);
    v("cluster/min_fallback_points", c.cluster.min_fallback_points);
    v("features/blocks", c.features.blocks);
    v("features/pca_components", c.features.pca_components);
    v("features/esf/samples", c.features.esf.samples);
    v("features/esf/grid", c.features.esf.grid);
    v("features/esf/bins", c.features.esf.bins);
    v("features/esf/seed", c.features.esf.seed);
    v.Enum("frame", c.frame, kObjectFrameNames);
    v.Enum("regression/centre", c.regression.centre, kCentreNames);
    v.Enum("regression/yaw", c.regression.yaw, kYawNames);
    v("regression/threads", c.regression.threads);
    LearnerVisit(v, c.regression.learner);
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
    } catch (const Json::parse_error& e) {
        throw std::invalid_argument(std::string("config: not valid JSON: ") + e.what());
    }
    return detail::ConfigFromJson(json);
}

}  // namespace frustum3d
