#pragma once
// Ensemble of Shape Functions (ESF, Wohlkinger & Vincze, ROBIO 2011): a global shape descriptor
// of 10 histograms built from random point triplets and a voxel occupancy grid.
//
// This is PCL 1.13's pcl::ESFEstimation, rule for rule (tests/test_esf.cpp compares it with
// PCL's own vectors), with a seeded sampler instead of rand(). With the defaults (grid 64, bins
// 64) every rule is PCL's; other sizes scale the grid and bin rules with them.
//  1. Scale: the cloud is centred on its centroid and scaled so that the farthest point lies at
//     radius grid / 2 (voxel units). A point's voxel is ceil(c) + grid/2 - 1 for c >= 0 and
//     floor(c) + grid/2 for c < 0 per axis (PCL's rule; clamped into the grid, which PCL does
//     not do for a point rounded just past the radius).
//  2. Occupancy: the 3 x 3 x 3 voxels around each point's voxel are marked (PCL's voxelize9).
//  3. Triplets: three indices value % n from SeededRng(seed) (core/base/random.hpp; the top 31
//  bits,
//     like rand()). A triplet is redrawn when two indices are equal, when Heron's
//     s(s-a)(s-b)(s-c) <= 0.001 voxel^4 (a near-degenerate triangle) or when a cosine is not in
//     [-1, 1]. At most 16 * samples draws are made: collinear clouds, for which PCL never
//     returns, give all zeros, and a cloud with few valid triplets gives what was accepted.
//  4. Lines: each pair (1-2, 1-3, 2-3) is walked from the first voxel to the second by 3D
//     Bresenham; it counts L = max(|dx|, |dy|, |dz|, 1) voxels (the end voxel is not visited)
//     of which `in` are occupied. IN if in >= L - 1, else OUT if in <= 7, else MIXED.
//  5. D2: the three pair distances, in the line's class; bin round(d / max d * (bins - 1)),
//     max d over every accepted pair. Ratio: in / L of MIXED lines only, bin round(r (bins - 1)).
//  6. Triangle class, for A3 and D3: with S_in and S_L the sums over its three lines, OUT if
//     S_in <= 21, else IN if S_L - S_in < 4, else MIXED.
//  7. A3: each angle folded into [0, pi/2] by acos(|cos|), bin round(angle / (pi/2) (bins-1)),
//     weighted by the voxel count L of the opposite line / (grid / 2).
//  8. D3: sqrt(triangle area) (Heron), bin round(v / max v * (bins - 1)).
//  9. Weights per histogram, in the layout order below: A3 0.5, 0.5, 0.5; D3 0.5, 0.5, 1;
//     D2 0.5, 2, 2; ratio 1. The whole vector then sums to 1.
// Degenerate input: fewer than 3 points, all points within kEsfMinDiagonal of their centroid
// (PCL divides by zero), or no valid triplet gives all zeros. Non-finite coordinates throw
// std::invalid_argument.

#include <cstdint>
#include <vector>

#include "frustum3d/core/base/types.hpp"

namespace frustum3d {

struct EsfConfig {
    int samples = 20000;  ///< accepted point triplets (PCL's 20000); linear cost
    int grid = 64;        ///< voxels along each side of the occupancy cube, in [2, 256] (PCL 64)
    int bins = 64;        ///< bins per histogram, in [1, 1024]; 10 * bins values (PCL 64)
    uint64_t seed = 1;    ///< seed of the triplet sampling
};

/// The histograms in the order they appear in the descriptor (index * bins = offset): PCL's.
enum class EsfHistogram : int {
    kA3In = 0,
    kA3Out,
    kA3Mixed,
    kD3In,
    kD3Out,
    kD3Mixed,
    kD2In,
    kD2Out,
    kD2Mixed,
    kD2Ratio,
};

inline constexpr int kEsfHistograms = 10;
inline constexpr int kEsfSize = 640;  ///< descriptor size with the default 64 bins
/// Clouds whose farthest point is closer than this to their centroid (in the cloud's units) are
/// one point.
inline constexpr float kEsfMinDiagonal = 1e-6f;

/// Descriptor size for a configuration: 10 * bins.
inline int EsfSize(const EsfConfig& config) { return kEsfHistograms * config.bins; }

/// Buffers reused across calls so that ComputeEsf does not allocate once they have grown to the
/// largest cloud, sample count and grid seen. One workspace per thread.
struct EsfWorkspace {
    std::vector<uint8_t> occupancy;    ///< (grid + 2)^3 padded occupancy, zero between calls
    std::vector<int32_t> voxels;       ///< 3 padded voxel coordinates per point
    std::vector<float> scaled;         ///< 3 scaled coordinates per point
    std::vector<float> pair_distance;  ///< 3 per accepted triplet, binned once the max is known
    std::vector<float> triangle_size;  ///< sqrt(area) per accepted triplet
    std::vector<uint8_t> pair_class;   ///< line class per pair
    std::vector<uint8_t> triangle_class;
    std::vector<float> angle_edges;  ///< cosines of the A3 bins' rounding edges
};

/// Throws std::invalid_argument unless 1 <= samples <= 2^22, 2 <= grid <= 256 and
/// 1 <= bins <= 1024.
void ValidateEsfConfig(const EsfConfig& config);

/// The ESF descriptor of a cluster into `out`, which must have EsfSize(config) values.
/// Deterministic for a given cloud, configuration and seed.
void ComputeEsf(const Points& cluster, const EsfConfig& config, EsfWorkspace* workspace,
                Eigen::Ref<Eigen::VectorXf> out);

/// Convenience overload that allocates its workspace and result.
Eigen::VectorXf ComputeEsf(const Points& cluster, const EsfConfig& config = {});

}  // namespace frustum3d
