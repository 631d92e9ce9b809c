#pragma once
// Step 4's front check reads a car's shape, and the image can cut a car (beyond the paper): the
// frustum of a box at the image's border holds only the car's visible part, so the cut end's
// bonnet or boot reads as the border's. For such a box each candidate cluster grows through the
// whole scan: the points above the ground within `reach` of its centroid that a chain of links
// no longer than `link` joins to it. Only the cabin's setbacks (CabinSetbacksOf) read the grown
// points; the features, the box learners and the check's other cues see the frustum's cluster.
// The settings were chosen on validation (docs/ACCURACY.md, "The setbacks beyond the frustum").

#include <cstdint>
#include <vector>

#include "frustum3d/core/base/types.hpp"
#include "frustum3d/core/geometry/frustum.hpp"
#include "frustum3d/core/segmentation/ground.hpp"

namespace frustum3d {

struct ScanGrowthConfig {
    /// [m] Scan points farther than this (bird's eye) from the cluster's centroid are not grown
    /// into; 0 = off (the setbacks read the frustum's cluster alone). Model files and observation
    /// stores written before the growth read as 0.
    double reach = 8.0;
    /// [m] The longest link of the chain: a neighbour parked further away stays out.
    double link = 0.4;
    /// [m] Only points this far above the ground plane join the chain: a kerb, a pavement or a
    /// verge a little above the road would otherwise link every car parked along it. Older
    /// files: 0.
    double min_height = 0.3;
    /// Grow only the clusters of a proposal whose box touches the image's border (the cut ones);
    /// false grows every proposal's (worse on validation).
    bool truncated_only = true;

    bool enabled() const { return reach > 0.0; }
};

/// Throws std::invalid_argument unless reach is finite and >= 0, link finite and > 0 and
/// min_height finite and >= 0.
void CheckScanGrowthConfig(const ScanGrowthConfig& config);

/// Buffers of GrowThroughScan, reused from call to call (one per thread).
struct ScanGrowthWorkspace {
    std::vector<std::uint32_t> stamps;  ///< per scan point: the generation of the call it seeded
    std::uint32_t generation = 0;
    int table_shift = 64;  ///< the hash's shift: 64 - log2(table size)
    std::vector<int> nearby, local, point_cells, cell_starts, cell_points, fill, table_cells, queue;
    std::vector<std::uint64_t> table_keys, cell_keys;
    std::vector<std::uint8_t> visited;
};

/// The scan points joined to `seed` (indices into `points`): points above the ground
/// (RemoveGround with `plane` and `ground`, its band at least config.min_height) within
/// config.reach of the seed's bird's-eye centroid, linked to one of the seed's points by a chain
/// of such points each within config.link of the next. The seed's own points are not in it;
/// `grown` is sorted. An empty seed grows nothing, and so does every seed without a ground plane
/// (an invalid plane or GroundConfig::Method::kNone: the chain would run over the road).
/// Non-finite points, and points farther from the origin than 2^20 cells (about 240 km at a
/// link of 0.4 m), are never grown into. `blocks` (ComputePointBlocks of the same cloud), when
/// given, skips the runs of the scan far from the seed. Exact single linkage, breadth-first over
/// cells of side link / sqrt(3): the points within reach are indexed once (a hash of their
/// cells), the walk visits only the grown part. Throws
/// std::invalid_argument for a bad configuration, an index out of range, or blocks of another
/// cloud.
void GrowThroughScan(const PointsView& points, const GroundPlane& plane, const GroundConfig& ground,
                     const std::vector<int>& seed, const ScanGrowthConfig& config,
                     ScanGrowthWorkspace* workspace, std::vector<int>* grown,
                     const PointBlocks* blocks = nullptr);

}  // namespace frustum3d
