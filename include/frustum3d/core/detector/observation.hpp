#pragma once
// What flows through the detector (detector.hpp): its input (a frame's context, the 2D proposals),
// what steps 1-3 make of a proposal (an observation), what training keeps of it (a sample), and
// the answer (a detection), with the time each stage took.

#include <string>
#include <utility>
#include <vector>

#include "frustum3d/core/base/types.hpp"
#include "frustum3d/core/detector/axis_choice.hpp"
#include "frustum3d/core/detector/front_choice.hpp"
#include "frustum3d/core/features/features.hpp"
#include "frustum3d/core/geometry/box3d.hpp"
#include "frustum3d/core/geometry/box_fit.hpp"
#include "frustum3d/core/geometry/projection_fit.hpp"
#include "frustum3d/core/segmentation/cluster_choice.hpp"
#include "frustum3d/core/segmentation/cluster_scorer.hpp"

namespace frustum3d {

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

/// Where step 4 regresses from, beyond the features: the centre's reference point, and what the
/// box fit and the checks read of the cluster.
struct BoxAnchor {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< LiDAR frame: the cluster's centroid
    /// (x, y) of the cluster's points in the frame steps 3-4 work in, for the box fit (empty when
    /// the fit is off).
    BevFootprint footprint;
    /// The cluster's outline for the front check (no points when the check is off).
    ClusterOutline outline;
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

}  // namespace frustum3d
