#include "frustum3d/io/model_file.hpp"

#include <nlohmann/json.hpp>
#include <stdexcept>

#include "config_json_internal.hpp"
#include "frustum3d/io/errors.hpp"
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

// Parameters as {"scalars": {name: v}, "vectors": {name: [...]}, "matrices": {name: {"rows": r,
// "cols": c, "data": [row-major values]}}}: the model file needs no knowledge of a learner or
// block.
Json ParametersJson(const Parameters& p) {
    Json scalars = Json::object(), vectors = Json::object(), matrices = Json::object();
    for (const auto& [name, value] : p.scalars) scalars[name] = value;
    for (const auto& [name, value] : p.vectors) vectors[name] = VectorJson(value);
    for (const auto& [name, m] : p.matrices) {
        const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = m;
        matrices[name] = {{"rows", m.rows()},
                          {"cols", m.cols()},
                          {"data", std::vector<double>(rows.data(), rows.data() + rows.size())}};
    }
    return {{"scalars", scalars}, {"vectors", vectors}, {"matrices", matrices}};
}

Parameters ParametersFrom(const Json& j) {
    Parameters p;
    for (const auto& [name, value] : j.at("scalars").items()) p.scalars[name] = value.get<double>();
    for (const auto& [name, value] : j.at("vectors").items()) p.vectors[name] = VectorFrom(value);
    for (const auto& [name, value] : j.at("matrices").items()) {
        const auto rows = detail::JsonInteger<Eigen::Index>(value.at("rows"), "matrix rows");
        const auto cols = detail::JsonInteger<Eigen::Index>(value.at("cols"), "matrix cols");
        const auto data = value.at("data").get<std::vector<double>>();
        // rows x cols is compared by division: the product of two read sizes can overflow.
        if (rows < 0 || cols < 0 ||
            (cols == 0
                 ? data.size() != 0
                 : rows != Eigen::Index(data.size()) / cols || data.size() % size_t(cols) != 0)) {
            throw std::invalid_argument("matrix '" + name + "' does not hold rows x cols values");
        }
        p.matrices[name] = Eigen::Map<
            const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
            data.data(), rows, cols);
    }
    return p;
}

// A fitted learner as {"learner": kind, "settings", "parameters"}.
Json LearnerJson(const Learner& learner) {
    return {{"learner", learner.Kind()},
            {"settings", learner.UsedSettings()},
            {"parameters", ParametersJson(learner.Save())}};
}

std::shared_ptr<const Learner> LearnerFrom(const Json& saved) {
    return LoadLearner(saved.at("learner"), saved.at("settings").get<Settings>(),
                       ParametersFrom(saved.at("parameters")));
}

Json ScorerJson(const ClusterScorer& scorer) {
    if (!scorer.fitted()) return nullptr;
    Json j = LearnerJson(*scorer.learner());
    j["scaler"] = ParametersJson(scorer.SaveScaler());
    return j;
}

ClusterScorer ScorerFrom(const Json& saved) {
    if (saved.is_null()) return ClusterScorer();
    return ClusterScorer::FromParameters(ParametersFrom(saved.at("scaler")), LearnerFrom(saved));
}

// One model's fitted parts: the prior box, the feature blocks, the box learners, the cluster
// scorer and the detection confidence (a per-class detector writes these once per class).
Json ModelPartsJson(const ClassModel& detector) {
    Json j;
    const PriorBox& prior = detector.prior();
    j["prior"] = {{"depth", prior.depth}, {"w", prior.w}, {"l", prior.l}, {"h", prior.h}};
    Json blocks = Json::array();
    const FeatureExtractor& features = detector.features();
    for (int b = 0; b < features.NumBlocks(); ++b) {
        blocks.push_back({{"block", features.block(b).Name()},
                          {"parameters", ParametersJson(features.block(b).Save())}});
    }
    j["features"] = blocks;
    const auto names = RegressionTargetNames(detector.config().regression);
    Json regressors = Json::array();
    for (size_t t = 0; t < detector.regressor().learners().size(); ++t) {
        const Learner& learner = *detector.regressor().learners()[t];
        Json r = LearnerJson(learner);
        r["target"] = names[t];
        regressors.push_back(r);
    }
    j["regressors"] = regressors;
    // Null: not the learned rule, or nothing to learn from.
    j["cluster_scorer"] = ScorerJson(detector.scorer());
    j["detection_confidence"] = ScorerJson(detector.confidence());
    const FrontChooser& heading = detector.front_chooser();
    j["front_chooser"] = heading.fitted() ? LearnerJson(*heading.learner()) : Json(nullptr);
    const AxisChooser& axis = detector.axis_chooser();
    j["axis_chooser"] = axis.fitted() ? LearnerJson(*axis.learner()) : Json(nullptr);
    return j;
}

