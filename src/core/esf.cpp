#include "frustum3d/core/esf.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "frustum3d/core/random.hpp"

namespace frustum3d {
namespace {

enum LineClass : uint8_t { kIn = 0, kOut = 1, kMixed = 2 };

// PCL's thresholds, in voxels (esf.hpp of PCL 1.13, lci and computeESF).
constexpr int kLineOutMax = 7;       // a line with at most this many occupied voxels is OUT
constexpr int kTriangleOutMax = 21;  // a triangle with at most this many is OUT
constexpr int kTriangleInGap = 4;    // IN when fewer voxels than this are empty
constexpr float kMinHeron = 0.001f;  // s(s-a)(s-b)(s-c) at or below this: redraw
constexpr int kMaxDrawsPerSample = 16;

struct LineCount {
    int occupied;
    int voxels;
};

// Occupied voxels along the 3D Bresenham line from voxel a towards voxel b, as PCL's lci walks
// it: L = max(|d|) voxels from a, the end voxel excluded. The secondary axes step in closed
// form, offset_k = floor((2 m k + L - 1) / (2 L)) kept incrementally, which is Bresenham's
// error-term rule, so the voxels are PCL's.
inline LineCount WalkLine(const int32_t* a, const int32_t* b, const uint8_t* occupancy,
                          int32_t grid) {
    const int32_t stride[3] = {1, grid, grid * grid};
    int32_t length[3];
    int32_t step[3];
    for (int axis = 0; axis < 3; ++axis) {
        const int32_t d = b[axis] - a[axis];
        length[axis] = std::abs(d);
        step[axis] = d < 0 ? -stride[axis] : stride[axis];
    }
    // PCL's tie order: x, then y, then z as the primary axis.
    int p = 2;
    if (length[0] >= length[1] && length[0] >= length[2]) {
        p = 0;
    } else if (length[1] >= length[2]) {
        p = 1;
    }
    const int q = p == 0 ? 1 : 0;
    const int r = p == 2 ? 1 : 2;
    const int32_t n = length[p];
    const int32_t two_n = 2 * n;
    const int32_t two_q = 2 * length[q];
    const int32_t two_r = 2 * length[r];
    int32_t rest_q = n - 1;
    int32_t rest_r = n - 1;
    int32_t index = a[0] * stride[0] + a[1] * stride[1] + a[2] * stride[2];
    int occupied = occupancy[index];
    for (int32_t k = 1; k < n; ++k) {
        rest_q += two_q;
        rest_r += two_r;
        const bool carry_q = rest_q >= two_n;
        const bool carry_r = rest_r >= two_n;
        rest_q -= carry_q ? two_n : 0;
        rest_r -= carry_r ? two_n : 0;
        index += step[p] + (carry_q ? step[q] : 0) + (carry_r ? step[r] : 0);
        occupied += occupancy[index];
    }
    return {occupied, std::max(n, 1)};
}

inline uint8_t Classify(const LineCount& line) {
    if (line.occupied >= line.voxels - 1) return kIn;
    if (line.occupied <= kLineOutMax) return kOut;
    return kMixed;
}

// PCL's pcl_round for the non-negative values binned here.
inline int Round(float x) { return int(std::floor(x + 0.5f)); }

// The voxel of a scaled coordinate, PCL's asymmetric rule (0 belongs to the voxel below).
inline int32_t VoxelOf(float c, int32_t half, int32_t grid) {
    const int32_t v = c < 0.0f ? int32_t(std::floor(c)) + half : int32_t(std::ceil(c)) + half - 1;
    return std::clamp(v, 0, grid - 1);
}

// Marks (value 1) or clears (value 0) the 3 x 3 x 3 block around each point's voxel.
void Dilate(const int32_t* voxels, size_t count, int32_t grid, uint8_t value, uint8_t* occupancy) {
    for (size_t i = 0; i < count; ++i) {
        const int32_t* v = voxels + 3 * i;
        const int32_t x0 = std::max(v[0] - 1, 0), x1 = std::min(v[0] + 1, grid - 1);
        const int32_t y0 = std::max(v[1] - 1, 0), y1 = std::min(v[1] + 1, grid - 1);
        const int32_t z0 = std::max(v[2] - 1, 0), z1 = std::min(v[2] + 1, grid - 1);
        for (int32_t z = z0; z <= z1; ++z) {
            for (int32_t y = y0; y <= y1; ++y) {
                uint8_t* row = occupancy + (size_t(z) * size_t(grid) + size_t(y)) * size_t(grid);
                for (int32_t x = x0; x <= x1; ++x) row[x] = value;
            }
        }
    }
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
    const size_t n = size_t(cluster.cols());
    if (n < 3) return;
    if (!cluster.allFinite()) throw std::invalid_argument("ESF: non-finite point coordinates");

    // Centre and scale in float, in PCL's order of operations, so that points land in the
    // voxels PCL puts them in.
    Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
    for (size_t i = 0; i < n; ++i) centroid += cluster.col(Eigen::Index(i));
    centroid /= float(n);
    float radius = 0.0f;
    for (size_t i = 0; i < n; ++i) {
        radius = std::max(radius, (cluster.col(Eigen::Index(i)) - centroid).norm());
    }
    if (!(radius >= kEsfMinDiagonal)) return;
    const int32_t grid = config.grid;
    const int32_t half = grid / 2;
    const float scale = 1.0f / radius * float(half);

    std::vector<float>& scaled = workspace->scaled;
    std::vector<int32_t>& voxels = workspace->voxels;
    scaled.resize(3 * n);
    voxels.resize(3 * n);
    for (size_t i = 0; i < n; ++i) {
        for (int axis = 0; axis < 3; ++axis) {
            const float c = (cluster(axis, Eigen::Index(i)) - centroid[axis]) * scale;
            scaled[3 * i + size_t(axis)] = c;
            voxels[3 * i + size_t(axis)] = VoxelOf(c, half, grid);
        }
    }
    std::vector<uint8_t>& occupancy = workspace->occupancy;
    occupancy.resize(size_t(grid) * size_t(grid) * size_t(grid), 0);
    Dilate(voxels.data(), n, grid, 1, occupancy.data());

    const size_t samples = size_t(config.samples);
    std::vector<float>& pair_distance = workspace->pair_distance;
    std::vector<float>& triangle_size = workspace->triangle_size;
    std::vector<uint8_t>& pair_class = workspace->pair_class;
    std::vector<uint8_t>& triangle_class = workspace->triangle_class;
    pair_distance.resize(3 * samples);
    pair_class.resize(3 * samples);
    triangle_size.resize(samples);
    triangle_class.resize(samples);

    const int bins = config.bins;
    const float top_bin = float(bins - 1);
    float* hist = out.data();
    float* a3 = hist + int(EsfHistogram::kA3In) * bins;
    float* ratio_hist = hist + int(EsfHistogram::kD2Ratio) * bins;
    const float angle_to_bin = top_bin / (std::numbers::pi_v<float> / 2.0f);

    SeededRng rng(config.seed);
    const uint64_t max_draws = uint64_t(kMaxDrawsPerSample) * samples;
    size_t accepted = 0;
    float max_pair = 0.0f;
    float max_triangle = 0.0f;
    for (uint64_t draw = 0; draw < max_draws && accepted < samples; ++draw) {
        // Three draws per attempt whatever is rejected, as PCL does, so that the stream maps to
        // the same triplets (tools/pcl_esf_reference relies on it).
        const uint32_t i1 = uint32_t((rng.Next() >> 33) % n);
        const uint32_t i2 = uint32_t((rng.Next() >> 33) % n);
        const uint32_t i3 = uint32_t((rng.Next() >> 33) % n);
        if (i1 == i2 || i1 == i3 || i2 == i3) continue;
        const Eigen::Map<const Eigen::Vector3f> p1(&scaled[3 * i1]);
        const Eigen::Map<const Eigen::Vector3f> p2(&scaled[3 * i2]);
        const Eigen::Map<const Eigen::Vector3f> p3(&scaled[3 * i3]);
        const Eigen::Vector3f v21 = p2 - p1;
        const Eigen::Vector3f v31 = p3 - p1;
        const Eigen::Vector3f v23 = p2 - p3;
        const float a = v21.norm();
        const float b = v31.norm();
        const float c = v23.norm();
        const float s = (a + b + c) * 0.5f;
        const float heron = s * (s - a) * (s - b) * (s - c);
        if (heron <= kMinHeron) continue;
        // Folded angles: at p1 (v21, v31), at p3 (v23, v31), at p2 (v23, v21).
        const float cos1 = std::abs(v21.dot(v31)) / (a * b);
        const float cos3 = std::abs(v23.dot(v31)) / (c * b);
        const float cos2 = std::abs(v23.dot(v21)) / (c * a);
        if (!(cos1 <= 1.0f && cos2 <= 1.0f && cos3 <= 1.0f)) continue;  // PCL: acos is NaN
        const int th1 = Round(std::acos(cos1) * angle_to_bin);
        const int th3 = Round(std::acos(cos3) * angle_to_bin);
        const int th2 = Round(std::acos(cos2) * angle_to_bin);

        const int32_t* w1 = &voxels[3 * i1];
        const int32_t* w2 = &voxels[3 * i2];
        const int32_t* w3 = &voxels[3 * i3];
        const LineCount l12 = WalkLine(w1, w2, occupancy.data(), grid);
        const LineCount l13 = WalkLine(w1, w3, occupancy.data(), grid);
        const LineCount l23 = WalkLine(w2, w3, occupancy.data(), grid);
        const uint8_t c12 = Classify(l12);
        const uint8_t c13 = Classify(l13);
        const uint8_t c23 = Classify(l23);
        for (const LineCount* line : {&l12, &l13, &l23}) {
            if (Classify(*line) == kMixed) {
                ratio_hist[Round(float(line->occupied) / float(line->voxels) * top_bin)] += 1.0f;
            }
        }
        pair_distance[3 * accepted] = a;
        pair_distance[3 * accepted + 1] = b;
        pair_distance[3 * accepted + 2] = c;
        pair_class[3 * accepted] = c12;
        pair_class[3 * accepted + 1] = c13;
        pair_class[3 * accepted + 2] = c23;
        max_pair = std::max({max_pair, a, b, c});

        const int occupied = l12.occupied + l13.occupied + l23.occupied;
        const int total = l12.voxels + l13.voxels + l23.voxels;
        const uint8_t shape = occupied <= kTriangleOutMax         ? kOut
                              : total - occupied < kTriangleInGap ? kIn
                                                                  : kMixed;
        // Each angle weighs as many voxels as the line opposite it has.
        float* a3_class = a3 + shape * bins;
        a3_class[th1] += float(l23.voxels);
        a3_class[th3] += float(l12.voxels);
        a3_class[th2] += float(l13.voxels);
        const float size = std::sqrt(std::sqrt(heron));
        triangle_size[accepted] = size;
        triangle_class[accepted] = shape;
        max_triangle = std::max(max_triangle, size);
        ++accepted;
    }
    Dilate(voxels.data(), n, grid, 0, occupancy.data());
    if (accepted == 0) return;

    float* d2 = hist + int(EsfHistogram::kD2In) * bins;
    float* d3 = hist + int(EsfHistogram::kD3In) * bins;
    const float pair_to_bin = top_bin / max_pair;
    const float triangle_to_bin = top_bin / max_triangle;
    for (size_t k = 0; k < 3 * accepted; ++k) {
        d2[pair_class[k] * bins + Round(pair_distance[k] * pair_to_bin)] += 1.0f;
    }
    for (size_t k = 0; k < accepted; ++k) {
        d3[triangle_class[k] * bins + Round(triangle_size[k] * triangle_to_bin)] += 1.0f;
    }

    // PCL's weights (A3 also divides its voxel counts by grid / 2), then a unit sum.
    const float a3_weight = 0.5f / float(half);
    const float weights[kEsfHistograms] = {a3_weight, a3_weight, a3_weight, 0.5f, 0.5f,
                                           1.0f,      0.5f,      2.0f,      2.0f, 1.0f};
    for (int h = 0; h < kEsfHistograms; ++h) out.segment(h * bins, bins) *= weights[h];
    out /= out.sum();
}

Eigen::VectorXf ComputeEsf(const Points& cluster, const EsfConfig& config) {
    ValidateEsfConfig(config);
    EsfWorkspace workspace;
    Eigen::VectorXf out(EsfSize(config));
    ComputeEsf(cluster, config, &workspace, out);
    return out;
}

}  // namespace frustum3d
