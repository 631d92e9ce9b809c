#include "frustum3d/core/features/esf.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "frustum3d/core/base/random.hpp"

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
// form, offset_k = floor((2 m k + L - 1) / (2 L)) (Bresenham's error-term rule, so the voxels
// are PCL's), which lets four voxels k, k+1, k+2, k+3 advance by four steps at once: the walk
// is the descriptor's hot loop. GCC/Clang vector extension (SSE2, NEON).
inline LineCount WalkLine(const int32_t* a, const int32_t* b, const uint8_t* occupancy,
                          int32_t side) {
    const int32_t stride[3] = {1, side, side * side};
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
    const int32_t start = a[0] * stride[0] + a[1] * stride[1] + a[2] * stride[2];
    if (n <= 1) return {occupancy[start], 1};
    const int32_t two_n = 2 * n;
    const int32_t two_q = 2 * length[q];
    const int32_t two_r = 2 * length[r];

    using V4 = int32_t __attribute__((vector_size(16)));
    // Lane j: voxel k = j, its index and the remainders of both secondary offsets.
    int32_t lane_index[4];
    int32_t lane_q[4];
    int32_t lane_r[4];
    {
        int32_t i = start;
        int32_t rq = n - 1;
        int32_t rr = n - 1;
        for (int j = 0; j < 4; ++j) {
            lane_index[j] = i;
            lane_q[j] = rq;
            lane_r[j] = rr;
            rq += two_q;
            rr += two_r;
            const bool cq = rq >= two_n;
            const bool cr = rr >= two_n;
            rq -= cq ? two_n : 0;
            rr -= cr ? two_n : 0;
            i += step[p] + (cq ? step[q] : 0) + (cr ? step[r] : 0);
        }
    }
    V4 index = {lane_index[0], lane_index[1], lane_index[2], lane_index[3]};
    V4 rest_q = {lane_q[0], lane_q[1], lane_q[2], lane_q[3]};
    V4 rest_r = {lane_r[0], lane_r[1], lane_r[2], lane_r[3]};
    // Four steps: 8m = quotient * 2n + remainder, plus a carry where the remainder overflows.
    // The quotient is at most 4 (m <= n): compares, not a division.
    auto quotient = [two_n](int32_t eight_m) {
        return int32_t(eight_m >= two_n) + int32_t(eight_m >= 2 * two_n) +
               int32_t(eight_m >= 3 * two_n) + int32_t(eight_m >= 4 * two_n);
    };
    const int32_t quotient_q = quotient(4 * two_q);
    const int32_t quotient_r = quotient(4 * two_r);
    const V4 add_q = V4{} + (4 * two_q - quotient_q * two_n);
    const V4 add_r = V4{} + (4 * two_r - quotient_r * two_n);
    const V4 wrap = V4{} + two_n;
    const V4 step4 = V4{} + (4 * step[p] + quotient_q * step[q] + quotient_r * step[r]);
    const V4 carry_q = V4{} + step[q];
    const V4 carry_r = V4{} + step[r];
    int occupied = 0;
    int32_t k = 0;
    for (; k + 4 <= n; k += 4) {
        occupied +=
            occupancy[index[0]] + occupancy[index[1]] + occupancy[index[2]] + occupancy[index[3]];
        rest_q += add_q;
        rest_r += add_r;
        const V4 over_q = rest_q >= wrap;  // -1 where the offset carries
        const V4 over_r = rest_r >= wrap;
        rest_q -= wrap & over_q;
        rest_r -= wrap & over_r;
        index += step4 + (carry_q & over_q) + (carry_r & over_r);
    }
    for (int j = 0; k < n; ++j, ++k) occupied += occupancy[index[j]];
    return {occupied, n};
}

inline uint8_t Classify(const LineCount& line) {
    if (line.occupied >= line.voxels - 1) return kIn;
    if (line.occupied <= kLineOutMax) return kOut;
    return kMixed;
}

