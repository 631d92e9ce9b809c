#include "frustum3d/core/esf.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace frustum3d {
namespace {

// SplitMix64: tiny, fast, statistically sound for sampling, and (unlike the std distributions)
// gives the same stream with every standard library.
class SplitMix64 {
  public:
    explicit SplitMix64(uint64_t seed) : state_(seed) {}
    uint64_t Next() {
        uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }

  private:
    uint64_t state_;
};

// Index in [0, n) from 32 random bits (multiply-shift; the bias n / 2^32 is negligible here).
inline uint32_t Bounded(uint32_t bits, uint32_t n) { return uint32_t((uint64_t(bits) * n) >> 32); }

enum LineClass : int { kIn = 0, kOut = 1, kMixed = 2 };

constexpr int kFixedShift = 16;  // positions in voxel units as 16.16 fixed point
constexpr int32_t kOne = 1 << kFixedShift;

// Linear voxel index from integer voxel coordinates. Shifts for power-of-two grids (the default
// 64): the index is computed on every step of every line, the descriptor's hot loop.
struct ShiftIndex {
    int shift;
    uint32_t operator()(int32_t x, int32_t y, int32_t z) const {
        return uint32_t((((z << shift) | y) << shift) | x);
    }
    template <class V>
    V Vector(V x, V y, V z) const {
        return (((z << shift) | y) << shift) | x;
    }
};
struct MultiplyIndex {
    int32_t grid;
    uint32_t operator()(int32_t x, int32_t y, int32_t z) const {
        return uint32_t((z * grid + y) * grid + x);
    }
    template <class V>
    V Vector(V x, V y, V z) const {
        return (z * grid + y) * grid + x;
    }
};

// Fraction of occupied voxels along the segment between two points (fixed-point positions in
// voxel units), sampled about once per voxel along the dominant axis and excluding the two end
// samples: the points' own voxels are occupied by construction and would only dilute the ratio.
// Walking between the points themselves rather than their voxel centres keeps a densely sampled
// straight edge IN: its voxels are the ones the segment crosses.
template <class Index>
inline float LineRatio(const int32_t* a, const int32_t* b, const uint8_t* occupancy,
                       const Index& index) {
    const int32_t dx = b[0] - a[0];
    const int32_t dy = b[1] - a[1];
    const int32_t dz = b[2] - a[2];
    const int32_t longest = std::max({std::abs(dx), std::abs(dy), std::abs(dz)});
    const int32_t steps = (longest + kOne - 1) >> kFixedShift;  // ceil, in voxels
    if (steps <= 1) return 1.0f;
    // One float reciprocal instead of three integer divisions. The steps truncate towards zero
    // and err by < 2^-23 relative, so every sample stays between the two points, inside the grid.
    const float inverse = 1.0f / float(steps);
    const int32_t sx = int32_t(float(dx) * inverse);
    const int32_t sy = int32_t(float(dy) * inverse);
    const int32_t sz = int32_t(float(dz) * inverse);
    // Four samples at a time with the GCC/Clang vector extension (SSE2, NEON): the index
    // arithmetic, not the loads, is what the walk spends its time on.
    using V4 = int32_t __attribute__((vector_size(16)));
    int32_t occupied = 0;
    int32_t i = 1;
    if (steps > 4) {
        V4 x = {a[0] + sx, a[0] + 2 * sx, a[0] + 3 * sx, a[0] + 4 * sx};
        V4 y = {a[1] + sy, a[1] + 2 * sy, a[1] + 3 * sy, a[1] + 4 * sy};
        V4 z = {a[2] + sz, a[2] + 2 * sz, a[2] + 3 * sz, a[2] + 4 * sz};
        const V4 vx = {4 * sx, 4 * sx, 4 * sx, 4 * sx};
        const V4 vy = {4 * sy, 4 * sy, 4 * sy, 4 * sy};
        const V4 vz = {4 * sz, 4 * sz, 4 * sz, 4 * sz};
        for (; i + 3 < steps; i += 4) {
            const V4 k = index.Vector(x >> kFixedShift, y >> kFixedShift, z >> kFixedShift);
            occupied += occupancy[k[0]] + occupancy[k[1]] + occupancy[k[2]] + occupancy[k[3]];
            x += vx;
            y += vy;
            z += vz;
        }
    }
    int32_t x = a[0] + (i - 1) * sx;  // the sample before i
    int32_t y = a[1] + (i - 1) * sy;
    int32_t z = a[2] + (i - 1) * sz;
    for (; i < steps; ++i) {
        x += sx;
        y += sy;
        z += sz;
        occupied += occupancy[index(x >> kFixedShift, y >> kFixedShift, z >> kFixedShift)];
    }
    return float(occupied) / float(steps - 1);
}

inline int Bin(float value, int bins) {
    // value >= 0 always; the clamp catches value == 1 and rounding just above it.
    return std::min(bins - 1, int(value * float(bins)));
}

// A3 bins without std::acos (three per triplet, the largest cost after the line walks): a
// polynomial arccosine (Abramowitz & Stegun 4.4.45, error < 7e-5 rad, well under a bin for up to
// 1024 bins) guesses the bin, and the cosines of the bin edges correct the guess by one, so the
// bin is exactly the one whose edges bracket the cosine.
class AngleBins {
  public:
    explicit AngleBins(int bins) : bins_(bins) {}
    // edge(k) = cos(k pi / bins): angle >= k pi / bins <=> cosine <= edge(k).
    float Edge(int k) const {
        return std::cos(float(k) * std::numbers::pi_v<float> / float(bins_));
    }

