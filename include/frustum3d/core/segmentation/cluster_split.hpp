#pragma once
// Step 2, after DBSCAN (beyond the paper): a cluster too long or too wide for one object is
// segmented again with a smaller radius. DBSCAN's radius (1.75 m, chosen for far, sparse cars)
// joins cars parked a metre apart, or a pedestrian and the car beside them; the cluster choice
// then has only the merged blob to pick (measured in docs/ACCURACY.md, "The cluster split").

#include <utility>
#include <vector>

#include "frustum3d/core/base/types.hpp"
#include "frustum3d/core/segmentation/dbscan.hpp"

namespace frustum3d {

struct ClusterSplitConfig {
    /// The second pass's radius as a share of the first's (same core-point count); 0 = off (the
    /// paper). Must be in [0, 1).
    double eps_ratio = 0.4;
    /// A cluster is oversized when its bird's-eye extent along its principal axis exceeds
    /// max_growth x the object's typical length, or across it max_growth x its typical width
    /// (the larger and the smaller of the two sizes).
    /// Must be > 0.
    double max_growth = 1.3;

    bool enabled() const { return eps_ratio > 0.0; }
};

/// Throws std::invalid_argument unless eps_ratio is in [0, 1) and max_growth finite and > 0.
void CheckClusterSplitConfig(const ClusterSplitConfig& config);

/// Buffers of SplitOversizedClusters, reused from call to call (one per thread).
struct ClusterSplitWorkspace {
    std::vector<int> order, starts, subset, parts;
    DbscanWorkspace dbscan;
};

/// The bird's-eye extent of points.col(indices[members[k]]) along its principal axis (first) and
/// across it (second) [m]; (0, 0) for fewer than two points.
std::pair<double, double> PrincipalExtents(const PointsView& points,
                                           const std::vector<int>& indices, const int* members,
                                           int count);

/// Segments each oversized cluster of `labels` again (`labels[i]` is DBSCAN's label of point
/// points.col(indices[i]), `clusters` its cluster count) with `dbscan` at config.eps_ratio of
/// its radius. A cluster that falls into two or more parts keeps its label for the first part
/// and numbers the others from `clusters` up; its points that the second pass leaves as noise
/// become noise. A cluster that does not fall apart keeps all its points. `length` and `width`
/// are the object's typical size [m]; the larger of the two bounds the extent along the principal
/// axis (a barrier is wider than long). Returns the new cluster count. Throws
/// std::invalid_argument for a bad configuration or size, or labels out of range.
int SplitOversizedClusters(const PointsView& points, const std::vector<int>& indices,
                           const DbscanConfig& dbscan, const ClusterSplitConfig& config,
                           double length, double width, int clusters, std::vector<int>* labels,
                           ClusterSplitWorkspace* workspace);

}  // namespace frustum3d