// PCL's pcl_round for the non-negative values binned here.
inline int Round(float x) { return int(std::floor(x + 0.5f)); }

// The A3 bin of a folded cosine x in [0, 1], round(acos(x) / (pi/2) (bins - 1)), without acos
// (three per triplet): a polynomial arccosine (Abramowitz & Stegun 4.4.45, error < 7e-5 rad,
// under a tenth of a bin up to 1024 bins) guesses the bin, and the cosines of the rounding edges
// correct it by one: bin >= k + 1 <=> x <= edge[k] = cos((k + 0.5) (pi/2) / (bins - 1)).
class AngleBins {
  public:
    AngleBins(int bins, const float* edges)
        : top_(bins - 1),
          scale_(float(bins - 1) / (std::numbers::pi_v<float> / 2.0f)),
          edges_(edges) {}
    static float Edge(int k, int bins) {
        return float(std::cos((k + 0.5) * (std::numbers::pi / 2.0) / double(bins - 1)));
    }
    int operator()(float x) const {
        const float angle = std::sqrt(1.0f - x) *
                            (1.5707288f + x * (-0.2121144f + x * (0.0742610f + x * -0.0187293f)));
        int bin = std::min(top_, Round(angle * scale_));
        if (bin > 0 && x > edges_[bin - 1]) --bin;
        if (bin < top_ && x <= edges_[bin]) ++bin;
        return bin;
    }

  private:
    int top_;
    float scale_;
    const float* edges_;
};

// x % d for 32-bit x and d, exactly, with two multiplications instead of a division (Lemire,
// Kaser & Kurz 2019, "Faster remainder by direct computation").
class FastModulo {
  public:
    explicit FastModulo(uint32_t d) : d_(d), m_(~uint64_t(0) / d + 1) {}
    uint32_t operator()(uint32_t x) const {
        const uint64_t low = m_ * x;
        __extension__ using U128 = unsigned __int128;
        return uint32_t((U128(low) * d_) >> 64);
    }

  private:
    uint64_t d_;
    uint64_t m_;
};

// The voxel of a scaled coordinate, PCL's asymmetric rule (0 belongs to the voxel below), plus
// 1 for the padding layer of the occupancy grid.
inline int32_t PaddedVoxelOf(float c, int32_t half, int32_t grid) {
    const int32_t v = c < 0.0f ? int32_t(std::floor(c)) + half : int32_t(std::ceil(c)) + half - 1;
    return std::clamp(v, 0, grid - 1) + 1;
}

