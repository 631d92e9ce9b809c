#pragma once
// Ensemble of Shape Functions (ESF, Wohlkinger & Vincze, ROBIO 2011): a global shape descriptor
// of 10 histograms built from random point triplets and a voxel occupancy grid.
//
// Method (this implementation, written from the paper's description):
//  1. The cloud's bounding box is computed. Distances are measured in units of its diagonal, so
//     every pairwise distance lies in [0, 1] and the descriptor does not depend on the cloud's
//     scale or position. The cloud is voxelised on a grid^3 occupancy grid whose cube side is the
//     largest bounding-box extent (uniform voxels, the shape's proportions are kept).
//  2. `samples` random triplets of distinct points are drawn (seeded, the same on every machine).
//     Each of the three point pairs is joined by a line through the grid, walked from one point
//     to the other (not between voxel centres) with one sample per voxel along the dominant
//     axis. The fraction r of the occupied voxels among the interior samples classifies the
//     pair: IN if r >= in_ratio, OUT if r <= out_ratio, MIXED otherwise. Points at most one
//     voxel apart (no interior sample) count as IN with r = 1: they lie on one patch of surface.
//  3. Per triplet: three D2 samples (pair distance / diagonal, classed by the pair's line) and
//     three D2-ratio samples (r); three A3 samples, the triangle's angle at each vertex (the
//     three are equally distributed, so using all of them lowers the sampling noise for free),
//     each classed by the line opposite the angle (an angle with a zero-length side is skipped);
//     one D3 sample, sqrt(triangle area) divided by its largest possible value
//     sqrt(sqrt(3) / 4) (an equilateral triangle of side 1), classed IN if all three lines are
//     IN, OUT if all three are OUT, MIXED otherwise.
//
// Layout: 10 histograms of `bins` bins, in this order (EsfHistogram): D2 in, out, mixed; A3 in,
// out, mixed; D3 in, out, mixed; D2 ratio. D2 and D3 bins cover [0, 1], A3 bins [0, pi].
// Normalisation: each family (D2, A3, D3, ratio) is divided by its own number of samples, so each
// family sums to 1 and the in/out/mixed split stays visible; the whole vector sums to 4.
// On sparse LiDAR clusters few lines are fully occupied: IN is rare, and the OUT/MIXED split and
// the ratio histogram follow the point density as much as the shape (in_ratio / out_ratio relax
// the classes).
// Degenerate input: fewer than 3 points, or a bounding-box diagonal below kEsfMinDiagonal (all
// points identical), gives all zeros. Non-finite coordinates throw std::invalid_argument.

#include <cstdint>
#include <vector>

#include "frustum3d/core/types.hpp"

namespace frustum3d {

struct EsfConfig {
    int samples = 20000;     ///< random point triplets (the original's 20000); linear cost
    int grid = 64;           ///< voxels along each side of the occupancy cube, in [2, 256]
    int bins = 64;           ///< bins per histogram, in [1, 1024]; 10 * bins values in all
    uint64_t seed = 1;       ///< seed of the triplet sampling
    float in_ratio = 1.0f;   ///< a line with at least this fraction of occupied voxels is IN
    float out_ratio = 0.0f;  ///< a line with at most this fraction of occupied voxels is OUT
};

/// The histograms in the order they appear in the descriptor (index * bins = offset).
enum class EsfHistogram : int {
    kD2In = 0,
    kD2Out,
    kD2Mixed,
    kA3In,
    kA3Out,
    kA3Mixed,
    kD3In,
    kD3Out,
    kD3Mixed,
    kD2Ratio,
};

inline constexpr int kEsfHistograms = 10;
inline constexpr int kEsfSize = 640;  ///< descriptor size with the default 64 bins
/// Clouds whose bounding-box diagonal is below this (in the cloud's units) are one point.
inline constexpr float kEsfMinDiagonal = 1e-6f;

/// Descriptor size for a configuration: 10 * bins.
inline int EsfSize(const EsfConfig& config) { return kEsfHistograms * config.bins; }

/// Buffers reused across calls so that ComputeEsf does not allocate once they have grown to the
/// largest cloud and grid seen. One workspace per thread.
struct EsfWorkspace {
    std::vector<uint8_t> occupancy;  ///< grid^3 occupancy, all zero between calls
    std::vector<float> angle_edges;  ///< cosines of the A3 bin edges
    std::vector<int32_t> voxels;     ///< 3 fixed-point voxel coordinates per point
};

/// Throws std::invalid_argument unless samples >= 1 (and at most 2^22, so that counts stay exact
/// in float), 2 <= grid <= 256, 1 <= bins <= 1024 and 0 <= out_ratio < in_ratio <= 1.
void ValidateEsfConfig(const EsfConfig& config);

/// The ESF descriptor of a cluster into `out`, which must have EsfSize(config) values.
/// Deterministic for a given cloud, configuration and seed.
void ComputeEsf(const Points& cluster, const EsfConfig& config, EsfWorkspace* workspace,
                Eigen::Ref<Eigen::VectorXf> out);

/// Convenience overload that allocates its workspace and result.
Eigen::VectorXf ComputeEsf(const Points& cluster, const EsfConfig& config = {});

}  // namespace frustum3d
