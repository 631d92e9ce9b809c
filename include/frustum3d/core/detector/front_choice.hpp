#pragma once
// Step 4's front check (beyond the paper): which end of the box is the front. The box learners
// regress the heading's axis well but read its direction along the axis from the (sin, cos)
// target, which a car seen end-on or from afar leaves near a coin toss. The check weighs the
// learned heading against its reverse, each described by cues read in its own frame: where the
// tall part of the body lies along it (a car's cabin sits behind its bonnet), which end the points
// gather at, the heading's direction to the sensor's ray and in the vehicle's frame with the
// object's place beside the vehicle (traffic goes one way on each side of a road), and the
// cluster's size and height. Boosted trees estimate each reading's angular error; the lesser wins.
// The box's axis, centre and size stay, so the check never changes an IoU. No cue says which of
// the two is the learned reading, so the near-perfect in-sample heading of the training objects
// cannot teach the check to trust it.
//
// The place and direction cues learn the traffic of the training data's roads; the cabin's
// setbacks (CabinSetbacks) read the car's own shape: with them the check is on by default for
// vehicles (measured in docs/ACCURACY.md, "The cabin's setbacks").

#include <array>
#include <cstdint>
#include <limits>
#include <memory>

#include "frustum3d/core/base/types.hpp"
#include "frustum3d/core/geometry/box3d.hpp"
#include "frustum3d/core/learners/learner.hpp"
#include "frustum3d/core/segmentation/scan_growth.hpp"

namespace frustum3d {

/// At most this many points of a cluster describe its outline (an even subsample).
inline constexpr int kMaxOutlinePoints = 128;

/// At most kMaxOutlinePoints points, no heap.
using OutlinePoints =
    Eigen::Matrix<float, 3, Eigen::Dynamic, Eigen::ColMajor, 3, kMaxOutlinePoints>;

/// What the front check reads of a cluster: up to kMaxOutlinePoints of its points in the object
/// frame (x along the frustum's ray, z the height above the ground; the check needs
/// ObjectFrame::kObject), and of the scan points grown from it (ScanGrowthConfig).
struct ClusterOutline {
    OutlinePoints points;
    /// Up to kMaxOutlinePoints of the scan points grown from the cluster (ScanGrowthConfig): only
    /// the cabin's setbacks read them.
    OutlinePoints grown;
    int cluster_points = 0;    ///< the whole cluster's point count (not the grown ones)
    double ego_bearing = 0.0;  ///< the frustum ray's bearing from the vehicle's forward axis [rad]
    /// The proposal's 2D box as angles from its camera's optical axis (FeatureContext::box_angles:
    /// left, top, right, bottom) [rad] for the axis check; NaN when unknown (older stores).
    std::array<double, 4> box_angles = {kUnknownAngle, kUnknownAngle, kUnknownAngle, kUnknownAngle};
    bool truncated = false;  ///< the 2D box touches the image's border
    static constexpr double kUnknownAngle = std::numeric_limits<double>::quiet_NaN();
};

/// The outline of `cluster` (object frame): every k-th point for clusters beyond the cap, and
/// `grown` (the scan points grown from it, same frame) when given.
void OutlineOf(const Points& cluster, double ego_bearing, ClusterOutline* outline,
               const OutlinePoints* grown = nullptr);

struct FrontChoiceConfig {
    /// Clusters with fewer points keep the learned heading; 0 = the check is off (the paper,
    /// --front-check-points 0). Per-class models check vehicles only (ClassConfig).
    int min_points = 10;
    /// A model trained on fewer objects of at least min_points points has no check: boosted trees
    /// on fewer learn the training frames, not the front.
    int min_objects = 200;
    LearnerConfig learner = DefaultLearner();  ///< regresses a reading's angular error [rad]
    /// Each training object's cues are read on its in-sample box and on this many copies of it
    /// moved along its axis by N(0, jitter_along), across by N(0, jitter_along / 2) and turned by
    /// N(0, jitter_yaw): in-sample boxes are near-perfect, the boxes the check reads when
    /// detecting are not, and are not yet moved by the box fit either (docs/ACCURACY.md). Model
    /// files and observation stores written before the copies have none: they read as 0. At most
    /// kMaxJitterCopies.
    int jitter_copies = 2;
    double jitter_along = 0.5;  ///< [m]
    double jitter_yaw = 0.15;   ///< [rad]
    uint64_t jitter_seed = 1;   ///< seed of the copies' draws
    /// The outline of a cluster the image's border cuts also holds the scan points joined to it
    /// beyond the frustum, for the cabin's setbacks.
    ScanGrowthConfig scan_growth;