    int operator()(float cosine, const float* edges) const {
        const float x = std::abs(cosine);
        float angle = std::sqrt(1.0f - x) *
                      (1.5707288f + x * (-0.2121144f + x * (0.0742610f + x * -0.0187293f)));
        if (cosine < 0.0f) angle = std::numbers::pi_v<float> - angle;
        int bin = std::clamp(int(angle * (float(bins_) / std::numbers::pi_v<float>)), 0, bins_ - 1);
        if (bin > 0 && cosine > edges[bin]) --bin;
        if (bin < bins_ - 1 && cosine <= edges[bin + 1]) ++bin;
        return bin;
    }

  private:
    int bins_;
};

// Marks the points' voxels, samples the triplets into `out` (zeroed), clears the voxels again so
// that the grid is all zero between calls, and normalises each family.
template <class Index>
void SampleTriplets(const Points& cluster, const EsfConfig& config, float diagonal,
                    const int32_t* voxel, const Index& index, uint8_t* occupancy,
                    const float* angle_edges, Eigen::Ref<Eigen::VectorXf> out) {
    const uint32_t count = uint32_t(cluster.cols());
    auto voxel_index = [&](uint32_t i) {
        const int32_t* v = voxel + 3 * i;
        return index(v[0] >> kFixedShift, v[1] >> kFixedShift, v[2] >> kFixedShift);
    };
    for (uint32_t i = 0; i < count; ++i) occupancy[voxel_index(i)] = 1;

    const int bins = config.bins;
    float* hist = out.data();
    auto add = [&](EsfHistogram histogram, int line_class, int bin) {
        hist[(int(histogram) + line_class) * bins + bin] += 1.0f;
    };
    // Branch-free (the classes are unpredictable): IN = 0, OUT = 1, MIXED = 2.
    const float in_ratio = config.in_ratio;
    const float out_ratio = config.out_ratio;
    auto classify = [&](float ratio) {
        return kMixed - 2 * int(ratio >= in_ratio) - int(ratio <= out_ratio);
    };
    const float inv_diagonal = 1.0f / diagonal;
    const AngleBins angle_bin(bins);
    // sqrt(area) / sqrt(sqrt(3) / 4): the equilateral triangle of side 1 is the largest one whose
    // sides are all <= 1, which holds for distances in units of the bounding-box diagonal.
    const float d3_scale = inv_diagonal / std::sqrt(std::sqrt(3.0f) / 4.0f);

    SplitMix64 rng(config.seed);
    int a3_samples = 0;
    for (int s = 0; s < config.samples; ++s) {
        const uint64_t r = rng.Next();
        const uint32_t i0 = Bounded(uint32_t(r), count);
        uint32_t i1 = Bounded(uint32_t(r >> 32), count);
        while (i1 == i0) i1 = Bounded(uint32_t(rng.Next()), count);
        uint32_t i2 = Bounded(uint32_t(rng.Next()), count);
        while (i2 == i0 || i2 == i1) i2 = Bounded(uint32_t(rng.Next()), count);

        const Eigen::Vector3f p0 = cluster.col(i0);
        const Eigen::Vector3f e01 = cluster.col(i1) - p0;
        const Eigen::Vector3f e02 = cluster.col(i2) - p0;
        const Eigen::Vector3f e12 = e02 - e01;
        const float q01 = e01.squaredNorm();
        const float q02 = e02.squaredNorm();
        const float q12 = e12.squaredNorm();

        const float r01 = LineRatio(voxel + 3 * i0, voxel + 3 * i1, occupancy, index);
        const float r02 = LineRatio(voxel + 3 * i0, voxel + 3 * i2, occupancy, index);
        const float r12 = LineRatio(voxel + 3 * i1, voxel + 3 * i2, occupancy, index);
        const int c01 = classify(r01);
        const int c02 = classify(r02);
        const int c12 = classify(r12);

        add(EsfHistogram::kD2In, c01, Bin(std::sqrt(q01) * inv_diagonal, bins));
        add(EsfHistogram::kD2In, c02, Bin(std::sqrt(q02) * inv_diagonal, bins));
        add(EsfHistogram::kD2In, c12, Bin(std::sqrt(q12) * inv_diagonal, bins));
        add(EsfHistogram::kD2Ratio, 0, Bin(r01, bins));
        add(EsfHistogram::kD2Ratio, 0, Bin(r02, bins));
        add(EsfHistogram::kD2Ratio, 0, Bin(r12, bins));

        // The angle at each vertex, classed by the line opposite it.
        auto angle = [&](float dot, float squared_lengths, int opposite_class) {
            if (!(squared_lengths > 0.0f)) return;  // a zero-length side has no angle
            const float cosine = std::clamp(dot / std::sqrt(squared_lengths), -1.0f, 1.0f);
            add(EsfHistogram::kA3In, opposite_class, angle_bin(cosine, angle_edges));
            ++a3_samples;
        };
        angle(e01.dot(e02), q01 * q02, c12);
        angle(-e01.dot(e12), q01 * q12, c02);
        angle(e02.dot(e12), q02 * q12, c01);

        const float area = 0.5f * e01.cross(e02).norm();
        const int all_in = int((c01 | c02 | c12) == kIn);
        const int all_out = int(c01 == kOut) & int(c02 == kOut) & int(c12 == kOut);
        const int d3_class = kMixed - 2 * all_in - all_out;
        add(EsfHistogram::kD3In, d3_class, Bin(std::sqrt(area) * d3_scale, bins));
    }
    for (uint32_t i = 0; i < count; ++i) occupancy[voxel_index(i)] = 0;

    // Each family sums to 1 (see the header).
    const float pair_samples = 3.0f * float(config.samples);
    out.segment(int(EsfHistogram::kD2In) * bins, 3 * bins) /= pair_samples;
    out.segment(int(EsfHistogram::kD2Ratio) * bins, bins) /= pair_samples;
    out.segment(int(EsfHistogram::kD3In) * bins, 3 * bins) /= float(config.samples);
    if (a3_samples > 0) out.segment(int(EsfHistogram::kA3In) * bins, 3 * bins) /= float(a3_samples);
}

}  // namespace

