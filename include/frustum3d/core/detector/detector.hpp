#pragma once
// The method of the paper, composed (the detector routes each proposal to its class's model,
// class_model.hpp, which runs the steps; model_trainer.hpp trains one):
//   1. a 2D box in a camera image defines a frustum: the LiDAR points that project inside it;
//   2. ground points are removed (a RANSAC plane per frame) and the frustum is segmented with
//      DBSCAN (range-adapted: min_samples falls with depth beyond 20 m); the object's cluster is
//      chosen (the paper: the largest; by default a learned scorer, cluster_scorer.hpp);
//   3. a global feature vector describes the cluster (feature blocks: ESF + statistics, scaled,
//      PCA-reduced; by default in the object frame, with the ray's bearing);
//   4. one learner per target (a support vector regressor) estimates the 3D box, which then moves
//      along its viewing ray until it holds its cluster's points (box_fit.hpp; not the paper's).
// Steps 1-3 ("Observe") need no training, except the learned choice, which an untrained detector
// defers to Fit / Regress; step 4 ("Regress") does. Inputs and outputs are in the LiDAR frame of
// the frame being processed.

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "frustum3d/core/detector/class_model.hpp"
#include "frustum3d/core/detector/detector_config.hpp"
#include "frustum3d/core/detector/observation.hpp"

namespace frustum3d {

/// A class that a per-class detector did not train: too few training objects.
struct SkippedClass {
    std::string detection_class;
    int objects = 0;  ///< its training objects with points
};

class Detector {
  public:
    /// Untrained: one model for every class, or with config.classes one per class (ClassConfig
    /// settings). Throws std::invalid_argument for a configuration CheckDetectorConfig refuses.
    explicit Detector(DetectorConfig config = {});
    /// A trained detector from its models (model files): one model for every class, or one per
    /// config.classes entry (those of skipped classes untrained). Throws std::invalid_argument
    /// when they do not match.
    Detector(DetectorConfig config, std::vector<ClassModel> models,
             std::vector<SkippedClass> skipped = {});

    const DetectorConfig& config() const { return config_; }
    /// Trained: its model, or for a per-class detector at least one class's.
    bool fitted() const;
    bool per_class() const { return !config_.classes.empty(); }
    /// The models: one per config().classes entry, in that order, or the one model of every
    /// class.
    const std::vector<ClassModel>& models() const { return models_; }
    /// The classes Fit skipped for too few training objects (per-class detectors).
    const std::vector<SkippedClass>& skipped() const { return skipped_; }
    /// Whether proposals of this class get a box: always from one model for every class; from a
    /// per-class detector when it has the class's model and, once trained, that model is trained.
    bool Serves(std::string_view detection_class) const;

    /// Steps 1-3 for every proposal of one frame. The ground is fitted once per frame and each
    /// camera's projection made once. Thread-safe (const): frames may be observed in parallel.
    /// `traces`, when given, receives one ObjectTrace per proposal (a copy of the point sets: for
    /// pictures, not the hot path). Throws std::invalid_argument for a proposal of a class
    /// without a model, or of a camera out of range.
    std::vector<ObjectObservation> Observe(const PointsView& points,
                                           const std::vector<PinholeCamera>& cameras,
                                           const std::vector<Proposal2D>& proposals,
                                           StageTimes* times = nullptr,
                                           std::vector<ObjectTrace>* traces = nullptr,
                                           const FrameContext& frame = {}) const;

    /// Training (model_trainer.hpp): each class's model on the samples of that class (a
    /// per-class detector skips classes with fewer than min_class_objects objects with points).
    /// `features_seconds` / `regression_seconds`, when given, receive the fits' wall times.
    void Fit(const std::vector<TrainingSample>& samples, double* features_seconds = nullptr,
             double* regression_seconds = nullptr);
    /// The same from observations of this (untrained) detector and their true boxes.
    void Fit(const std::vector<const ObjectObservation*>& observations,
             const std::vector<Box3D>& boxes, double* features_seconds = nullptr,
             double* regression_seconds = nullptr);

    /// What Fit needs of one observation and its true box (ClassModel::Sample), with its class.
    TrainingSample Sample(const ObjectObservation& observation, const Box3D& truth) const;

    /// Step 4 for one observation, by the model that observed it. Throws std::logic_error when
    /// untrained (or its class's model is).
    Detection Regress(const ObjectObservation& observation, double score_2d,
                      StageTimes* times = nullptr) const;

    /// All four steps for the proposals of one frame.
    std::vector<Detection> Detect(const PointsView& points,
                                  const std::vector<PinholeCamera>& cameras,
                                  const std::vector<Proposal2D>& proposals,
                                  StageTimes* times = nullptr,
                                  const FrameContext& frame = {}) const;

    /// The candidate an observation's box is made from (ClassModel::ChosenCandidate).
    int ChosenCandidate(const ObjectObservation& observation) const;

  private:
    // A per-class detector's model index for a class; throws std::invalid_argument without one
    // (an empty class goes to the only model, when there is one).
    int ModelIndex(std::string_view detection_class) const;
    // The model that observed an observation.
    const ClassModel& ModelOf(const ObjectObservation& observation) const;
    void FitClassModels(const std::vector<TrainingSample>& samples, double* features_seconds,
                        double* regression_seconds);

    DetectorConfig config_;
    std::vector<ClassModel> models_;  // config_.classes order, or the one model
    std::vector<SkippedClass> skipped_;
};

/// A detector's trained models with their class: {"", the model} for one model of every class,
/// {class, its model} for each trained class model of a per-class detector.
std::vector<std::pair<std::string, const ClassModel*>> TrainedModels(const Detector& detector);

}  // namespace frustum3d
