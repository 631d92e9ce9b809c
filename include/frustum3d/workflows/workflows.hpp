#pragma once
// Dataset-level work: observe every ground-truth object of a dataset (steps 1-3 of the method),
// train a detector on some objects, evaluate it on others, and split objects by the paper's
// protocol (random instances) or by scene.

#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "frustum3d/core/detector/detector.hpp"
#include "frustum3d/datasets/dataset.hpp"
#include "frustum3d/eval/paper_metrics.hpp"
#include "frustum3d/io/observation_store.hpp"
#include "frustum3d/proposals/proposal.hpp"

namespace frustum3d {

/// Which ground-truth objects are instances. By default every object of the chosen classes with
/// at least one LiDAR point and a visible 2D box; the paper's filters add visibility level 4
/// (KITTI: occlusion 0) and at least 100 frustum points after ground removal.
struct InstanceFilter {
    bool paper = false;
    int paper_min_visibility = 4;       ///< nuScenes visibility level (paper: 4 = 80-100 %)
    int paper_min_object_points = 100;  ///< frustum points after ground removal (paper: 100)
    std::string Describe() const;       ///< "default" or "paper (...)"
};

/// One observed ground-truth object.
struct ObjectRecord {
    size_t frame_index = 0;
    std::string scene;
    int64_t timestamp = 0;  ///< of the frame [us]; KITTI frames: 0 (then frame order counts)
    std::string sample_token;
    std::string camera;
    std::string annotation_token;
    std::string instance_token;
    std::string detection_class;
    Box2D box2d;
    Box3D gt_box;  ///< LiDAR frame
    int num_lidar_pts = -1;
    int visibility = 0;
    size_t object_index = 0;  ///< among its frame's objects
    ObjectObservation observation;
    /// CollectOptions::samples_only: the observation reduced to what training needs (the
    /// observation itself is then left empty).
    TrainingSample sample;
};

/// The scenes of shard `shard` of `shards` (0-based): over the scene names sorted, scene i goes to
/// shard i mod shards, whatever order the dataset lists them in. Throws std::invalid_argument
/// unless 0 <= shard < shards.
std::set<std::string> ScenesOfShard(std::vector<std::string> scenes, int shard, int shards);

/// The observation store of objects collected with CollectOptions::samples_only: each object's
/// identity and its training sample (moved out of `objects`), shard `shard` of `shards`.
ObservationStore StoreOfObjects(const DetectorConfig& config, const TrainingRecord& source,
                                int shard, int shards, std::vector<ObjectRecord>* objects);

/// What CollectObjects keeps and which frames it visits.
struct CollectOptions {
    /// Keep TrainingSamples (Detector::Sample) instead of whole observations: no points are kept,
    /// so 10^5-10^6 objects fit in memory.
    bool samples_only = false;
    int shard = 0;   ///< observe only the scenes of shard `shard` of `shards` (SceneInShard)
    int shards = 1;  ///< 1 = every scene
};

struct CollectResult {
    std::vector<ObjectRecord> objects;  ///< in frame order, then proposal order
    StageTimes times;                   ///< steps 1-3 over the whole dataset
    int frames = 0;
    int proposals = 0;             ///< ground-truth proposals formed
    int dropped_no_points = 0;     ///< objects without a LiDAR point
    int dropped_paper_filter = 0;  ///< objects the paper's filters removed
    int dropped_unmatched = 0;     ///< detector proposals matched to no annotation
    int dropped_no_model = 0;      ///< objects of a class the (per-class) detector has no model of
    double seconds = 0.0;          ///< wall time including loading
};

/// Proposals of a frame (ground truth, a detection file, a 2D detector). Called concurrently
/// for different frames.
using ProposalFunction = std::function<std::vector<Proposal>(const Frame&)>;

/// Observes every instance of a dataset with `detector`'s steps 1-3 (frames in parallel). The
/// proposals are the projected ground truth (`proposals`), or those of `propose` when given:
/// then only proposals matched to an annotation (annotation_index >= 0) become objects, with that
/// annotation's box as the truth, so a detector trains on the boxes it will see at test time.
CollectResult CollectObjects(const Dataset& dataset, const Detector& detector,
                             const GtProposalConfig& proposals, const InstanceFilter& filter,
                             int threads, const std::function<void(size_t, size_t)>& progress = {},
                             const ProposalFunction& propose = {},
                             const CollectOptions& options = {});

struct TrainTimes {
    double features_fit_s = 0.0;    ///< scalers + PCA
    double regression_fit_s = 0.0;  ///< SVRs
    double total_s = 0.0;
};

/// Fits a detector (config from `detector`) on training objects.
TrainTimes TrainDetector(const std::vector<const ObjectRecord*>& train, Detector* detector);

/// The same with more training samples beside the objects (observation stores of other datasets,
/// observed with the detector's steps 1-3: ObservedAlike). The objects come first.
TrainTimes TrainDetector(const std::vector<const ObjectRecord*>& train,
                         const std::vector<TrainingSample>& extra, Detector* detector);

/// Mean and standard deviation of per-object times [ms].
struct TimeSummary {
    double mean = 0.0;
    double std = 0.0;
};

/// The metrics of one part of an evaluated set.
struct MetricsGroup {
    std::string name;  ///< "0-10" (distance band [m]), "CAM_FRONT", "within 50 m"
    BoxMetrics metrics;
    int fallbacks = 0;  ///< objects of the group without a cluster
};

/// Distance bands (BEV distance of the true centre from the LiDAR) of EvalResult::by_distance [m].
inline constexpr double kDistanceBandEdges[] = {0.0, 10.0, 20.0, 30.0, 50.0, 80.0};

/// Clusters of at least this many points make EvalResult::dense.
inline constexpr int kDenseClusterPoints = 30;

struct EvalResult {
    BoxMetrics metrics;
    std::vector<MetricsGroup> by_distance;  ///< 0-10, 10-20, 20-30, 30-50, 50-80, 80+ m
    std::vector<MetricsGroup> by_camera;    ///< in name order
    MetricsGroup within_50m;                ///< nuScenes' car range
    /// Objects whose cluster has at least kDenseClusterPoints points: where a heading can be
    /// read from the shape, so where it is compared with the best constant axis.
    MetricsGroup dense;
    std::vector<Detection> detections;  ///< one per object, in input order
    int fallbacks = 0;                  ///< objects without a cluster
    int empties = 0;                    ///< objects whose frustum had no point left
    /// The cluster choice against the ground truth: objects where some candidate cluster holds
    /// points of the true box, and of them those whose chosen cluster is the one holding most.
    int right_cluster_possible = 0;
    int right_cluster_chosen = 0;
    std::vector<int> right_cluster;  ///< per object: 1 right, 0 wrong, -1 no candidate was right
    TimeSummary frustum, ground, segmentation, features, regression, total;  ///< per object
    double ground_fit_per_frame_ms = 0.0;  ///< the per-frame plane fit, for information
    double projection_per_frame_ms = 0.0;  ///< the per-frame projections
};

/// Step 4 on every object, and the metrics against ground truth.
EvalResult EvaluateDetector(const Detector& detector,
                            const std::vector<const ObjectRecord*>& objects,
                            const StageTimes& collect_times);

struct ObjectSplit {
    std::vector<const ObjectRecord*> train;
    std::vector<const ObjectRecord*> test;
};

/// The paper's protocol: a seeded random split of instances (the same car may land in both).
ObjectSplit SplitRandomly(const std::vector<ObjectRecord>& objects, double train_fraction,
                          uint64_t seed);

/// The honest split of one long drive: in every scene, the first `train_fraction` of its samples
/// (in time) train, the next `gap` samples are dropped, and the rest test, so that no test frame
/// neighbours a training frame. Throws std::invalid_argument for a fraction outside (0, 1), a
/// negative gap, or an empty side.
ObjectSplit SplitByTime(const std::vector<ObjectRecord>& objects, double train_fraction, int gap);
/// The same over a subset, e.g. the training side of a first split: splitting it again gives a
/// validation split for choosing settings that never reads the test part.
ObjectSplit SplitByTime(const std::vector<const ObjectRecord*>& objects, double train_fraction,
                        int gap);

/// Split by scene name. Throws std::invalid_argument when a side is empty.
ObjectSplit SplitByScene(const std::vector<ObjectRecord>& objects,
                         const std::vector<std::string>& train_scenes,
                         const std::vector<std::string>& test_scenes);

/// The train and test scenes of a scene-wise split.
struct SceneLists {
    std::vector<std::string> train, test;
};

/// The given scene lists, or, when both are empty, the official mini_train / mini_val scenes
/// that the dataset holds. Throws std::invalid_argument, naming the dataset's scenes, when a
/// given scene is not in the dataset or, with no lists given, when it lacks either official side.
SceneLists ResolveSceneSplit(const Dataset& dataset, const std::vector<std::string>& train,
                             const std::vector<std::string>& test);

/// The objects whose class `detector` serves (Detector::Serves); the others are counted per class
/// in `unserved` when given.
std::vector<const ObjectRecord*> ServedObjects(const Detector& detector,
                                               const std::vector<const ObjectRecord*>& objects,
                                               std::map<std::string, int>* unserved = nullptr);

/// Every object, as pointers.
std::vector<const ObjectRecord*> AllObjects(const std::vector<ObjectRecord>& objects);

}  // namespace frustum3d
