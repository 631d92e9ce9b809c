#pragma once
// The detector's configuration: one settings struct per stage of the method (detector.hpp), with
// defaults and units, and the rules that hold among them (CheckDetectorConfig).

#include <string>
#include <vector>

#include "frustum3d/core/detector/axis_choice.hpp"
#include "frustum3d/core/detector/front_choice.hpp"
#include "frustum3d/core/features/features.hpp"
#include "frustum3d/core/geometry/box_fit.hpp"
#include "frustum3d/core/geometry/frustum.hpp"
#include "frustum3d/core/geometry/projection_fit.hpp"
#include "frustum3d/core/learners/box_regressor.hpp"
#include "frustum3d/core/segmentation/cluster_choice.hpp"
#include "frustum3d/core/segmentation/cluster_scorer.hpp"
#include "frustum3d/core/segmentation/cluster_split.hpp"
#include "frustum3d/core/segmentation/dbscan.hpp"
#include "frustum3d/core/segmentation/ground.hpp"

namespace frustum3d {

/// Where steps 3-4 describe and regress the object.
enum class ObjectFrame {
    kLidar,   ///< the LiDAR frame as it is (paper)
    kObject,  ///< rotated about the LiDAR up axis so that the frustum's central ray is +x, with
              ///< heights from the frame's ground plane: one car looks the same at every bearing
              ///< and mounting height, and its heading is regressed relative to the ray
};

struct DetectorConfig {
    FrustumConfig frustum;          ///< step 1
    GroundConfig ground;            ///< step 2: ground removal
    DbscanConfig dbscan;            ///< step 2: segmentation
    ClusterSplitConfig split;       ///< step 2: oversized clusters segmented again
    ClusterChoiceConfig cluster;    ///< step 2: which cluster is the object
    ClusterScorerConfig scorer;     ///< step 2: the learned choice (rule kLearned)
    FeatureConfig features;         ///< step 3
    BoxRegressorConfig regression;  ///< step 4
    /// Steps 3-4. kLidar has no front or axis check (InLidarFrame turns them off).
    ObjectFrame frame = ObjectFrame::kObject;
    /// The class's typical size [m]: the cluster split segments a cluster larger than this again
    /// (class_settings.hpp sets it per class).
    double anchor_length = 4.5;
    double anchor_width = 1.9;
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
    /// This configuration in the LiDAR frame, without the front and axis checks (their cues exist
    /// in the object frame only).
    DetectorConfig InLidarFrame() const;
};

/// Whether a detector keeps each cluster's outline (the front check or the axis check is on).
bool KeepsOutlines(const DetectorConfig& config);

/// Throws std::invalid_argument naming the first setting out of range, or two settings that do not
/// go together (the front or axis check outside ObjectFrame::kObject; a repeated class). Every
/// detector constructor and the CLI check with this.
void CheckDetectorConfig(const DetectorConfig& config);

}  // namespace frustum3d