// Marks (value 1) or clears (value 0) the 3 x 3 x 3 block around each point's voxel. The grid
// has a layer of padding voxels on every side, never walked, so the block needs no bounds check.
void Dilate(const int32_t* voxels, size_t count, int32_t side, uint8_t value, uint8_t* occupancy) {
    const uint8_t* previous = nullptr;
    for (size_t i = 0; i < count; ++i) {
        const int32_t* v = voxels + 3 * i;
        uint8_t* centre = occupancy + (v[2] * side + v[1]) * side + v[0];
        // Consecutive LiDAR points often share a voxel: its block is done already.
        if (centre == previous) continue;
        previous = centre;
        for (int32_t dz = -1; dz <= 1; ++dz) {
            for (int32_t dy = -1; dy <= 1; ++dy) {
                uint8_t* row = centre + (dz * side + dy) * side;
                row[-1] = value;
                row[0] = value;
                row[1] = value;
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

namespace {

// The cloud centred on its centroid and scaled so that the farthest point is at radius grid / 2,
// in float and in PCL's order of operations, so that points land in the voxels PCL puts them
// in; then the occupancy grid with each point's 3x3x3 neighbourhood marked. False (nothing
// done) when every point is at the centroid.
bool Voxelize(const Points& cluster, int32_t grid, EsfWorkspace* workspace) {
    const size_t n = size_t(cluster.cols());
    Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
    for (size_t i = 0; i < n; ++i) centroid += cluster.col(Eigen::Index(i));
    centroid /= float(n);
    float radius = 0.0f;
    for (size_t i = 0; i < n; ++i) {
        radius = std::max(radius, (cluster.col(Eigen::Index(i)) - centroid).norm());
    }
    if (!(radius >= kEsfMinDiagonal)) return false;
    const int32_t half = grid / 2;
    const float scale = 1.0f / radius * float(half);
    workspace->scaled.resize(3 * n);
    workspace->voxels.resize(3 * n);
    for (size_t i = 0; i < n; ++i) {
        for (int axis = 0; axis < 3; ++axis) {
            const float c = (cluster(axis, Eigen::Index(i)) - centroid[axis]) * scale;
            workspace->scaled[3 * i + size_t(axis)] = c;
            workspace->voxels[3 * i + size_t(axis)] = PaddedVoxelOf(c, half, grid);
        }
    }
    const int32_t side = grid + 2;
    workspace->occupancy.resize(size_t(side) * size_t(side) * size_t(side), 0);
    Dilate(workspace->voxels.data(), n, side, 1, workspace->occupancy.data());
    return true;
}

// What the triplet sampling keeps: the A3 and ratio histograms are filled as it goes; D2 and D3
// need the largest value first, so their samples are stored.
struct TripletSamples {
    size_t accepted = 0;
    float max_pair = 0.0f;
    float max_triangle = 0.0f;
};

// Draws triplets until `samples` are accepted (or the draw budget ends), with PCL's rejection
// rules, line classes and per-triangle classes.
TripletSamples SampleTriplets(size_t n, const EsfConfig& config, EsfWorkspace* workspace,
                              float* hist) {
    const size_t samples = size_t(config.samples);
    workspace->pair_distance.resize(3 * samples);
    workspace->pair_class.resize(3 * samples);
    workspace->triangle_size.resize(samples);
    workspace->triangle_class.resize(samples);
    const int bins = config.bins;
    const float top_bin = float(bins - 1);
    float* a3 = hist + int(EsfHistogram::kA3In) * bins;
    float* ratio_hist = hist + int(EsfHistogram::kD2Ratio) * bins;
    std::vector<float>& edges = workspace->angle_edges;
    if (edges.size() != size_t(bins - 1)) {
        edges.resize(size_t(bins - 1));
        for (int k = 0; k + 1 < bins; ++k) edges[size_t(k)] = AngleBins::Edge(k, bins);
    }
    const AngleBins angle_bin(bins, edges.data());
    const FastModulo modulo{uint32_t(n)};
    const int32_t side = config.grid + 2;
    const float* scaled = workspace->scaled.data();
    const int32_t* voxels = workspace->voxels.data();
    const uint8_t* occupancy = workspace->occupancy.data();

    SeededRng rng(config.seed);
    const uint64_t max_draws = uint64_t(kMaxDrawsPerSample) * samples;
    TripletSamples out;
    for (uint64_t draw = 0; draw < max_draws && out.accepted < samples; ++draw) {
        // Three draws per attempt whatever is rejected, as PCL does, so that the stream maps to
        // the same triplets (tools/pcl_esf_reference relies on it).
        const uint32_t i1 = modulo(uint32_t(rng.Next() >> 33));
        const uint32_t i2 = modulo(uint32_t(rng.Next() >> 33));
        const uint32_t i3 = modulo(uint32_t(rng.Next() >> 33));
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

        const LineCount l12 = WalkLine(&voxels[3 * i1], &voxels[3 * i2], occupancy, side);
        const LineCount l13 = WalkLine(&voxels[3 * i1], &voxels[3 * i3], occupancy, side);
        const LineCount l23 = WalkLine(&voxels[3 * i2], &voxels[3 * i3], occupancy, side);
        for (const LineCount* line : {&l12, &l13, &l23}) {
            if (Classify(*line) == kMixed) {
                ratio_hist[Round(float(line->occupied) / float(line->voxels) * top_bin)] += 1.0f;
            }
        }
        const size_t k = out.accepted;
        workspace->pair_distance[3 * k] = a;
        workspace->pair_distance[3 * k + 1] = b;
        workspace->pair_distance[3 * k + 2] = c;
        workspace->pair_class[3 * k] = Classify(l12);
        workspace->pair_class[3 * k + 1] = Classify(l13);
        workspace->pair_class[3 * k + 2] = Classify(l23);
        out.max_pair = std::max({out.max_pair, a, b, c});

        const int occupied = l12.occupied + l13.occupied + l23.occupied;
        const int total = l12.voxels + l13.voxels + l23.voxels;
        const uint8_t shape = occupied <= kTriangleOutMax         ? kOut
                              : total - occupied < kTriangleInGap ? kIn
                                                                  : kMixed;
        // Each angle weighs as many voxels as the line opposite it has.
        float* a3_class = a3 + shape * bins;
        a3_class[angle_bin(cos1)] += float(l23.voxels);
        a3_class[angle_bin(cos3)] += float(l12.voxels);
        a3_class[angle_bin(cos2)] += float(l13.voxels);
        const float size = std::sqrt(std::sqrt(heron));
        workspace->triangle_size[k] = size;
        workspace->triangle_class[k] = shape;
        out.max_triangle = std::max(out.max_triangle, size);
        ++out.accepted;
    }
    return out;
}

// D2 and D3 scaled by their largest sample, binned with round(x * (bins - 1)); then PCL's weights
// (A3 also divides its voxel counts by grid / 2) and a unit sum.
void FinishHistograms(const TripletSamples& t, const EsfConfig& config,
                      const EsfWorkspace& workspace, Eigen::Ref<Eigen::VectorXf> out) {
    const int bins = config.bins;
    const float top_bin = float(bins - 1);
    float* d2 = out.data() + int(EsfHistogram::kD2In) * bins;
    float* d3 = out.data() + int(EsfHistogram::kD3In) * bins;
    const float pair_to_bin = top_bin / t.max_pair;
    const float triangle_to_bin = top_bin / t.max_triangle;
    for (size_t k = 0; k < 3 * t.accepted; ++k) {
        d2[workspace.pair_class[k] * bins + Round(workspace.pair_distance[k] * pair_to_bin)] +=
            1.0f;
    }
    for (size_t k = 0; k < t.accepted; ++k) {
        d3[workspace.triangle_class[k] * bins +
           Round(workspace.triangle_size[k] * triangle_to_bin)] += 1.0f;
    }
    const float a3_weight = 0.5f / float(config.grid / 2);
    const float weights[kEsfHistograms] = {a3_weight, a3_weight, a3_weight, 0.5f, 0.5f,
                                           1.0f,      0.5f,      2.0f,      2.0f, 1.0f};
    for (int h = 0; h < kEsfHistograms; ++h) out.segment(h * bins, bins) *= weights[h];
    out /= out.sum();
}

}  // namespace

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
    if (!Voxelize(cluster, config.grid, workspace)) return;
    const TripletSamples triplets = SampleTriplets(n, config, workspace, out.data());
    // Clear the grid for the next call (only the cells this cloud marked).
    Dilate(workspace->voxels.data(), n, config.grid + 2, 0, workspace->occupancy.data());
    if (triplets.accepted > 0) FinishHistograms(triplets, config, *workspace, out);
}

Eigen::VectorXf ComputeEsf(const Points& cluster, const EsfConfig& config) {
    ValidateEsfConfig(config);
    EsfWorkspace workspace;
    Eigen::VectorXf out(EsfSize(config));
    ComputeEsf(cluster, config, &workspace, out);
    return out;
}

}  // namespace frustum3d
