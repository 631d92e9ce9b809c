#pragma once
// Exact DBSCAN (Ester et al. 1996) over a point cloud or a subset of it, with the labels that
// scikit-learn's DBSCAN gives for the same input.
//
// Definitions (all exact, no approximation):
//  - p and q are neighbours when dx^2 + dy^2 + dz^2 <= eps^2, the differences taken in double
//    from the float coordinates (inclusive, like scikit-learn's radius neighbours). A point is its
//    own neighbour.
//  - A core point has at least `min_samples` neighbours (itself included).
//  - Clusters are the connected components of core points under the neighbour relation, numbered
//    0..K-1 in the order of their first core point (by position in the input).
//  - A border point (not core, neighbour of a core point) takes the lowest label among the
//    clusters that have a core point among its neighbours. This is what scikit-learn produces:
//    it expands clusters in label order and a border point keeps the first label that reaches it.
//  - Everything else is noise (-1). A point with a non-finite coordinate is always noise and is
//    nobody's neighbour.

#include <cstdint>
#include <memory>
#include <vector>

#include "frustum3d/core/base/types.hpp"

namespace frustum3d {

struct DbscanConfig {
    /// How neighbours are found. Both give identical labels; kGrid is faster on frustums (see
    /// bench_segmentation) and falls back to kKdTree when the cloud spans more than ~2 million
    /// grid cells along an axis.
    enum class Algorithm {
        kGrid,   ///< uniform grid of cell side eps / sqrt(3): a cell's points are all neighbours
        kKdTree  ///< nanoflann kd-tree, per-point radius search (scikit-learn's method)
    };

    double eps = 1.75;     ///< neighbourhood radius [m] (paper); must be finite and > 0
    int min_samples = 20;  ///< neighbours within eps (the point included) for a core point; >= 1
    Algorithm algorithm = Algorithm::kGrid;  ///< neighbour search; does not change the result

    /// Range adaptation (AtDepth): a LiDAR's point density on a surface falls as 1 / depth^2, so
    /// beyond this depth min_samples shrinks by (reference_depth / depth)^2, down to
    /// min_samples_far. 0 = off (the paper's fixed min_samples) [m]. Dbscan() itself ignores it;
    /// the detector applies AtDepth to each frustum. 20 m was chosen on the PandaSet validation
    /// split (`experiment --protocol time --validation`; docs/ACCURACY.md).
    double reference_depth = 20.0;
    int min_samples_far = 2;  ///< the floor of the range-adapted min_samples (>= 1)
    /// Sensor adaptation (AtScanPoints): a scan of fewer points than this comes from a sparser
    /// LiDAR (nuScenes' 32 beams: about 34 000 points; PandaSet's 64: 106 000; KITTI's 64:
    /// 120 000), whose surfaces hold fewer points at every depth, so min_samples shrinks by the
    /// scan's share of it, down to min_samples_far. 0 = off (one min_samples for every sensor).
    /// Dbscan() itself ignores it; the detector applies it once per frame.
    int reference_scan_points = 100000;

    /// The settings for a frustum whose points lie at `depth` [m] from the sensor (the config
    /// itself when range adaptation is off or depth is not beyond reference_depth).
    DbscanConfig AtDepth(double depth) const;
    /// The configuration for a scan of `scan_points` points (itself when the adaptation is off or
    /// the scan holds at least reference_scan_points).
    DbscanConfig AtScanPoints(int64_t scan_points) const;
};

/// Reusable buffers for repeated calls (one per thread): after the first few frustums the hot path
/// allocates nothing but the growth of its outputs.
class DbscanWorkspace {
  public:
    DbscanWorkspace();
    ~DbscanWorkspace();
    DbscanWorkspace(DbscanWorkspace&&) noexcept;
    DbscanWorkspace& operator=(DbscanWorkspace&&) noexcept;

    struct Buffers;  ///< defined in dbscan.cpp
    Buffers& buffers() { return *buffers_; }

  private:
    std::unique_ptr<Buffers> buffers_;
};

/// Labels of every column of `points` (-1 = noise, clusters 0..K-1). Throws
/// std::invalid_argument for eps not finite and positive or min_samples < 1.
std::vector<int> Dbscan(const PointsView& points, const DbscanConfig& config);

/// DBSCAN over the subset `points.col(indices[i])`, exactly as if those columns were gathered into
/// a cloud in that order: (*labels)[i] is the label of point indices[i]. Returns the number of
/// clusters K. `core`, when given, receives 1 for core points and 0 otherwise (same order).
/// Outputs are resized; their capacity is reused. Throws std::invalid_argument for an index out of
/// range and for the configuration errors above.
int Dbscan(const PointsView& points, const std::vector<int>& indices, const DbscanConfig& config,
           std::vector<int>* labels, DbscanWorkspace* workspace = nullptr,
           std::vector<std::uint8_t>* core = nullptr);

}  // namespace frustum3d
