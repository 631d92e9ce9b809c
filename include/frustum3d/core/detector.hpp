#pragma once
// The method of the paper, composed:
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

#include "frustum3d/core/axis_choice.hpp"
#include "frustum3d/core/box_fit.hpp"
#include "frustum3d/core/box_regressor.hpp"
#include "frustum3d/core/cluster_choice.hpp"
#include "frustum3d/core/cluster_scorer.hpp"
#include "frustum3d/core/cluster_split.hpp"
#include "frustum3d/core/dbscan.hpp"
#include "frustum3d/core/features.hpp"
#include "frustum3d/core/front_choice.hpp"
#include "frustum3d/core/frustum.hpp"
#include "frustum3d/core/ground.hpp"
#include "frustum3d/core/ground_map.hpp"
#include "frustum3d/core/projection_fit.hpp"

namespace frustum3d {

/// Where steps 3-4 describe and regress the object.
enum class ObjectFrame {
    kLidar,   ///< the LiDAR frame as it is (paper)
    kObject,  ///< rotated about the LiDAR up axis so that the frustum's central ray is +x, with
              ///< heights from the frame's ground plane: one car looks the same at every bearing
              ///< and mounting height, and its heading is regressed relative to the ray
};

/// The geometric heading: the cluster's L-shape rectangle (lshape.hpp) gives the heading up to
/// pi/2; the learners' heading says which of its four directions it is (which edge is the length,
/// which end the front). The predicted heading moves to the nearest of the four when it is within
/// `max_difference_deg` of it and the cluster has enough points for the rectangle to be trusted.
struct HeadingSnapConfig {
    double max_difference_deg = 0.0;  ///< [deg] 0 = off (the default and the paper)
    int min_points = 20;              ///< clusters with fewer points keep the learned heading
};

/// Where step 4 regresses from, beyond the features: the centre's reference point, and the
/// geometric heading the learned one may snap to.
struct BoxAnchor {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< LiDAR frame: the centroid or amodal
    double lshape_heading = 0.0;  ///< the L-shape's longer edge, in the object frame [rad]
    bool lshape_valid = false;    ///< false when the snap is off or the cluster is too small
    /// (x, y) of the cluster's points in the frame steps 3-4 work in, for the box fit (empty when
    /// the fit is off).
    BevFootprint footprint;
    /// The cluster's outline for the front check (no points when the check is off).
    ClusterOutline outline;
};

struct DetectorConfig {
    FrustumConfig frustum;                     ///< step 1
    GroundConfig ground;                       ///< step 2: ground removal
    DbscanConfig dbscan;                       ///< step 2: segmentation
    ClusterSplitConfig split;                  ///< step 2: oversized clusters segmented again
    ClusterChoiceConfig cluster;               ///< step 2: which cluster is the object
    ClusterScorerConfig scorer;                ///< step 2: the learned choice (rule kLearned)
    FeatureConfig features;                    ///< step 3
    BoxRegressorConfig regression;             ///< step 4
    ObjectFrame frame = ObjectFrame::kObject;  ///< steps 3-4
    /// Regression::Centre::kAmodalOffset: the vehicle size the anchor grows the visible rectangle
    /// to [m].
    double anchor_length = 4.5;
    double anchor_width = 1.9;
    HeadingSnapConfig heading_snap;      ///< step 4: the learned heading onto the L-shape's
    AxisChoiceConfig axis_choice;        ///< step 4: the learned axis or the cluster's rectangle's
    FrontChoiceConfig front_choice;      ///< step 4: the learned heading or its reverse
    ProjectionFitConfig projection_fit;  ///< step 4: the depth the 2D box implies (sparse ones)
    BoxFitConfig box_fit;                ///< step 4: the box moved along its ray to hold the points