    /// Boosted trees of depth 4, shrinkage 0.2, at most 200 rounds.
    static LearnerConfig DefaultLearner();
};

/// How far a car's cabin starts behind each end of its body, read along a box's heading from the
/// outline's points and grown points inside the box's footprint (grown by kCabinCropMargin): the
/// body is the lower half of those points' height range, the cabin its top quarter. A bonnet is
/// longer than a boot (PandaSet's annotated cars, in their true frame: front ends a median 1.55 m,
/// back ends 0.31 m; the simulator's 1.18 and 0.58 m), and the cue needs only the end's own points:
/// a car seen end-on shows it too. An end the LiDAR did not see has a setback near zero or below,
/// and its body points stay far from the box's end.
struct CabinSetbacks {
    double front = 0.0, back = 0.0;  ///< [m] body's end - cabin's end, along the heading
    /// [m] how far the body's points stay inside the box's front and back ends (the box's length
    /// when nothing was read)
    double front_gap = 0.0, back_gap = 0.0;
    bool read = false;  ///< false: under two body or two cabin points in the footprint
};
/// [m] Points this far beyond the box's footprint still count as the car's (the box may be off).
inline constexpr double kCabinCropMargin = 0.6;

/// The setbacks along `box.yaw` (object frame, as the outline). No allocation.
CabinSetbacks CabinSetbacksOf(const ClusterOutline& outline, const Box3D& box);

/// FrontChoiceConfig::jitter_copies at most: each copy adds a training row per object.
inline constexpr int kMaxJitterCopies = 20;

/// The two readings: the learned heading and its reverse [rad, object frame].
inline constexpr int kNumFrontHypotheses = 2;
inline constexpr int kNumFrontCues = 22;

/// The learned heading (wrapped) and its reverse.
std::array<double, kNumFrontHypotheses> FrontHypotheses(double learned);

/// The cues of both readings of the learned box (`learned.yaw`, object frame), one row each in
/// FrontHypotheses order (kNumFrontCues columns), in each reading's own frame: the reverse's are
/// the mirror image of the learned one's (along-the-heading cues negated, front and back
/// setbacks swapped, the rest equal). The outline must hold at least one point
/// (std::invalid_argument otherwise).
void FrontCues(const ClusterOutline& outline, const Box3D& learned,
               Eigen::Matrix<double, kNumFrontHypotheses, kNumFrontCues>* cues);

/// The check's answer for one box.
struct FrontChoice {
    double heading = 0.0;  ///< [rad], wrapped to (-pi, pi]
    /// How much larger the estimated error of the other reading is [rad]: the evidence for the
    /// front being this end (0 when the check did not run).
    double margin = 0.0;
};

class FrontChooser {
  public:
    FrontChooser() = default;
    /// A fitted chooser from its learner (model files). Throws std::invalid_argument when the
    /// learner does not take kNumFrontCues features.
    explicit FrontChooser(std::shared_ptr<const Learner> learner);

    /// Fits on cue rows (kNumFrontCues columns) and each row's angular error [rad]. Throws
    /// std::invalid_argument for mismatched sizes or no rows.
    void Fit(const Eigen::MatrixXd& cues, const Eigen::VectorXd& errors,
             const LearnerConfig& learner);
    bool fitted() const { return learner_ != nullptr; }

    /// The reading of the learned box (`learned.yaw`) with the lesser estimated error (the learned
    /// one on ties); the learned heading with margin 0 when the chooser is not fitted or the
    /// cluster has fewer than min_points points. No allocation.
    FrontChoice Choose(const Box3D& learned, const ClusterOutline& outline, int min_points) const;

    const std::shared_ptr<const Learner>& learner() const { return learner_; }

  private:
    std::shared_ptr<const Learner> learner_;
};

}  // namespace frustum3d
