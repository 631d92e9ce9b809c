// The per-class side of Detector: one model per detection class, each proposal sent to its
// class's model, each model fitted on its class's training objects.

#include <algorithm>
#include <map>
#include <stdexcept>

#include "frustum3d/core/detector.hpp"
#include "frustum3d/core/text.hpp"

namespace frustum3d {

Detector::Detector(DetectorConfig config, std::vector<Detector> class_models,
                   std::vector<SkippedClass> skipped)
    : config_(std::move(config)),
      features_(config_.features),
      class_models_(std::move(class_models)),
      skipped_(std::move(skipped)) {
    if (config_.classes.empty() || class_models_.size() != config_.classes.size()) {
        throw std::invalid_argument("detector: " + std::to_string(class_models_.size()) +
                                    " class models for " + std::to_string(config_.classes.size()) +
                                    " classes");
    }
    CheckGroundConfig(config_.ground);  // the frame-level settings the class models share
    for (const Detector& model : class_models_) {
        if (model.per_class()) throw std::invalid_argument("detector: a class model has classes");
    }
}

bool Detector::fitted() const {
    if (!per_class()) return regressor_.fitted() && features_.fitted();
    return std::any_of(class_models_.begin(), class_models_.end(),
                       [](const Detector& model) { return model.fitted(); });
}

bool Detector::Serves(std::string_view detection_class) const {
    if (!per_class()) return true;
    const auto at = std::find(config_.classes.begin(), config_.classes.end(), detection_class);
    if (at == config_.classes.end()) return false;
    const Detector& model = class_models_[size_t(at - config_.classes.begin())];
    return model.fitted() || !fitted();
}

int Detector::ClassModelIndex(std::string_view detection_class) const {
    if (detection_class.empty() && config_.classes.size() == 1) return 0;
    const auto at = std::find(config_.classes.begin(), config_.classes.end(), detection_class);
    if (at == config_.classes.end()) {
        throw std::invalid_argument("detector: no model for class '" +
                                    std::string(detection_class) + "' (the model has " +
                                    Join(config_.classes, ", ") + ")");
    }
    return int(at - config_.classes.begin());
}

const Detector& Detector::ModelOf(const ObjectObservation& observation) const {
    if (!per_class()) return *this;
    if (observation.class_model < 0 || size_t(observation.class_model) >= class_models_.size()) {
        throw std::invalid_argument(
            "detector: the observation was made by another detector (class "
            "model " +
            std::to_string(observation.class_model) + ")");
    }
    const Detector& model = class_models_[size_t(observation.class_model)];
    if (fitted() && !model.fitted()) {
        throw std::logic_error("detector: the model of class '" +
                               config_.classes[size_t(observation.class_model)] +
                               "' was not trained (too few training objects)");
    }
    return model;
}

void Detector::FitClassModels(const std::vector<TrainingSample>& samples, double* features_seconds,
                              double* regression_seconds) {
    // A one-class detector fits on `samples` as they are; several classes need their own lists.
    const bool one_class = config_.classes.size() == 1;
    std::vector<std::vector<TrainingSample>> per_class(one_class ? 0 : config_.classes.size());
    for (const TrainingSample& sample : samples) {
        const int k = ClassModelIndex(sample.detection_class);  // throws for a class without model
        if (!one_class) per_class[size_t(k)].push_back(sample);
    }
    std::vector<Detector> models;
    std::vector<SkippedClass> skipped;
    std::vector<std::string> trained;
    double features_s = 0.0, regression_s = 0.0;
    for (size_t k = 0; k < config_.classes.size(); ++k) {
        const std::vector<TrainingSample>& class_samples = one_class ? samples : per_class[k];
        const int with_points =
            int(std::count_if(class_samples.begin(), class_samples.end(),
                              [](const TrainingSample& s) { return !s.empty; }));
        Detector model(class_models_[k].config());
        // The only class trains on what it has: skipping it would leave nothing.
        const int needed = one_class ? 1 : std::max(1, config_.min_class_objects);
        if (with_points < needed) {
            skipped.push_back({config_.classes[k], with_points});
        } else {
            double f = 0.0, r = 0.0;
            model.Fit(class_samples, &f, &r);
            features_s += f;
            regression_s += r;
            trained.push_back(config_.classes[k]);
        }
        models.push_back(std::move(model));
    }
    if (trained.empty()) {
        std::string counts;
        for (const SkippedClass& c : skipped) {
            counts +=
                (counts.empty() ? "" : ", ") + c.detection_class + " " + std::to_string(c.objects);
        }
        throw std::invalid_argument(
            "detector fit: no class has enough training objects with "
            "points (" +
            counts + ")");
    }
    class_models_ = std::move(models);
    skipped_ = std::move(skipped);
    if (features_seconds != nullptr) *features_seconds = features_s;
    if (regression_seconds != nullptr) *regression_seconds = regression_s;
}

std::vector<std::pair<std::string, const Detector*>> TrainedModels(const Detector& detector) {
    if (!detector.per_class()) return {{"", &detector}};
    std::vector<std::pair<std::string, const Detector*>> models;
    for (size_t k = 0; k < detector.class_models().size(); ++k) {
        const Detector& model = detector.class_models()[k];
        if (model.fitted()) models.emplace_back(detector.config().classes[k], &model);
    }
    return models;
}

}  // namespace frustum3d
