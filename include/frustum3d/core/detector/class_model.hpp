#pragma once
// One model of the detector (detector.hpp routes each proposal to its class's model): steps 1-3
// for a proposal (Observe), and step 4 (Regress) from its learned parts. The parts are learned by
// TrainModel (model_trainer.hpp) or read from a model file.

#include "frustum3d/core/detector/detector_config.hpp"
#include "frustum3d/core/detector/observation.hpp"
#include "frustum3d/core/geometry/camera.hpp"
#include "frustum3d/core/geometry/frustum.hpp"
#include "frustum3d/core/segmentation/ground_map.hpp"

namespace frustum3d {

/// The box used when a frustum holds no points, learned from the training set.
struct PriorBox {
    double depth = 15.0;               ///< distance along the frustum axis [m]
    double w = 1.9, l = 4.5, h = 1.7;  ///< size [m]
};

/// The learned parts of one model: what training makes and a model file keeps.
struct ModelParts {
    FeatureExtractor features;  ///< the feature blocks' scalers / PCA
    BoxRegressor regressor;     ///< step 4's learners
    PriorBox prior;             ///< for empty frustums
    ClusterScorer scorer;       ///< the learned cluster choice (rule kLearned)
    ClusterScorer confidence;   ///< the detection confidence (rule kLearned)
    FrontChooser front;         ///< the front check
    AxisChooser axis;           ///< the axis check
};

/// What one proposal's steps 1-3 share with the rest of its frame: the frame's ground, its camera's
/// projection of the scan, the scan's point blocks.
struct FrameView {
    const PointsView* points = nullptr;
    const PinholeCamera* camera = nullptr;
    const ProjectedPoints* projected = nullptr;  ///< the scan in `camera`
    const GroundMap* ground = nullptr;
    const PointBlocks* blocks = nullptr;  ///< the scan's, for the scan growth
    FrameContext context;
};

class ClassModel {
  public:
    /// Untrained (its observations are for training). Throws std::invalid_argument for a
    /// configuration that CheckDetectorConfig refuses, or one with classes (a router's).
    explicit ClassModel(DetectorConfig config = {});
    /// A trained model from its parts (model files, TrainModel). Throws std::invalid_argument when
    /// the regressors and the feature extractor disagree in size.
    ClassModel(DetectorConfig config, ModelParts parts);

    const DetectorConfig& config() const { return config_; }
    bool fitted() const { return parts_.regressor.fitted() && parts_.features.fitted(); }

    /// Steps 1-3 for one proposal of a frame. Thread-safe (const); the scratch is per thread.
    /// `trace`, when given, receives a copy of the point sets (for pictures).
    void Observe(const FrameView& frame, const Proposal2D& proposal, ObjectObservation* observation,
                 ObjectTrace* trace = nullptr) const;

    /// What training needs of one observation and its true box: the candidates' cues, and the raw
    /// features of each candidate the fit may use (the right one when the box learners fit on
    /// it; every candidate while the choice is deferred; else the chosen one).
    TrainingSample Sample(const ObjectObservation& observation, const Box3D& truth) const;

    /// Step 4 for one observation. Throws std::logic_error when untrained.
    Detection Regress(const ObjectObservation& observation, double score_2d,
                      StageTimes* times = nullptr) const;

    /// The candidate an observation's box is made from: the scorer's pick for a deferred choice
    /// (once trained), else the observation's own chosen_candidate.
    int ChosenCandidate(const ObjectObservation& observation) const;

    const FeatureExtractor& features() const { return parts_.features; }
    const BoxRegressor& regressor() const { return parts_.regressor; }
    const PriorBox& prior() const { return parts_.prior; }
    const ClusterScorer& scorer() const { return parts_.scorer; }
    /// The learned detection confidence (rule kLearned): from the chosen candidate's cues, how
    /// likely it is the object's right cluster (the scorer's learner kind). Unfitted for the fixed
    /// rules, for model files written without it, and when training had one kind of example.
    const ClusterScorer& confidence() const { return parts_.confidence; }
    /// The front check (front_choice.hpp): unfitted when it is off, or when training had fewer
    /// than its min_objects objects (null in the model file).
    const FrontChooser& front_chooser() const { return parts_.front; }
    /// The axis check (axis_choice.hpp): unfitted when it is off, or when training had fewer than
    /// its min_objects objects (absent from the model file).
    const AxisChooser& axis_chooser() const { return parts_.axis; }

  private:
    struct Scratch;  // per-thread buffers of Observe
    struct ChosenCluster {
        int candidate = -1;
        int points = 0;
        const BoxAnchor* anchor = nullptr;
        const Eigen::VectorXd* raw_features = nullptr;
    };
    // What Sample and Regress describe of an observation: its own fields, or for a deferred
    // choice the scorer's candidate.
    ChosenCluster Chosen(const ObjectObservation& observation) const;
    // Candidate k of an observation (-1 or its own chosen_candidate: the observation's fields).
    ChosenCluster Candidate(const ObjectObservation& observation, int k) const;
    // The learned confidence of a candidate of an observation, in [kMinConfidence, 1] (see
    // DetectionScore for fallbacks and the prior box); 1 without a fitted confidence.
    double Confidence(const ObjectObservation& observation, int candidate) const;
    // Step 2's cluster choice for one frustum: fills the observation's candidates and choice
    // fields and `chosen`; returns the chosen DBSCAN label (-1 for a fallback).
    int Segment(const PointsView& points, const std::vector<int>& object,
                const std::vector<int>& labels, const CueContext& cue_context,
                ObjectObservation* observation, std::vector<int>* chosen) const;
    // Step 3 for a cluster's points (LiDAR frame; moved into the object frame when configured,
    // in place) given their centroid (LiDAR frame): its raw features and step 4's anchor (LiDAR
    // frame). `candidate`, when given, is the cluster's candidate: its grown points join the
    // outline.
    void Describe(Points* cluster, const Eigen::Vector3d& centroid, const Transform& T_object_lidar,
                  const FeatureContext& context, FeatureWorkspace* workspace, Eigen::VectorXd* raw,
                  BoxAnchor* anchor, const ClusterCandidate* candidate) const;
    // Grows the candidates the front check may read through the scan (ScanGrowthConfig): the
    // chosen one, or every one.
    void GrowCandidates(const FrameView& frame, const GroundPlane& plane, bool every_candidate,
                        ObjectObservation* observation, Scratch* scratch) const;

    DetectorConfig config_;
    ModelParts parts_;
};

}  // namespace frustum3d