    /// Per-class models: one model per detection class here, each with its own learners, cluster
    /// scorer and prior box, and (class_settings) its class's segmentation and size anchor
    /// (class_settings.hpp); a proposal goes to its class's model. Empty: one model for every
    /// class (the paper).
    std::vector<std::string> classes;
    bool class_settings = true;  ///< per-class models: ClassConfig's class-aware settings
    /// Per-class models: a class with fewer training objects with points is skipped by Fit (and
    /// listed in Detector::skipped()); its proposals get no box. A detector of one class trains
    /// it on any number (>= 1).
    int min_class_objects = 30;

    /// The paper's method throughout: largest cluster, fixed DBSCAN settings, ESF (20000 samples)
    /// + statistics, SVR with absolute centre and raw yaw, the LiDAR frame.
    static DetectorConfig Paper();
};

/// What the detector may know of a frame besides its points and cameras.
struct FrameContext {
    /// LiDAR -> ego (the vehicle: x forward, y left, z up). Sensors differ in their own axes
    /// (PandaSet's LiDAR has y forward, KITTI's Velodyne x forward): bearings count from here.
    Transform T_ego_lidar = Transform::Identity();
    /// Observing for training: the front check's outline of every candidate is made whole
    /// (ScanGrowthConfig), since training may describe any of them (the right one, or each when
    /// the choice waits for the scorer). Detecting reads the chosen one's only. An untrained
    /// detector's observations are for training: they get every candidate's either way.
    bool every_candidate_outline = false;
};

/// A 2D box in one camera: the input of step 1.
struct Proposal2D {
    Proposal2D() = default;
    Proposal2D(int camera_index, const Box2D& box_px, double score_2d = 1.0,
               std::string detection_class_name = {})
        : camera(camera_index),
          box(box_px),
          score(score_2d),
          detection_class(std::move(detection_class_name)) {}