void ValidateEsfConfig(const EsfConfig& config) {
    if (config.samples < 1 || config.samples > (1 << 22)) {
        throw std::invalid_argument("ESF: samples must be in [1, 2^22], got " +
                                    std::to_string(config.samples));
    }
    if (config.grid < 2 || config.grid > 256) {
        throw std::invalid_argument("ESF: grid must be in [2, 256], got " +
                                    std::to_string(config.grid));
    }
    if (config.bins < 1 || config.bins > 1024) {
        throw std::invalid_argument("ESF: bins must be in [1, 1024], got " +
                                    std::to_string(config.bins));
    }
    if (!(config.out_ratio >= 0.0f && config.out_ratio < config.in_ratio &&
          config.in_ratio <= 1.0f)) {
        throw std::invalid_argument("ESF: need 0 <= out_ratio < in_ratio <= 1");
    }
}

void ComputeEsf(const Points& cluster, const EsfConfig& config, EsfWorkspace* workspace,
                Eigen::Ref<Eigen::VectorXf> out) {
    ValidateEsfConfig(config);
    if (workspace == nullptr) throw std::invalid_argument("ESF: null workspace");
    if (out.size() != EsfSize(config)) {
        throw std::invalid_argument("ESF: output has " + std::to_string(out.size()) +
                                    " values, expected " + std::to_string(EsfSize(config)));
    }
    out.setZero();
    const Eigen::Index n = cluster.cols();
    if (n < 3) return;
    if (!cluster.allFinite()) throw std::invalid_argument("ESF: non-finite point coordinates");

    const Eigen::Vector3f lo = cluster.rowwise().minCoeff();
    const Eigen::Vector3f extent = cluster.rowwise().maxCoeff() - lo;
    const float diagonal = extent.norm();
    if (!(diagonal >= kEsfMinDiagonal)) return;

    // Voxelise: a cube whose side is the largest extent, anchored at the box's minimum corner.
    // Each point's position is kept in voxel units (fixed point); its voxel is the integer part.
    const int32_t grid = config.grid;
    const float to_fixed = float(grid) / extent.maxCoeff() * float(kOne);
    const int32_t top = grid * kOne - 1;
    std::vector<int32_t>& voxels = workspace->voxels;
    voxels.resize(size_t(3 * n));
    for (Eigen::Index i = 0; i < n; ++i) {
        int32_t* v = &voxels[size_t(3 * i)];
        for (int axis = 0; axis < 3; ++axis) {
            v[axis] = std::min(top, int32_t((cluster(axis, i) - lo[axis]) * to_fixed));
        }
    }
    std::vector<uint8_t>& occupancy = workspace->occupancy;
    occupancy.resize(size_t(grid) * size_t(grid) * size_t(grid), 0);

    std::vector<float>& edges = workspace->angle_edges;
    if (edges.size() != size_t(config.bins + 1)) {
        const AngleBins angle_bins(config.bins);
        edges.resize(size_t(config.bins + 1));
        for (int k = 0; k <= config.bins; ++k) edges[size_t(k)] = angle_bins.Edge(k);
    }

    if ((grid & (grid - 1)) == 0) {
        const ShiftIndex index{std::countr_zero(uint32_t(grid))};
        SampleTriplets(cluster, config, diagonal, voxels.data(), index, occupancy.data(),
                       edges.data(), out);
    } else {
        const MultiplyIndex index{grid};
        SampleTriplets(cluster, config, diagonal, voxels.data(), index, occupancy.data(),
                       edges.data(), out);
    }
}

Eigen::VectorXf ComputeEsf(const Points& cluster, const EsfConfig& config) {
    ValidateEsfConfig(config);
    EsfWorkspace workspace;
    Eigen::VectorXf out(EsfSize(config));
    ComputeEsf(cluster, config, &workspace, out);
    return out;
}

}  // namespace frustum3d
