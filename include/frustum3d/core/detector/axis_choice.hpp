#pragma once
// Step 4's axis check (beyond the paper): the heading's axis measured from the cluster's shape.
// The box learners regress the axis from features in which the ray's bearing from the vehicle
// says most: on a street every car is parallel to the road, so the learned axis is the road's, and
// where cars stand at every angle (a parking lot, a roundabout) it is wrong. The cluster's
// bird's-eye-view rectangle (the L-shape fit, lshape.hpp) measures the axis up to a quarter turn;
// its two edges and the learned axis are the three hypotheses. Each is described by cues read in
// its own frame (which hypothesis it is, the rectangle's extent and visible faces along and across
// it, the fit's quality, the number of points, its direction to the ray, and how wide a box of the
// learned size on it would look against the 2D box), and boosted trees estimate each one's angular
// error mod pi. The least wins; the heading keeps the learned direction along the new axis, and
// the front check (front_choice.hpp) then picks the end.
//
// No cue says where the axis points in the vehicle's frame or how far it is from the learned one:
// with them the check learns the training roads' direction again, and trusts the learned axis
// wherever the training data's cars were parallel to the road (docs/ACCURACY.md, "Real
// nuScenes").
//
// The check learns from out-of-fold learned axes (the learners refitted on each fold of the
// training rows, read on the other), so the learned hypothesis shows the error it has on data it
// did not see, not its near-perfect in-sample one.

#include <array>
#include <cstdint>
#include <memory>

#include "frustum3d/core/detector/front_choice.hpp"
#include "frustum3d/core/geometry/box3d.hpp"
#include "frustum3d/core/geometry/lshape.hpp"
#include "frustum3d/core/learners/learner.hpp"

namespace frustum3d {

struct AxisChoiceConfig {
    /// Clusters with fewer points keep the learned axis; 0 = the check is off (the paper,
    /// --axis-check-points 0). Per-class models check vehicles only (ClassConfig).
    int min_points = 5;
    /// A model trained on fewer objects of at least min_points points has no check: as for the
    /// front check, boosted trees on fewer learn the training frames (the demo's 100-odd trucks
    /// lose with a check; docs/ACCURACY.md).
    int min_objects = 200;
    /// The training rows are cut into this many contiguous folds (dataset order, so mostly
    /// apart in time); the learned axis of each fold's rows comes from learners fitted on the
    /// others (>= 2).
    int folds = 2;
    LShapeConfig lshape;                       ///< the rectangle the shape hypotheses come from
    LearnerConfig learner = DefaultLearner();  ///< regresses a hypothesis' axis error [rad]

    /// Boosted trees of depth 4, shrinkage 0.1, at most 300 rounds.
    static LearnerConfig DefaultLearner();
};

/// Throws std::invalid_argument for settings out of range.
void CheckAxisChoiceConfig(const AxisChoiceConfig& config);

/// Where a box's heading came from.
enum class HeadingSource {
    kPrior,       ///< no point: the prior box along the frustum's ray
    kLearned,     ///< the box learners' axis
    kShapeLong,   ///< the axis check took the rectangle's longer edge
    kShapeShort,  ///< the axis check took the rectangle's shorter edge
    kMotion,      ///< the track's motion (detect --heading-from-motion)
};
/// "prior", "learned", "shape-long", "shape-short", "motion".
const char* HeadingSourceName(HeadingSource source);

/// The three hypotheses: the learned axis, the rectangle's longer and shorter edge.
inline constexpr int kNumAxisHypotheses = 3;
inline constexpr int kNumAxisCues = 20;

/// The hypotheses' axes in [0, pi) [rad, object frame], in the order above.
std::array<double, kNumAxisHypotheses> AxisHypotheses(double learned_yaw, const BevRectangle& rect);

/// The cues of every hypothesis (one row each, kNumAxisCues columns) for the learned box (object
/// frame: x along the frustum's ray, the sensor at the origin), the outline's rectangle and the
/// outline's 2D box (its cues 0, and the has-box cue 0, without one). Every cue is finite. `rect`
/// must be valid (std::invalid_argument otherwise).
void AxisCues(const ClusterOutline& outline, const BevRectangle& rect, const Box3D& learned,
              Eigen::Matrix<double, kNumAxisHypotheses, kNumAxisCues>* cues);

/// The check's answer for one box.
struct AxisChoice {
    double heading = 0.0;  ///< [rad] wrapped: on the chosen axis, the direction nearer the learned
    HeadingSource source = HeadingSource::kLearned;
};

class AxisChooser {
  public:
    AxisChooser() = default;
    /// A fitted chooser from its learner (model files). Throws std::invalid_argument when the
    /// learner does not take kNumAxisCues features.
    explicit AxisChooser(std::shared_ptr<const Learner> learner);

    /// Fits on cue rows (kNumAxisCues columns) and each row's axis error mod pi [rad]. Throws
    /// std::invalid_argument for mismatched sizes or no rows.
    void Fit(const Eigen::MatrixXd& cues, const Eigen::VectorXd& errors,
             const LearnerConfig& learner);
    bool fitted() const { return learner_ != nullptr; }

    /// The hypothesis with the least estimated error (the learned one on ties); the learned
    /// heading when unfitted, when the cluster has fewer than config.min_points points or when
    /// its rectangle is invalid. No allocation.
    AxisChoice Choose(const Box3D& learned, const ClusterOutline& outline,
                      const AxisChoiceConfig& config) const;

    const std::shared_ptr<const Learner>& learner() const { return learner_; }

  private:
    std::shared_ptr<const Learner> learner_;
};

/// The heading on `axis` (mod pi) nearer to `yaw`, wrapped.
double HeadingOnAxis(double axis, double yaw);

}  // namespace frustum3d