    int camera = 0;      ///< index into the frame's cameras
    Box2D box;           ///< [px]
    double score = 1.0;  ///< 2D confidence
    /// A per-class detector sends the proposal to this class's model (empty: its only model).
    std::string detection_class;
};

/// Wall time of one object's stages [ms].
struct ObjectTimes {
    float frustum_ms = 0.0f;       ///< crop (the per-camera projection is per frame)
    float ground_ms = 0.0f;        ///< ground removal (the plane fit is per frame)
    float segmentation_ms = 0.0f;  ///< DBSCAN + cluster choice
    float features_ms = 0.0f;      ///< raw features (+ scaling at regression time)
    float regression_ms = 0.0f;    ///< learner prediction
};

/// What steps 1-3 make of one proposal.
struct ObjectObservation {
    int frustum_points = 0;  ///< step 1
    int object_points = 0;   ///< after ground removal
    int cluster_points = 0;  ///< in the chosen cluster (or the fallback)
    int clusters = 0;        ///< DBSCAN clusters in the frustum
    bool fallback = false;   ///< no cluster: every non-ground point was used
    bool empty = false;      ///< nothing left: step 4 answers with the prior box on the axis
    FrustumAxis axis;        ///< the frustum's central ray
    /// LiDAR frame -> the frame steps 3-4 work in (identity for ObjectFrame::kLidar).
    Transform T_object_lidar = Transform::Identity();
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< of the chosen points
    /// Where step 4 regresses the centre from, and the geometric heading.
    BoxAnchor anchor;
    Eigen::VectorXd raw_features;  ///< FeatureExtractor::RawFeatures
    /// The largest DBSCAN clusters (ClusterScorerConfig::max_candidates), largest first, with
    /// their cues under the learned rule. Once the choice is made (not deferred) each keeps at
    /// most 512 of its points, an even subsample: the right-cluster measure needs no more. Fit
    /// wants the observations of an untrained detector.
    std::vector<ClusterCandidate> candidates;
    int chosen_candidate = -1;  ///< the candidate of the fields above (-1: fallback or empty)
    /// Rule kLearned before the scorer is trained: Fit / Regress choose, and describe the chosen
    /// candidate from its points when it is not the one above (the fields above hold the
    /// nearest-to-axis candidate meanwhile).
    bool choice_deferred = false;
    FeatureContext feature_context;  ///< what step 3 knew besides the points
    ProposalView proposal_view;      ///< the 2D box as its camera sees it (step 4's constraint)
    ObjectTimes times;               ///< steps 1-3
    /// A per-class detector: the class model that observed it (Detector::classes() index).
    int class_model = -1;
};

/// One training object reduced to what Detector::Fit reads: no points, so that 10^5-10^6 of them
/// fit in memory and in an observation store (io/observation_store.hpp). Made by
/// Detector::Sample from an observation of an untrained detector and the object's true box.
struct TrainingSample {
    std::string detection_class;   ///< a per-class detector fits each class's model on its own
    Box3D truth;                   ///< LiDAR frame
    double truth_depth = 0.0;      ///< the true centre's depth along the frustum's ray (prior) [m]
    bool empty = true;             ///< no point: only the prior box learns from it
    bool choice_deferred = false;  ///< ObjectObservation::choice_deferred
    int chosen_candidate = -1;     ///< ObjectObservation::chosen_candidate
    int right_candidate = -1;      ///< the candidate holding most of the true box's points, or -1
    /// LiDAR frame -> the frame steps 3-4 work in.
    Transform T_object_lidar = Transform::Identity();
    /// Rule kLearned: the cues of every candidate, one row each (kNumClusterCues columns).
    Eigen::MatrixXd cues;
    /// The candidates Fit may describe the object with (a candidate index, or -1 for a fallback
    /// cluster), with one row of raw features and one centre anchor (LiDAR frame) each.
    std::vector<int> described;
    Eigen::MatrixXd raw_features;
    std::vector<Eigen::Vector3d> anchors;
    /// Each described candidate's outline (the front check's training; empty when it is off).
    std::vector<ClusterOutline> outlines;
};

/// Which points steps 1-2 kept for one proposal, for pictures and debugging (indices into the
/// frame's points).
struct ObjectTrace {
    std::vector<int> frustum;  ///< step 1: inside the 2D box's frustum
    std::vector<int> object;   ///< after ground removal
    std::vector<int> labels;   ///< DBSCAN label of each `object` point (-1 = noise)
    std::vector<int> chosen;   ///< the object's points (the chosen cluster or the fallback)
    int chosen_label = -1;     ///< -1 for a fallback
};

/// Accumulated wall time per stage [ms] and the work it covered (per-frame work included).
struct StageTimes {
    double frustum_ms = 0.0;       ///< projection + crop
    double ground_ms = 0.0;        ///< plane fit (per frame) + removal
    double projection_ms = 0.0;    ///< of that frustum time: per-camera projection (per frame)
    double ground_fit_ms = 0.0;    ///< of that ground time: the plane fit (per frame)
    double segmentation_ms = 0.0;  ///< DBSCAN + cluster choice
    double features_ms = 0.0;      ///< raw features (+ scaling at regression time)
    double regression_ms = 0.0;    ///< learner prediction
    double motion_ms = 0.0;        ///< velocity from past scans (step 5a; not the detector's)
    int objects = 0;
    int frames = 0;
    void Add(const StageTimes& other);
};

/// The answer to one proposal.
struct Detection {
    Box3D box;               ///< LiDAR frame
    double score = 0.0;      ///< 2D score x cluster quality x confidence (DetectionScore)
    bool fallback = false;   ///< no cluster was found
    bool empty = false;      ///< no points at all: the prior box
    int candidate = -1;      ///< the observation's candidate the box describes (-1: fallback)
    int cluster_points = 0;  ///< points of the cluster the box describes
    HeadingSource heading_source = HeadingSource::kLearned;  ///< where its axis came from
    /// The front check's evidence for the box's front (FrontChoice::margin) [rad]; 0 without
    /// the check.
    double front_margin = 0.0;
    ObjectTimes times;  ///< steps 1-3 from the observation plus step 4
};

/// LiDAR -> object frame for a frustum: a rotation about the LiDAR z axis that turns the axis's
/// bearing to +x, and a shift along z that puts the ground plane's height at the sensor to 0
/// (no shift when the plane is invalid).
Transform ObjectFrameOf(const FrustumAxis& axis, const GroundPlane& plane);

/// A box moved by a transform that rotates about z only (and translates).
Box3D TransformBox(const Transform& T, const Box3D& box);

/// The learned heading moved onto the nearest of the anchor's four L-shape directions when within
/// the configured difference (unchanged when the anchor has no valid rectangle or the snap is off).
double SnapHeading(double learned, const BoxAnchor& anchor, const HeadingSnapConfig& config);

/// The score of the 3D box of one observation: the proposal's 2D score times the cluster's quality
/// n / (n + 10) for n cluster points (saturating towards 1) times `confidence`, halved for a
/// fallback cluster; 1 % of the 2D score times `confidence` for an empty frustum (the prior box).
/// Detector::Regress scores with this, the confidence being the learned one of the chosen
/// candidate (in [kMinConfidence, 1]), 0.5 for a fallback, kMinConfidence for the prior box, and 1
/// throughout for a model without it: so the prior box always scores below every box made from
/// points. `cluster_points` >= 0 overrides the observation's count (a deferred choice's pick).
double DetectionScore(double score_2d, const ObjectObservation& observation,
                      int cluster_points = -1, double confidence = 1.0);

/// The learned confidence's floor: a doubtful box keeps 2 % of its score.
inline constexpr double kMinConfidence = 0.02;

/// The box used when a frustum holds no points, learned from the training set.
struct PriorBox {
    double depth = 15.0;               ///< distance along the frustum axis [m]
    double w = 1.9, l = 4.5, h = 1.7;  ///< size [m]
};

/// A class that a per-class detector did not train: too few training objects.
struct SkippedClass {
    std::string detection_class;
    int objects = 0;  ///< its training objects with points
};

class Detector {
  public:
    /// Untrained; with config.classes, one untrained model per class (ClassConfig settings).
    explicit Detector(DetectorConfig config = {});
    /// A trained detector from its parts (model files).
    Detector(DetectorConfig config, FeatureExtractor features, BoxRegressor regressor,
             PriorBox prior, ClusterScorer scorer = {}, ClusterScorer confidence = {},
             FrontChooser front = {}, AxisChooser axis = {});
    /// A trained per-class detector from its class models, one per config.classes entry (those of
    /// skipped classes untrained). Throws std::invalid_argument when they do not match.
    Detector(DetectorConfig config, std::vector<Detector> class_models,
             std::vector<SkippedClass> skipped);

