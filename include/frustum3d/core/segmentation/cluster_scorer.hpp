#pragma once
// The learned cluster choice (step 2, beyond the paper): which of a frustum's DBSCAN clusters is
// the object of the 2D box. Each candidate cluster is described by a few cues that the fixed rules
// ignore: how large it is, how far from the frustum's ray, how deep against the depth that the 2D
// box's size implies, how much of the box its image covers, where it sits above the ground. A
// learner scores each candidate (trained on 1 for the cluster that holds most of the ground-truth
// box's points, 0 for the others); the best score wins.

#include <memory>
#include <string>
#include <vector>

#include "frustum3d/core/geometry/box3d.hpp"
#include "frustum3d/core/geometry/camera.hpp"
#include "frustum3d/core/geometry/frustum.hpp"
#include "frustum3d/core/learners/learner.hpp"
#include "frustum3d/core/learners/scaler.hpp"
#include "frustum3d/core/segmentation/cluster_choice.hpp"
#include "frustum3d/core/segmentation/ground.hpp"

namespace frustum3d {

/// The cue names, in the order ComputeClusterCues writes them.
const std::vector<std::string>& ClusterCueNames();
constexpr int kNumClusterCues = 12;

/// What the cues of one frustum's candidates share.
struct CueContext {
    const PinholeCamera* camera = nullptr;  ///< the proposal's camera
    Box2D box;                              ///< the proposal [px]
    FrustumAxis axis;                       ///< its central ray (LiDAR frame)
    GroundPlane plane;                      ///< the frame's ground (heights count from it)
    /// The frame's points already projected into the camera (indexed like the candidates'
    /// `indices`), to skip projecting again; null: project the candidates' points.
    const ProjectedPoints* projected = nullptr;
};

/// One DBSCAN cluster of a frustum that may be the object.
struct ClusterCandidate {
    int label = -1;            ///< DBSCAN label
    std::vector<int> indices;  ///< its points as indices into the frame's points (that frame only)
    Points points;             ///< its points (LiDAR frame), kept for labels and pictures
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< their mean (LiDAR frame)
    Eigen::VectorXd cues;                                ///< kNumClusterCues values
    /// The scan points grown from the cluster beyond its frustum for the front check's outline
    /// (ScanGrowthConfig; LiDAR frame): an even subsample of at most kMaxOutlinePoints of them.
    Points grown;
};

struct ClusterScorerConfig {
    /// The scoring learner, regressing 1 for the right cluster and 0 for the others: boosted trees
    /// (an RBF SVR with C = 1, epsilon = 0.1 under --scorer-learner svr).
    LearnerConfig learner = DefaultLearner();
    /// Candidates per frustum: the largest clusters, up to this many (>= 1).
    int max_candidates = 5;
    /// Clusters smaller than this share of the largest are not candidates.
    double min_candidate_share = 0.05;
    /// Training fits steps 3-4 on each object's right cluster (the candidate holding most of the
    /// true box's points, where one does) rather than on the scorer's pick: clean targets, better
    /// boxes on validation (docs/ACCURACY.md).
    bool fit_on_right_cluster = true;

    static LearnerConfig DefaultLearner();
};

/// The largest clusters of a frustum as candidates, largest first (ties: lower label): at most
/// max_candidates, none below min_candidate_share of the largest. `labels` are the DBSCAN labels
/// (0..clusters-1, -1 noise) of the points `indices`. Cues are left empty.
void CollectCandidates(const PointsView& points, const std::vector<int>& indices,
                       const std::vector<int>& labels, int clusters,
                       const ClusterScorerConfig& config,
                       std::vector<ClusterCandidate>* candidates);

/// The cues of every candidate of one frustum, written into each candidate's `cues`. Candidates
/// must hold their points; the depth rank compares them with each other.
void ComputeClusterCues(const CueContext& context, std::vector<ClusterCandidate>* candidates);

/// The candidate whose points hold most of `truth` (inside the box with a 10 cm margin); -1 when
/// no candidate has a point inside. Ties go to the lower index.
int RightCandidate(const std::vector<ClusterCandidate>& candidates, const Box3D& truth);

class ClusterScorer {
  public:
    ClusterScorer() = default;
    /// A fitted scorer from SaveScaler's parameters and its learner (model files).
    static ClusterScorer FromParameters(const Parameters& scaler,
                                        std::shared_ptr<const Learner> learner);

    /// Fits on the candidates of many frustums (`cues`: one candidate per row) and their labels
    /// (1 = the right cluster, 0 = another). Throws std::invalid_argument for mismatched sizes, no
    /// rows, or labels of one kind only.
    void Fit(const Eigen::MatrixXd& cues, const Eigen::VectorXd& labels,
             const LearnerConfig& learner);
    bool fitted() const { return learner_ != nullptr; }

    /// The score of one candidate's cues (higher = more likely the object). No allocation.
    double Score(const Eigen::VectorXd& cues) const;
    /// The best-scoring candidate (the lower index on ties); -1 for none. Throws std::logic_error
    /// when not fitted.
    int Choose(const std::vector<ClusterCandidate>& candidates) const;
    /// The same over cue rows (one candidate per row).
    int ChooseFromCues(const Eigen::MatrixXd& cues) const;

    Parameters SaveScaler() const;
    const std::shared_ptr<const Learner>& learner() const { return learner_; }

  private:
    StandardScaler scaler_;
    std::shared_ptr<const Learner> learner_;
};

}  // namespace frustum3d
