#pragma once
// Step 4 of the method: one learner per box target (the paper's: a support vector regressor).
//
// The paper regresses x, y, z, w, l, h and a raw yaw in the LiDAR frame. Two documented options fix
// its weak spots: the centre can be regressed as an offset from the cluster centroid (the features
// describe the cluster, so an absolute position is a function the RBF kernel extrapolates badly),
// and the heading as (sin, cos) so that the +-pi jump of a raw angle disappears. Where the front
// and the back of a car look alike, (sin, cos) regresses toward the mean of the two readings, a
// heading across the car; kAxis regresses the axis as (sin 2yaw, cos 2yaw), which both readings
// share, and takes only the direction along it from (sin, cos).

#include <memory>
#include <string>
#include <vector>

#include "frustum3d/core/geometry/box3d.hpp"
#include "frustum3d/core/learners/learner.hpp"

namespace frustum3d {

class SharedRbfKernel;

struct BoxRegressorConfig {
    /// kClusterOffset: from the cluster centroid.
    enum class Centre { kAbsolute, kClusterOffset };
    enum class Yaw { kRaw, kSinCos, kAxis };
    LearnerConfig learner = DefaultLearner();  ///< the learner of every target and its settings
    Centre centre = Centre::kClusterOffset;    ///< kAbsolute = paper
    Yaw yaw = Yaw::kAxis;                      ///< kRaw = paper
    int threads = 0;                           ///< targets trained in parallel (0 = all cores)

    /// The paper's settings: SVR, absolute centre, raw yaw, C = 10, epsilon = 0.01, gamma 'scale'.
    static BoxRegressorConfig Paper();
    /// SVR, C = 10, gamma 'scale', epsilon = 0.02 (the paper's 0.01 ties it on the PandaSet
    /// validation split and takes longer to train; docs/ACCURACY.md).
    static LearnerConfig DefaultLearner();
};

/// The regression targets of a configuration, in model order: x, y, z (or dx, dy, dz), w, l, h,
/// then yaw (kRaw), yaw_sin, yaw_cos (kSinCos) or yaw_sin, yaw_cos, axis_sin, axis_cos (kAxis).
std::vector<std::string> RegressionTargetNames(const BoxRegressorConfig& config);

/// Target values of a box for a configuration; `centroid` is the cluster's mean point.
Eigen::VectorXd EncodeBoxTargets(const Box3D& box, const Eigen::Vector3d& centroid,
                                 const BoxRegressorConfig& config);

/// The box from target values (sizes clamped to >= 1 cm, yaw wrapped to (-pi, pi]).
Box3D DecodeBoxTargets(const Eigen::Ref<const Eigen::VectorXd>& targets,
                       const Eigen::Vector3d& centroid, const BoxRegressorConfig& config);

class BoxRegressor {
  public:
    BoxRegressor() = default;
    /// Rebuilds a trained regressor from one fitted learner per target (model files). Throws
    /// std::invalid_argument when the count does not match the targets or the learners disagree
    /// on the feature count.
    BoxRegressor(BoxRegressorConfig config, std::vector<std::shared_ptr<const Learner>> learners);

    /// Trains one learner per target on feature rows and their ground-truth boxes. Throws
    /// std::invalid_argument for mismatched sizes or no samples.
    void Fit(const Eigen::MatrixXd& features, const std::vector<Box3D>& boxes,
             const std::vector<Eigen::Vector3d>& centroids, const BoxRegressorConfig& config);

    /// The box for one feature vector (no allocation: `targets` is the caller's scratch of size
    /// NumTargets()).
    Box3D Predict(const Eigen::Ref<const Eigen::VectorXd>& features,
                  const Eigen::Vector3d& centroid, Eigen::VectorXd* targets) const;

    int NumTargets() const { return int(learners_.size()); }
    /// Features the learners expect (0 when untrained).
    int NumFeatures() const { return learners_.empty() ? 0 : learners_.front()->NumFeatures(); }
    bool fitted() const { return !learners_.empty(); }
    const BoxRegressorConfig& config() const { return config_; }
    /// The fitted learners, one per target in RegressionTargetNames order (immutable, shared).
    const std::vector<std::shared_ptr<const Learner>>& learners() const { return learners_; }

  private:
    void ShareKernel();

    BoxRegressorConfig config_;
    std::vector<std::shared_ptr<const Learner>> learners_;
    // When every target is an SVR with one gamma: all of them at once (null otherwise).
    std::shared_ptr<const SharedRbfKernel> shared_kernel_;
};

}  // namespace frustum3d