    const DetectorConfig& config() const { return config_; }
    /// Trained: its learners, or for a per-class detector those of at least one class.
    bool fitted() const;
    bool per_class() const { return !config_.classes.empty(); }
    /// A per-class detector's models, in config().classes order (empty otherwise).
    const std::vector<Detector>& class_models() const { return class_models_; }
    /// The classes Fit skipped for too few training objects (per-class detectors).
    const std::vector<SkippedClass>& skipped() const { return skipped_; }
    /// Whether proposals of this class get a box: always from one model for every class; from a
    /// per-class detector when it has the class's model and, once trained, that model is trained.
    bool Serves(std::string_view detection_class) const;

    /// Steps 1-3 for every proposal of one frame. The ground plane is fitted once per frame.
    /// Thread-safe (const): frames may be observed in parallel. `traces`, when given, receives
    /// one ObjectTrace per proposal (a copy of the point sets: for pictures, not the hot path).
    std::vector<ObjectObservation> Observe(const PointsView& points,
                                           const std::vector<PinholeCamera>& cameras,
                                           const std::vector<Proposal2D>& proposals,
                                           StageTimes* times = nullptr,
                                           std::vector<ObjectTrace>* traces = nullptr,
                                           const FrameContext& frame = {}) const;

    /// Training: a per-class detector fits each class's model on the samples of that class
    /// (skipping classes with fewer than min_class_objects objects with points). Each model,
    /// under rule kLearned, first fits the cluster scorer on the candidates of the
    /// training frustums (the right one holds most of the true box's points); then fits the
    /// feature scalers / PCA and the regressors (step 4) on the chosen clusters of the training
    /// objects and their ground-truth boxes. Observations marked `empty` are left out of the
    /// regression (they have no features) but count for the prior box.
    /// `features_seconds` / `regression_seconds`, when given, receive the two fits' wall times.
    void Fit(const std::vector<const ObjectObservation*>& observations,
             const std::vector<Box3D>& boxes, double* features_seconds = nullptr,
             double* regression_seconds = nullptr);

