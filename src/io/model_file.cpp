#include "frustum3d/io/model_file.hpp"

#include <nlohmann/json.hpp>
#include <stdexcept>

#include "frustum3d/datasets/errors.hpp"
#include "frustum3d/io/files.hpp"

namespace frustum3d {
namespace {

using Json = nlohmann::json;

Json VectorJson(const Eigen::VectorXd& v) {
    return std::vector<double>(v.data(), v.data() + v.size());
}

Eigen::VectorXd VectorFrom(const Json& json) {
    const auto values = json.get<std::vector<double>>();
    return Eigen::Map<const Eigen::VectorXd>(values.data(), Eigen::Index(values.size()));
}

// Rows of a matrix as arrays.
Json MatrixRowsJson(const Eigen::MatrixXd& m) {
    Json rows = Json::array();
    for (Eigen::Index r = 0; r < m.rows(); ++r) rows.push_back(VectorJson(m.row(r).transpose()));
    return rows;
}

Eigen::MatrixXd MatrixFromRows(const Json& rows, Eigen::Index expected_cols) {
    Eigen::MatrixXd m(Eigen::Index(rows.size()), expected_cols);
    for (size_t r = 0; r < rows.size(); ++r) {
        const Eigen::VectorXd row = VectorFrom(rows[r]);
        if (row.size() != expected_cols) throw std::invalid_argument("matrix row of wrong length");
        m.row(Eigen::Index(r)) = row.transpose();
    }
    return m;
}

template <typename Enum>
struct EnumNames {
    Enum value;
    const char* name;
};

template <typename Enum, size_t N>
const char* NameOf(Enum value, const EnumNames<Enum> (&names)[N]) {
    for (const auto& entry : names) {
        if (entry.value == value) return entry.name;
    }
    throw std::logic_error("enum value without a name");
}

template <typename Enum, size_t N>
Enum ValueOf(const std::string& name, const EnumNames<Enum> (&names)[N]) {
    for (const auto& entry : names) {
        if (name == entry.name) return entry.value;
    }
    throw std::invalid_argument("unknown option value '" + name + "'");
}

constexpr EnumNames<GroundConfig::Method> kGroundMethods[] = {
    {GroundConfig::Method::kRansac, "ransac"}, {GroundConfig::Method::kNone, "none"}};
constexpr EnumNames<DbscanConfig::Algorithm> kDbscanAlgorithms[] = {
    {DbscanConfig::Algorithm::kGrid, "grid"}, {DbscanConfig::Algorithm::kKdTree, "kdtree"}};
constexpr EnumNames<ClusterChoiceConfig::Rule> kClusterRules[] = {
    {ClusterChoiceConfig::Rule::kLargest, "largest"},
    {ClusterChoiceConfig::Rule::kNearestToAxis, "nearest-to-axis"}};
constexpr EnumNames<FeatureConfig::Set> kFeatureSets[] = {
    {FeatureConfig::Set::kPaper, "paper"},
    {FeatureConfig::Set::kStatistics, "statistics"},
    {FeatureConfig::Set::kEsf, "esf"}};
constexpr EnumNames<BoxRegressorConfig::Centre> kCentres[] = {
    {BoxRegressorConfig::Centre::kAbsolute, "absolute"},
    {BoxRegressorConfig::Centre::kClusterOffset, "cluster-offset"}};
constexpr EnumNames<BoxRegressorConfig::Yaw> kYaws[] = {
    {BoxRegressorConfig::Yaw::kRaw, "raw"}, {BoxRegressorConfig::Yaw::kSinCos, "sin-cos"}};

Json SvrJson(const SvrConfig& c) {
    return {{"C", c.C},
            {"epsilon", c.epsilon},
            {"gamma", c.gamma},
            {"tolerance", c.tolerance},
            {"cache_mb", c.cache_mb}};
}

SvrConfig SvrFrom(const Json& j) {
    SvrConfig c;
    c.C = j.at("C");
    c.epsilon = j.at("epsilon");
    c.gamma = j.at("gamma");
    c.tolerance = j.at("tolerance");
    c.cache_mb = j.at("cache_mb");
    return c;
}

Json ConfigJson(const DetectorConfig& c) {
    Json j;
    j["frustum"] = {{"min_depth", c.frustum.min_depth}, {"near_plane", c.frustum.near_plane}};
    const GroundConfig& g = c.ground;
    j["ground"] = {{"method", NameOf(g.method, kGroundMethods)},
                   {"inlier_distance", g.inlier_distance},
                   {"max_normal_angle_deg", g.max_normal_angle_deg},
                   {"iterations", g.iterations},
                   {"sample_points", g.sample_points},
                   {"fit_range", g.fit_range},
                   {"max_height", g.max_height},
                   {"below_margin", g.below_margin},
                   {"min_inliers", g.min_inliers},
                   {"refine_iterations", g.refine_iterations},
                   {"seed", g.seed}};
    j["dbscan"] = {{"eps", c.dbscan.eps},
                   {"min_samples", c.dbscan.min_samples},
                   {"algorithm", NameOf(c.dbscan.algorithm, kDbscanAlgorithms)}};
    j["cluster"] = {{"rule", NameOf(c.cluster.rule, kClusterRules)},
                    {"min_cluster_share", c.cluster.min_cluster_share},
                    {"normalize_by_depth", c.cluster.normalize_by_depth},
                    {"min_fallback_points", c.cluster.min_fallback_points}};
    const EsfConfig& e = c.features.esf;
    j["features"] = {{"set", NameOf(c.features.set, kFeatureSets)},
                     {"pca_components", c.features.pca_components},
                     {"esf",
                      {{"samples", e.samples},
                       {"grid", e.grid},
                       {"bins", e.bins},
                       {"seed", e.seed},
                       {"in_ratio", e.in_ratio},
                       {"out_ratio", e.out_ratio}}}};
    const BoxRegressorConfig& r = c.regression;
    j["regression"] = {{"svr", SvrJson(r.svr)},
                       {"centre", NameOf(r.centre, kCentres)},
                       {"yaw", NameOf(r.yaw, kYaws)},
                       {"grid_search", r.grid_search},
                       {"grid",
                        {{"C", r.grid.C},
                         {"epsilon", r.grid.epsilon},
                         {"gamma_factor", r.grid.gamma_factor},
                         {"folds", r.grid.folds},
                         {"seed", r.grid.seed}}}};
    return j;
}

DetectorConfig ConfigFrom(const Json& j) {
    DetectorConfig c;
    c.frustum.min_depth = j.at("frustum").at("min_depth");
    c.frustum.near_plane = j.at("frustum").at("near_plane");
    const Json& g = j.at("ground");
    c.ground.method = ValueOf(g.at("method").get<std::string>(), kGroundMethods);
    c.ground.inlier_distance = g.at("inlier_distance");
    c.ground.max_normal_angle_deg = g.at("max_normal_angle_deg");
    c.ground.iterations = g.at("iterations");
    c.ground.sample_points = g.at("sample_points");
    c.ground.fit_range = g.at("fit_range");
    c.ground.max_height = g.at("max_height");
    c.ground.below_margin = g.at("below_margin");
    c.ground.min_inliers = g.at("min_inliers");
    c.ground.refine_iterations = g.at("refine_iterations");
    c.ground.seed = g.at("seed");
    const Json& d = j.at("dbscan");
    c.dbscan.eps = d.at("eps");
    c.dbscan.min_samples = d.at("min_samples");
    c.dbscan.algorithm = ValueOf(d.at("algorithm").get<std::string>(), kDbscanAlgorithms);
    const Json& k = j.at("cluster");
    c.cluster.rule = ValueOf(k.at("rule").get<std::string>(), kClusterRules);
    c.cluster.min_cluster_share = k.at("min_cluster_share");
    c.cluster.normalize_by_depth = k.at("normalize_by_depth");
    c.cluster.min_fallback_points = k.at("min_fallback_points");
    const Json& f = j.at("features");
    c.features.set = ValueOf(f.at("set").get<std::string>(), kFeatureSets);
    c.features.pca_components = f.at("pca_components");
    const Json& e = f.at("esf");
    c.features.esf.samples = e.at("samples");
    c.features.esf.grid = e.at("grid");
    c.features.esf.bins = e.at("bins");
    c.features.esf.seed = e.at("seed");
    c.features.esf.in_ratio = e.at("in_ratio");
    c.features.esf.out_ratio = e.at("out_ratio");
    const Json& r = j.at("regression");
    c.regression.svr = SvrFrom(r.at("svr"));
    c.regression.centre = ValueOf(r.at("centre").get<std::string>(), kCentres);
    c.regression.yaw = ValueOf(r.at("yaw").get<std::string>(), kYaws);
    c.regression.grid_search = r.at("grid_search");
    const Json& grid = r.at("grid");
    c.regression.grid.C = grid.at("C").get<std::vector<double>>();
    c.regression.grid.epsilon = grid.at("epsilon").get<std::vector<double>>();
    c.regression.grid.gamma_factor = grid.at("gamma_factor").get<std::vector<double>>();
    c.regression.grid.folds = grid.at("folds");
    c.regression.grid.seed = grid.at("seed");
    return c;
}

}  // namespace

std::string DetectorConfigJson(const DetectorConfig& config) { return ConfigJson(config).dump(2); }

void SaveModel(const std::string& path, const Detector& detector, const TrainingRecord& record) {
    if (!detector.Trained()) throw std::logic_error("SaveModel: the detector is not trained");
    Json j;
    j["format"] = "frustum3d-model";
    j["format_version"] = kModelFormatVersion;
    j["training"] = {{"dataset", record.dataset},     {"dataroot", record.dataroot},
                     {"version", record.version},     {"split", record.split},
                     {"classes", record.classes},     {"filters", record.filters},
                     {"instances", record.instances}, {"seconds", record.seconds}};
    j["config"] = ConfigJson(detector.Config());
    const PriorBox& prior = detector.Prior();
    j["prior"] = {{"depth", prior.depth}, {"w", prior.w}, {"l", prior.l}, {"h", prior.h}};
    const FeatureExtractor& f = detector.Features();
    Json features;
    if (f.UsesEsf()) {
        features["esf_scaler"] = {{"data_min", VectorJson(f.esf_scaler().data_min())},
                                  {"data_max", VectorJson(f.esf_scaler().data_max())}};
        features["esf_pca"] = {
            {"mean", VectorJson(f.esf_pca().mean())},
            {"components", MatrixRowsJson(f.esf_pca().components())},
            {"explained_variance", VectorJson(f.esf_pca().explained_variance())}};
    }
    if (f.UsesStatistics()) {
        features["statistics_scaler"] = {{"mean", VectorJson(f.statistics_scaler().mean())},
                                         {"scale", VectorJson(f.statistics_scaler().scale())}};
    }
    j["features"] = features;
    const auto names = RegressionTargetNames(detector.Config().regression);
    Json regressors = Json::array();
    for (size_t t = 0; t < detector.Regressor().Models().size(); ++t) {
        const Svr& svr = detector.Regressor().Models()[t];
        regressors.push_back(
            {{"target", names[t]},
             {"gamma", svr.Gamma()},
             {"rho", svr.Rho()},
             {"features", svr.NumFeatures()},
             {"coefficients", VectorJson(svr.Coefficients())},
             {"support_vectors", MatrixRowsJson(svr.SupportVectors().transpose())}});
    }
    j["regressors"] = regressors;
    WriteFileAtomic(path, j.dump() + "\n");
}

Detector LoadModel(const std::string& path, TrainingRecord* record) {
    const std::string text = ReadFile(path);
    Json j;
    try {
        j = Json::parse(text);
    } catch (const Json::parse_error& e) {
        throw DatasetError(path, std::string("damaged model file (not valid JSON): ") + e.what());
    }
    try {
        if (j.value("format", "") != "frustum3d-model") {
            throw DatasetError(path, "not a frustum3d model file");
        }
        const int version = j.at("format_version");
        if (version != kModelFormatVersion) {
            throw DatasetError(path, "model format version " + std::to_string(version) +
                                         " but this build reads version " +
                                         std::to_string(kModelFormatVersion) +
                                         "; retrain with this build");
        }
        const DetectorConfig config = ConfigFrom(j.at("config"));
        PriorBox prior;
        prior.depth = j.at("prior").at("depth");
        prior.w = j.at("prior").at("w");
        prior.l = j.at("prior").at("l");
        prior.h = j.at("prior").at("h");
        const Json& f = j.at("features");
        MinMaxScaler esf_scaler;
        Pca esf_pca;
        StandardScaler statistics_scaler;
        if (f.contains("esf_scaler")) {
            esf_scaler = MinMaxScaler::FromParameters(VectorFrom(f["esf_scaler"].at("data_min")),
                                                      VectorFrom(f["esf_scaler"].at("data_max")));
            const Eigen::VectorXd mean = VectorFrom(f["esf_pca"].at("mean"));
            esf_pca = Pca::FromParameters(
                mean, MatrixFromRows(f["esf_pca"].at("components"), mean.size()),
                VectorFrom(f["esf_pca"].at("explained_variance")));
        }
        if (f.contains("statistics_scaler")) {
            statistics_scaler =
                StandardScaler::FromParameters(VectorFrom(f["statistics_scaler"].at("mean")),
                                               VectorFrom(f["statistics_scaler"].at("scale")));
        }
        FeatureExtractor features = FeatureExtractor::FromParameters(config.features, esf_scaler,
                                                                     esf_pca, statistics_scaler);
        std::vector<Svr> models;
        for (const Json& r : j.at("regressors")) {
            const int n_features = r.at("features");
            Eigen::MatrixXd sv = MatrixFromRows(r.at("support_vectors"), n_features).transpose();
            models.push_back(Svr::FromParameters(std::move(sv), VectorFrom(r.at("coefficients")),
                                                 r.at("rho"), r.at("gamma")));
        }
        BoxRegressor regressor(config.regression, std::move(models));
        if (record != nullptr) {
            const Json& t = j.at("training");
            record->dataset = t.value("dataset", "");
            record->dataroot = t.value("dataroot", "");
            record->version = t.value("version", "");
            record->split = t.value("split", "");
            record->classes = t.value("classes", "");
            record->filters = t.value("filters", "");
            record->instances = t.value("instances", 0);
            record->seconds = t.value("seconds", 0.0);
        }
        return Detector(config, std::move(features), std::move(regressor), prior);
    } catch (const DatasetError&) {
        throw;
    } catch (const std::exception& e) {
        throw DatasetError(path, std::string("damaged or inconsistent model file: ") + e.what());
    }
}

}  // namespace frustum3d