ClassModel ModelPartsFrom(const DetectorConfig& config, const Json& j) {
    PriorBox prior;
    prior.depth = j.at("prior").at("depth");
    prior.w = j.at("prior").at("w");
    prior.l = j.at("prior").at("l");
    prior.h = j.at("prior").at("h");
    std::vector<Parameters> blocks;
    const Json& saved_blocks = j.at("features");
    if (saved_blocks.size() != config.features.blocks.size()) {
        throw std::invalid_argument("the feature blocks do not match the configuration");
    }
    for (size_t b = 0; b < saved_blocks.size(); ++b) {
        if (saved_blocks[b].at("block") != config.features.blocks[b]) {
            throw std::invalid_argument("feature block " + std::to_string(b) +
                                        " is not the configuration's '" +
                                        config.features.blocks[b] + "'");
        }
        blocks.push_back(ParametersFrom(saved_blocks[b].at("parameters")));
    }
    FeatureExtractor features = FeatureExtractor::FromParameters(config.features, blocks);
    std::vector<std::shared_ptr<const Learner>> learners;
    for (const Json& r : j.at("regressors")) learners.push_back(LearnerFrom(r));
    BoxRegressor regressor(config.regression, std::move(learners));
    const Json& heading = j.at("front_chooser");
    // Model files written before the axis check have none.
    const Json axis = j.value("axis_chooser", Json(nullptr));
    ModelParts parts{std::move(features),
                     std::move(regressor),
                     prior,
                     ScorerFrom(j.at("cluster_scorer")),
                     ScorerFrom(j.at("detection_confidence")),
                     heading.is_null() ? FrontChooser() : FrontChooser(LearnerFrom(heading)),
                     axis.is_null() ? AxisChooser() : AxisChooser(LearnerFrom(axis))};
    return ClassModel(config, std::move(parts));
}

// A per-class detector's models: {"class", "config", "trained", parts...} each; a skipped class
// has no parts but its count of training objects ("objects").
Json ClassModelsJson(const Detector& detector) {
    Json models = Json::array();
    for (size_t k = 0; k < detector.models().size(); ++k) {
        const ClassModel& model = detector.models()[k];
        Json m = model.fitted() ? ModelPartsJson(model) : Json::object();
        m["class"] = detector.config().classes[k];
        m["config"] = detail::ConfigToJson(model.config());
        m["trained"] = model.fitted();
        for (const SkippedClass& c : detector.skipped()) {
            if (c.detection_class == detector.config().classes[k]) m["objects"] = c.objects;
        }
        models.push_back(m);
    }
    return models;
}

Detector ClassModelsFrom(const DetectorConfig& config, const Json& models) {
    if (!models.is_array() || models.size() != config.classes.size()) {
        throw std::invalid_argument("\"class_models\" does not hold one model per class");
    }
    std::vector<ClassModel> detectors;
    std::vector<SkippedClass> skipped;
    for (size_t k = 0; k < models.size(); ++k) {
        const Json& m = models[k];
        if (m.at("class") != config.classes[k]) {
            throw std::invalid_argument("class model " + std::to_string(k) + " is not of class '" +
                                        config.classes[k] + "'");
        }
        const DetectorConfig model_config = detail::ConfigFromJson(m.at("config"));
        if (m.at("trained").get<bool>()) {
            detectors.push_back(ModelPartsFrom(model_config, m));
        } else {
            detectors.emplace_back(model_config);
            skipped.push_back(
                {config.classes[k], detail::JsonInteger<int>(m.at("objects"), "objects")});
        }
    }
    return Detector(config, std::move(detectors), std::move(skipped));
}

}  // namespace

void SaveModel(const std::string& path, const Detector& detector, const TrainingRecord& record) {
    if (!detector.fitted()) throw std::logic_error("SaveModel: the detector is not trained");
    Json j = detector.per_class() ? Json::object() : ModelPartsJson(detector.models().front());
    j["format"] = "frustum3d-model";
    j["format_version"] = kModelFormatVersion;
    j["training"] = {{"dataset", record.dataset},     {"dataroot", record.dataroot},
                     {"version", record.version},     {"split", record.split},
                     {"classes", record.classes},     {"filters", record.filters},
                     {"instances", record.instances}, {"seconds", record.seconds}};
    j["config"] = detail::ConfigToJson(detector.config());
    if (detector.per_class()) j["class_models"] = ClassModelsJson(detector);
    WriteFileAtomic(path, j.dump() + "\n");
}

Detector LoadModel(const std::string& path, TrainingRecord* record) {
    return ParseModel(ReadFile(path, kMaxModelFileBytes, "kMaxModelFileBytes"), path, record);
}

Detector ParseModel(const std::string& text, const std::string& path, TrainingRecord* record) {
    CheckFileSize(path, text.size(), kMaxModelFileBytes, "model file", "kMaxModelFileBytes");
    Json j;
    try {
        j = Json::parse(text);
    } catch (const Json::exception& e) {  // parse_error, or out_of_range for 1e999
        throw DatasetError(path, std::string("damaged model file (not valid JSON): ") + e.what());
    }
    try {
        if (!j.is_object() || j.value("format", "") != "frustum3d-model") {
            throw DatasetError(path, "not a frustum3d model file");
        }
        const int version = detail::JsonInteger<int>(j.at("format_version"), "format_version");
        if (version != kModelFormatVersion) {
            throw DatasetError(path, "model format version " + std::to_string(version) +
                                         " but this build reads version " +
                                         std::to_string(kModelFormatVersion) +
                                         "; retrain with this build");
        }
        const DetectorConfig config = detail::ConfigFromJson(j.at("config"));
        if (record != nullptr) {
            const Json& t = j.at("training");
            record->dataset = t.value("dataset", "");
            record->dataroot = t.value("dataroot", "");
            record->version = t.value("version", "");
            record->split = t.value("split", "");
            record->classes = t.value("classes", "");
            record->filters = t.value("filters", "");
            record->instances = t.contains("instances")
                                    ? detail::JsonInteger<int>(t.at("instances"), "instances")
                                    : 0;
            record->seconds = t.value("seconds", 0.0);
        }
        if (!config.classes.empty()) return ClassModelsFrom(config, j.at("class_models"));
        std::vector<ClassModel> model;
        model.push_back(ModelPartsFrom(config, j));
        return Detector(config, std::move(model));
    } catch (const DatasetError&) {
        throw;
    } catch (const std::exception& e) {
        throw DatasetError(path, std::string("damaged or inconsistent model file: ") + e.what());
    }
}

}  // namespace frustum3d