    /// The same fit from training samples: Fit(observations, boxes) is Fit of their Samples.
    void Fit(const std::vector<TrainingSample>& samples, double* features_seconds = nullptr,
             double* regression_seconds = nullptr);

    /// What Fit needs of one observation and its true box: the candidates' cues, and the raw
    /// features of each candidate the fit may use (the right one when the box learners fit on
    /// it; every candidate while the choice is deferred; else the chosen one).
    TrainingSample Sample(const ObjectObservation& observation, const Box3D& truth) const;

    /// Step 4, inference for one observation. Throws std::logic_error when untrained (or its
    /// class's model is).
    Detection Regress(const ObjectObservation& observation, double score_2d,
                      StageTimes* times = nullptr) const;

    /// All four steps for the proposals of one frame.
    std::vector<Detection> Detect(const PointsView& points,
                                  const std::vector<PinholeCamera>& cameras,
                                  const std::vector<Proposal2D>& proposals,
                                  StageTimes* times = nullptr,
                                  const FrameContext& frame = {}) const;

    /// One model's parts (a per-class detector's own are empty: see class_models()).
    const FeatureExtractor& features() const { return features_; }
    const BoxRegressor& regressor() const { return regressor_; }
    const PriorBox& prior() const { return prior_; }
    const ClusterScorer& scorer() const { return scorer_; }
    /// The learned detection confidence (rule kLearned): from the chosen candidate's cues, how
    /// likely it is the object's right cluster (the scorer's learner kind). Unfitted for the fixed
    /// rules, for model files written without it, when training had only one kind of example,
    /// and on a per-class detector itself (each class model has its own).
    const ClusterScorer& confidence() const { return confidence_; }
    /// The front check (front_choice.hpp): unfitted when it is off, when training had fewer than
    /// its min_objects objects (null in the model file), and on a per-class detector itself.
    const FrontChooser& front_chooser() const { return front_; }
    /// The axis check (axis_choice.hpp): unfitted when it is off, when training had fewer than
    /// its min_objects objects (absent from the model file), and on a per-class detector itself.
    const AxisChooser& axis_chooser() const { return axis_; }

    /// The candidate an observation's box is made from: the scorer's pick for a deferred choice
    /// (once trained), else the observation's own chosen_candidate.
    int ChosenCandidate(const ObjectObservation& observation) const;

