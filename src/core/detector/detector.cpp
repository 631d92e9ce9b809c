#include "frustum3d/core/detector/detector.hpp"

#include <algorithm>
#include <stdexcept>

#include "frustum3d/core/base/text.hpp"
#include "frustum3d/core/base/timer.hpp"
#include "frustum3d/core/detector/class_settings.hpp"
#include "frustum3d/core/detector/model_trainer.hpp"

namespace frustum3d {

Detector::Detector(DetectorConfig config) : config_(std::move(config)) {
    CheckDetectorConfig(config_);
    if (!per_class()) {
        models_.emplace_back(config_);
        return;
    }
    for (const std::string& name : config_.classes)
        models_.emplace_back(ClassConfig(config_, name));
}

Detector::Detector(DetectorConfig config, std::vector<ClassModel> models,
                   std::vector<SkippedClass> skipped)
    : config_(std::move(config)), models_(std::move(models)), skipped_(std::move(skipped)) {
    CheckDetectorConfig(config_);  // the frame-level settings the models share
    const size_t expected = per_class() ? config_.classes.size() : 1;
    if (models_.size() != expected) {
        throw std::invalid_argument("detector: " + std::to_string(models_.size()) + " models for " +
                                    (per_class() ? std::to_string(expected) + " classes"
                                                 : std::string("one model of every class")));
    }
}

bool Detector::fitted() const {
    return std::any_of(models_.begin(), models_.end(),
                       [](const ClassModel& model) { return model.fitted(); });
}

bool Detector::Serves(std::string_view detection_class) const {
    if (!per_class()) return true;
    const auto at = std::find(config_.classes.begin(), config_.classes.end(), detection_class);
    if (at == config_.classes.end()) return false;
    const ClassModel& model = models_[size_t(at - config_.classes.begin())];
    return model.fitted() || !fitted();
}

int Detector::ModelIndex(std::string_view detection_class) const {
    if (detection_class.empty() && config_.classes.size() == 1) return 0;
    const auto at = std::find(config_.classes.begin(), config_.classes.end(), detection_class);
    if (at == config_.classes.end()) {
        throw std::invalid_argument("detector: no model for class '" +
                                    std::string(detection_class) + "' (the model has " +
                                    Join(config_.classes, ", ") + ")");
    }
    return int(at - config_.classes.begin());
}

const ClassModel& Detector::ModelOf(const ObjectObservation& observation) const {
    if (!per_class()) return models_.front();
    if (observation.class_model < 0 || size_t(observation.class_model) >= models_.size()) {
        throw std::invalid_argument(
            "detector: the observation was made by another detector (class "
            "model " +
            std::to_string(observation.class_model) + ")");
    }
    const ClassModel& model = models_[size_t(observation.class_model)];
    if (fitted() && !model.fitted()) {
        throw std::logic_error("detector: the model of class '" +
                               config_.classes[size_t(observation.class_model)] +
                               "' was not trained (too few training objects)");
    }
    return model;
}

std::vector<ObjectObservation> Detector::Observe(const PointsView& points,
                                                 const std::vector<PinholeCamera>& cameras,
                                                 const std::vector<Proposal2D>& proposals,
                                                 StageTimes* times,
                                                 std::vector<ObjectTrace>* traces,
                                                 const FrameContext& frame) const {
    StageTimes local;
    if (traces != nullptr) traces->assign(proposals.size(), ObjectTrace{});
    local.frames = 1;
    local.objects = int(proposals.size());
    std::vector<ObjectObservation> observations(proposals.size());
    // Each proposal's model, before any work: a class without one is an error of the caller.
    std::vector<int> models(proposals.size(), -1);
    for (size_t p = 0; p < proposals.size(); ++p) {
        if (per_class()) models[p] = ModelIndex(proposals[p].detection_class);
    }

    // Step 2 needs the ground plane of the whole frame: fitted once, used by every frustum (the
    // class models share the frame-level settings).
    Stopwatch watch;
    thread_local GroundMap ground;  // its buffers keep their capacity from frame to frame
    ground.Fit(points, FitGroundPlane(points, config_.ground), config_.ground);
    local.ground_fit_ms = watch.Milliseconds();
    local.ground_ms += local.ground_fit_ms;

    // Step 1: each camera's projection once, then one crop per proposal.
    watch.Restart();
    // Per thread, so that the index buffers keep their capacity from frame to frame.
    thread_local std::vector<ProjectedPoints> projected;
    if (projected.size() < cameras.size()) projected.resize(cameras.size());
    std::vector<bool> needed(cameras.size(), false);
    for (const Proposal2D& proposal : proposals) {
        if (proposal.camera < 0 || size_t(proposal.camera) >= cameras.size()) {
            throw std::invalid_argument("proposal camera index " + std::to_string(proposal.camera) +
                                        " out of range");
        }
        needed[proposal.camera] = true;
    }
    PointBlocks blocks;
    ComputePointBlocks(points, &blocks);
    for (size_t c = 0; c < cameras.size(); ++c) {
        if (needed[c]) {
            ProjectPoints(points, cameras[c], &projected[c], kCropWindowMargin, &blocks);
        }
    }
    local.projection_ms = watch.Milliseconds();
    local.frustum_ms += local.projection_ms;

    FrameView view{&points, nullptr, nullptr, &ground, &blocks, frame};
    for (size_t p = 0; p < proposals.size(); ++p) {
        const Proposal2D& proposal = proposals[p];
        ObjectObservation& observation = observations[p];
        view.camera = &cameras[size_t(proposal.camera)];
        view.projected = &projected[size_t(proposal.camera)];
        models_[size_t(std::max(0, models[p]))].Observe(
            view, proposal, &observation, traces != nullptr ? &(*traces)[p] : nullptr);
        observation.class_model = models[p];
        local.frustum_ms += observation.times.frustum_ms;
        local.ground_ms += observation.times.ground_ms;
        local.segmentation_ms += observation.times.segmentation_ms;
        local.features_ms += observation.times.features_ms;
    }
    if (times != nullptr) times->Add(local);
    return observations;
}

void Detector::Fit(const std::vector<const ObjectObservation*>& observations,
                   const std::vector<Box3D>& boxes, double* features_seconds,
                   double* regression_seconds) {
    if (observations.size() != boxes.size()) {
        throw std::invalid_argument("detector fit: observations and boxes differ in count");
    }
    std::vector<TrainingSample> samples;
    samples.reserve(observations.size());
    for (size_t i = 0; i < observations.size(); ++i) {
        samples.push_back(Sample(*observations[i], boxes[i]));
    }
    Fit(samples, features_seconds, regression_seconds);
}

void Detector::Fit(const std::vector<TrainingSample>& samples, double* features_seconds,
                   double* regression_seconds) {
    if (per_class()) {
        FitClassModels(samples, features_seconds, regression_seconds);
        return;
    }
    models_.front() =
        TrainModel(models_.front().config(), samples, features_seconds, regression_seconds);
}

TrainingSample Detector::Sample(const ObjectObservation& observation, const Box3D& truth) const {
    TrainingSample sample = ModelOf(observation).Sample(observation, truth);
    if (per_class()) sample.detection_class = config_.classes[size_t(observation.class_model)];
    return sample;
}

Detection Detector::Regress(const ObjectObservation& observation, double score_2d,
                            StageTimes* times) const {
    return ModelOf(observation).Regress(observation, score_2d, times);
}

int Detector::ChosenCandidate(const ObjectObservation& observation) const {
    return ModelOf(observation).ChosenCandidate(observation);
}

void Detector::FitClassModels(const std::vector<TrainingSample>& samples, double* features_seconds,
                              double* regression_seconds) {
    // A one-class detector fits on `samples` as they are; several classes need their own lists.
    const bool one_class = config_.classes.size() == 1;
    std::vector<std::vector<TrainingSample>> per_class(one_class ? 0 : config_.classes.size());
    for (const TrainingSample& sample : samples) {
        const int k = ModelIndex(sample.detection_class);  // throws for a class without model
        if (!one_class) per_class[size_t(k)].push_back(sample);
    }
    std::vector<ClassModel> models;
    std::vector<SkippedClass> skipped;
    std::vector<std::string> trained;
    double features_s = 0.0, regression_s = 0.0;
    for (size_t k = 0; k < config_.classes.size(); ++k) {
        const std::vector<TrainingSample>& class_samples = one_class ? samples : per_class[k];
        const int with_points =
            int(std::count_if(class_samples.begin(), class_samples.end(),
                              [](const TrainingSample& s) { return !s.empty; }));
        const DetectorConfig& model_config = models_[k].config();
        // The only class trains on what it has: skipping it would leave nothing.
        const int needed = one_class ? 1 : std::max(1, config_.min_class_objects);
        if (with_points < needed) {
            skipped.push_back({config_.classes[k], with_points});
            models.emplace_back(model_config);
        } else {
            double f = 0.0, r = 0.0;
            models.push_back(TrainModel(model_config, class_samples, &f, &r));
            features_s += f;
            regression_s += r;
            trained.push_back(config_.classes[k]);
        }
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
    models_ = std::move(models);
    skipped_ = std::move(skipped);
    if (features_seconds != nullptr) *features_seconds = features_s;
    if (regression_seconds != nullptr) *regression_seconds = regression_s;
}

std::vector<Detection> Detector::Detect(const PointsView& points,
                                        const std::vector<PinholeCamera>& cameras,
                                        const std::vector<Proposal2D>& proposals, StageTimes* times,
                                        const FrameContext& frame) const {
    const std::vector<ObjectObservation> observations =
        Observe(points, cameras, proposals, times, nullptr, frame);
    std::vector<Detection> detections;
    detections.reserve(observations.size());
    for (size_t i = 0; i < observations.size(); ++i) {
        detections.push_back(Regress(observations[i], proposals[i].score, times));
    }
    return detections;
}

std::vector<std::pair<std::string, const ClassModel*>> TrainedModels(const Detector& detector) {
    if (!detector.per_class()) return {{"", &detector.models().front()}};
    std::vector<std::pair<std::string, const ClassModel*>> models;
    for (size_t k = 0; k < detector.models().size(); ++k) {
        const ClassModel& model = detector.models()[k];
        if (model.fitted()) models.emplace_back(detector.config().classes[k], &model);
    }
    return models;
}

}  // namespace frustum3d
