#pragma once
// Step 4's front check reads a car's shape, and the image can cut a car (beyond the paper): the
// frustum of a box at the image's border holds only the car's visible part, so the cut end's
// bonnet or boot reads as the border's. For such a box each candidate cluster grows through the
// whole scan: the points above the ground within `reach` of its centroid that a chain of links
// no longer than `link` joins to it. Only the cabin's setbacks (CabinSetbacksOf) read the grown
// points; the features, the box learners and the check's other cues see the frustum's cluster.
// Validation (docs/ACCURACY.md, session 19), car AOE: two 30-scene synthetic sets 0.237 -> 0.207
// and 0.207 -> 0.193, the 12-scene one 0.246 -> 0.255; PandaSet validation unchanged.

#include <cstdint>
#include <vector>

#include "frustum3d/core/dbscan.hpp"
#include "frustum3d/core/ground.hpp"
#include "frustum3d/core/types.hpp"

namespace frustum3d {

struct ScanGrowthConfig {
    /// [m] Scan points farther than this (bird's eye) from the cluster's centroid are not grown
    /// into; 0 = off (the setbacks read the frustum's cluster alone; 4 and 8 m did less on
    /// validation). Model files and observation stores before 2026-12-24 read as 0.
    double reach = 6.0;
    /// [m] The longest link of the chain: a neighbour parked further away stays out (0.25 and
    /// 0.7 m did less on validation).
    double link = 0.4;
    /// Grow only the clusters of a proposal whose box touches the image's border (the cut ones);
    /// false grows every proposal's (validation: worse, 0.207 -> 0.225 on one synthetic set).
    bool truncated_only = true;

    bool enabled() const { return reach > 0.0; }
};

/// Throws std::invalid_argument unless reach is finite and >= 0 and link finite and > 0.
void CheckScanGrowthConfig(const ScanGrowthConfig& config);

/// Buffers of GrowThroughScan, reused from call to call (one per thread).
struct ScanGrowthWorkspace {
    std::vector<std::int32_t> owner;  ///< per scan point: 1 + its seed, 0 for none
    std::vector<int> nearby, local, labels;
    std::vector<std::uint8_t> touched;
    DbscanWorkspace dbscan;
};

/// For each seed (indices into `points`, disjoint sets), the scan points joined to it: above the
/// ground (RemoveGround with `plane` and `ground`), within config.reach of the seed's bird's-eye
/// centroid, and linked to one of its points by a chain of points each within config.link of the
/// next (DBSCAN with min_samples 1). The seed's own points are not in its growth; another seed's
/// are when a chain joins them. (*grown)[s] is sorted. Empty seeds grow nothing; non-finite
/// points are never grown into. Throws std::invalid_argument for a bad configuration or an index
/// out of range.
void GrowThroughScan(const PointsView& points, const GroundPlane& plane, const GroundConfig& ground,
                     const std::vector<const std::vector<int>*>& seeds,
                     const ScanGrowthConfig& config, ScanGrowthWorkspace* workspace,
                     std::vector<std::vector<int>>* grown);

}  // namespace frustum3d