  private:
    struct ObserveBuffers;  // per-call scratch of ObserveProposal
    // Steps 1-3 for one proposal, given its camera's projection and the frame's ground.
    void ObserveProposal(const PointsView& points, const PinholeCamera& camera,
                         const ProjectedPoints& projected, const GroundMap& ground,
                         const Proposal2D& proposal, const FrameContext& frame,
                         ObserveBuffers* buffers, ObjectObservation* observation,
                         ObjectTrace* trace) const;
    // A per-class detector's model index for a class; throws std::invalid_argument without one
    // (an empty class goes to the only model, when there is one).
    int ClassModelIndex(std::string_view detection_class) const;
    // The model that observed an observation (a class model, or this one).
    const Detector& ModelOf(const ObjectObservation& observation) const;
    void FitClassModels(const std::vector<TrainingSample>& samples, double* features_seconds,
                        double* regression_seconds);
    struct ChosenCluster {
        int candidate = -1;
        int points = 0;
        const BoxAnchor* anchor = nullptr;
        const Eigen::VectorXd* raw_features = nullptr;
    };
    // What Fit and Regress describe of an observation: its own fields, or for a deferred choice
    // the scorer's candidate.
    ChosenCluster Chosen(const ObjectObservation& observation) const;
    // Candidate k of an observation (-1 or its own chosen_candidate: the observation's fields).
    ChosenCluster Candidate(const ObjectObservation& observation, int k) const;
    // After the box learners: the axis check, on the training rows' described candidates (as
    // FitFront), with the learned axis of each row read out of fold (refitted on X's folds).
    void FitAxis(const std::vector<TrainingSample>& samples,
                 const std::vector<std::pair<size_t, Eigen::Index>>& rows, const Eigen::MatrixXd& X,
                 const std::vector<Box3D>& boxes, const std::vector<Box3D>& in_sample);
    void FitScorer(const std::vector<TrainingSample>& samples);
    // After FitScorer: the confidence, on the chosen candidate of every training frustum with
    // cues (1 when it is the right one, 0 when not or when no candidate holds the object).
    void FitConfidence(const std::vector<TrainingSample>& samples);
    // After the box learners: the front check, on both readings of the training objects'
    // described candidates (rows[r] = (sample, described index) of the learners' row r of X).
    // `boxes` and `in_sample` are the rows' true and in-sample learned boxes in the object frame.
    void FitFront(const std::vector<TrainingSample>& samples,
                  const std::vector<std::pair<size_t, Eigen::Index>>& rows,
                  const std::vector<Box3D>& boxes, const std::vector<Box3D>& in_sample);
    // The candidate a training sample's box would be made from: the scorer's pick for a deferred
    // choice, else the sample's own chosen_candidate (ChosenCandidate of its observation).
    int ChosenCandidate(const TrainingSample& sample) const;
    // The learned confidence of a candidate of an observation, in [kMinConfidence, 1] (see
    // DetectionScore for fallbacks and the prior box); 1 without a fitted confidence.
    double Confidence(const ObjectObservation& observation, int candidate) const;
    // Step 2's cluster choice for one frustum: fills the observation's candidates and choice
    // fields and `chosen`; returns the chosen DBSCAN label (-1 for a fallback).
    int Segment(const PointsView& points, const std::vector<int>& object,
                const std::vector<int>& labels, const CueContext& cue_context,
                ObjectObservation* observation, std::vector<int>* chosen) const;
    FeatureContext FeatureContextOf(const ObjectObservation& observation, const FrameContext& frame,
                                    const PinholeCamera& camera, const Box2D& box) const;
    // Step 3 for a cluster's points (LiDAR frame; moved into the object frame when configured,
    // in place) given their centroid (LiDAR frame): its raw features and step 4's anchor (LiDAR
    // frame).
    /// `candidate`, when given, is the cluster's candidate: its grown points join the outline.
    void Describe(Points* cluster, const Eigen::Vector3d& centroid, const Transform& T_object_lidar,
                  const FeatureContext& context, FeatureWorkspace* workspace, Eigen::VectorXd* raw,
                  BoxAnchor* anchor, const ClusterCandidate* candidate) const;
    /// Grows the candidates the front check may read through the scan (ScanGrowthConfig): the
    /// chosen one, or every one.
    void GrowCandidates(const PointsView& points, const GroundPlane& plane, bool every_candidate,
                        ObjectObservation* observation, ObserveBuffers* buffers) const;

    DetectorConfig config_;
    FeatureExtractor features_;
    BoxRegressor regressor_;
    PriorBox prior_;
    ClusterScorer scorer_;
    ClusterScorer confidence_;
    FrontChooser front_;
    AxisChooser axis_;
    std::vector<Detector> class_models_;  // per-class detectors, config_.classes order
    std::vector<SkippedClass> skipped_;
};

/// Whether a detector keeps each cluster's outline (the front check or the axis check is on).
bool KeepsOutlines(const DetectorConfig& config);

/// A detector's trained models with their class: {"", the detector} for one model of every class,
/// {class, its model} for each trained class model of a per-class detector.
std::vector<std::pair<std::string, const Detector*>> TrainedModels(const Detector& detector);

}  // namespace frustum3d
