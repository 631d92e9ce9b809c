#pragma once
// Cluster choice: which DBSCAN cluster of a frustum is the object of the 2D box.

#include <vector>

#include "frustum3d/core/geometry/camera.hpp"
#include "frustum3d/core/geometry/frustum.hpp"

namespace frustum3d {

struct ClusterChoiceConfig {
    enum class Rule {
        kLargest,        ///< the cluster with most points (paper); ties: lowest label
        kNearestToAxis,  ///< among clusters of >= min_cluster_share of the largest, the one whose
                         ///< centroid is nearest the frustum axis
        kLearned,  ///< a trained ClusterScorer picks among the candidates (cluster_scorer.hpp);
                   ///< ChooseCluster, and an untrained detector, apply kNearestToAxis
    };

    /// kNearestToAxis beats kLargest (the paper's rule), kLearned beats both (docs/ACCURACY.md).
    Rule rule = Rule::kLearned;
    /// kNearestToAxis: clusters smaller than this fraction of the largest are not candidates
    /// (small clutter near the axis must not beat the object).
    double min_cluster_share = 0.2;
    /// kNearestToAxis: compare perpendicular distance / depth along the axis (an angle, so near
    /// and far clusters compare as they appear in the image) rather than metres.
    bool normalize_by_depth = true;
    /// No cluster: all the input points are used when there are at least this many (>= 1).
    int min_fallback_points = 1;
};

struct ClusterChoice {
    int label = -1;         ///< chosen cluster; -1 when fallback
    bool fallback = false;  ///< no cluster: the output holds all input points (or nothing)
    bool empty = false;     ///< the output is empty (then fallback is true)
    int num_clusters = 0;   ///< clusters found in the labels
    int size = 0;           ///< number of points output
};

/// Chooses a cluster among `labels` ((*)[i] = DBSCAN label of point indices[i], -1 = noise) and
/// writes the point indices (values from `indices`, in input order) of the chosen cluster to
/// `chosen` (cleared first, capacity reused). Distance ties under kNearestToAxis go to the larger
/// cluster, then to the lower label. With no cluster (empty input or all noise) the output is all
/// of `indices` if there are at least min_fallback_points of them, else empty. Throws
/// std::invalid_argument when labels and indices differ in size.
ClusterChoice ChooseCluster(const PointsView& points, const std::vector<int>& indices,
                            const std::vector<int>& labels, const FrustumAxis& axis,
                            const ClusterChoiceConfig& config, std::vector<int>* chosen);

}  // namespace frustum3d
