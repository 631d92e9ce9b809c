#include "frustum3d/core/segmentation/ground.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

#include "frustum3d/core/base/random.hpp"
#include "ground_internal.hpp"

namespace frustum3d {
namespace {

void ValidateLocal(const GroundConfig::Local& c) {
    auto fail = [](const std::string& what) {
        throw std::invalid_argument("GroundConfig::local: " + what);
    };
    if (!(c.cell_size >= 0.5 && c.cell_size <= 100.0)) fail("cell_size must be in [0.5, 100] m");
    if (c.window < 0 || c.window > 5) fail("window must be in [0, 5]");
    if (!(c.range > 0.0 && c.range <= 1000.0)) fail("range must be in (0, 1000] m");
    if (c.range / c.cell_size > 2000.0) fail("range / cell_size must be <= 2000");
    if (!(c.max_offset > 0.0 && std::isfinite(c.max_offset))) fail("max_offset must be > 0");
    if (c.lowest_points < 1) fail("lowest_points must be >= 1");
    if (!(c.seed_band > 0.0 && std::isfinite(c.seed_band))) fail("seed_band must be > 0");
    if (!(c.fit_band > 0.0 && std::isfinite(c.fit_band))) fail("fit_band must be > 0");
    if (c.refine_iterations < 0) fail("refine_iterations must be >= 0");
    if (c.min_points < 3) fail("min_points must be >= 3");
    if (c.max_cell_points < 1) fail("max_cell_points must be >= 1");
    if (!(c.max_normal_angle_deg >= 0.0 && c.max_normal_angle_deg < 90.0)) {
        fail("max_normal_angle_deg must be in [0, 90)");
    }
}

void ValidatePlane(const GroundConfig& c) {
    auto fail = [](const std::string& what) {
        throw std::invalid_argument("GroundConfig: " + what);
    };
    if (!(std::isfinite(c.inlier_distance) && c.inlier_distance > 0.0)) {
        fail("inlier_distance must be finite and positive");
    }
    if (!(c.max_normal_angle_deg >= 0.0 && c.max_normal_angle_deg <= 90.0)) {
        fail("max_normal_angle_deg must be in [0, 90]");
    }
    if (c.iterations < 1) fail("iterations must be >= 1");
    if (c.sample_points < 3) fail("sample_points must be >= 3");
    if (!(c.fit_range > 0.0)) fail("fit_range must be positive");
    if (std::isnan(c.max_height)) fail("max_height is NaN");
    if (!(c.below_margin >= 0.0)) fail("below_margin must be >= 0");
    if (c.min_inliers < 0) fail("min_inliers must be >= 0");
    if (c.refine_iterations < 0) fail("refine_iterations must be >= 0");
}

// The candidates as structure of arrays (x, y, z apart) so that the loops over them vectorize;
// in double precision, as the plane arithmetic always was. The arrays are padded with NaN to a
// whole number of lanes (a NaN point is never an inlier). Reused by every fit on this thread.
constexpr size_t kLanes = 4;
struct CandidateArrays {
    std::vector<double> x, y, z;  ///< at least Padded() each; they never shrink (no refill)
    size_t n = 0;                 ///< candidates
    Eigen::Index size() const { return Eigen::Index(n); }
    size_t Padded() const { return (n + kLanes - 1) / kLanes * kLanes; }
    void Reserve(size_t count) {
        for (auto* a : {&x, &y, &z}) {
            if (a->size() < count + kLanes) a->resize(count + kLanes);
        }
    }
    // Sets the count after the first `count` entries were written, and the padding.
    void Resize(size_t count) {
        Reserve(count);
        n = count;
        for (auto* a : {&x, &y, &z}) {
            std::fill(a->begin() + std::ptrdiff_t(n), a->begin() + std::ptrdiff_t(Padded()),
                      std::nan(""));
        }
    }
};

// Four doubles (one AVX2 register, two SSE2 ones) and their comparison masks (GCC / Clang vector
// extensions: the same arithmetic per lane on every CPU).
using Lanes = double __attribute__((vector_size(kLanes * sizeof(double))));
using LaneMask = std::int64_t __attribute__((vector_size(kLanes * sizeof(double))));

// (Helpers take lanes by reference: passing vector types by value changes the ABI with AVX.)
void Broadcast(double v, Lanes* out) { *out = Lanes{v, v, v, v}; }
void LoadLanes(const double* p, Lanes* out) { std::memcpy(out, p, sizeof *out); }
double SumOfLanes(const Lanes& v) { return (v[0] + v[1]) + (v[2] + v[3]); }

// The count, sums and second moments of the inliers of the plane n . p + d = 0, relative to
// `shift`: outliers are masked to exact zeros, four points at a time without a branch.
struct InlierMoments {
    Eigen::Index count = 0;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
};
__attribute__((target_clones("avx2", "default"))) InlierMoments MomentsOfInliers(
    const CandidateArrays& pts, const Eigen::Vector3d& n, double d, double band,
    const Eigen::Vector3d& shift) {
    Lanes nx, ny, nz, offset, limit, cx, cy, cz;
    Broadcast(n.x(), &nx);
    Broadcast(n.y(), &ny);
    Broadcast(n.z(), &nz);
    Broadcast(d, &offset);
    Broadcast(band, &limit);
    Broadcast(shift.x(), &cx);
    Broadcast(shift.y(), &cy);
    Broadcast(shift.z(), &cz);
    const std::int64_t magnitude = std::numeric_limits<std::int64_t>::max();  // all but the sign
    const LaneMask abs_mask = {magnitude, magnitude, magnitude, magnitude};
    Lanes sx{}, sy{}, sz{}, xx{}, xy{}, xz{}, yy{}, yz{}, zz{};
    LaneMask count{};
    for (size_t i = 0; i < pts.Padded(); i += kLanes) {
        Lanes x, y, z;
        LoadLanes(&pts.x[i], &x);
        LoadLanes(&pts.y[i], &y);
        LoadLanes(&pts.z[i], &z);
        const Lanes dist = nx * x + ny * y + nz * z + offset;
        const LaneMask inlier = (Lanes)((LaneMask)dist & abs_mask) <= limit;  // -1 or 0
        const Lanes qx = (Lanes)((LaneMask)(x - cx) & inlier);
        const Lanes qy = (Lanes)((LaneMask)(y - cy) & inlier);
        const Lanes qz = (Lanes)((LaneMask)(z - cz) & inlier);
        sx += qx;
        sy += qy;
        sz += qz;
        xx += qx * qx;
        xy += qx * qy;
        xz += qx * qz;
        yy += qy * qy;
        yz += qy * qz;
        zz += qz * qz;
        count -= inlier;
    }
    InlierMoments m;
    m.count = Eigen::Index((count[0] + count[1]) + (count[2] + count[3]));
    m.sum = {SumOfLanes(sx), SumOfLanes(sy), SumOfLanes(sz)};
    m.outer << SumOfLanes(xx), SumOfLanes(xy), SumOfLanes(xz), SumOfLanes(xy), SumOfLanes(yy),
        SumOfLanes(yz), SumOfLanes(xz), SumOfLanes(yz), SumOfLanes(zz);
    return m;
}

// RANSAC score of a hypothesis: its inliers minus the points clearly below it. The ground is the
// lowest large surface, so a plane through car roofs, bonnets or a raised platform, which has the
// road beneath it, loses even where it collects more inliers than a sparse or curved road.
//
// Each remaining point adds at most 1, so once the score so far plus the points left cannot pass
// `to_beat`, the hypothesis cannot win and scoring stops (the bound is exact: the chosen plane is
// the one full scoring would choose). The returned value is then <= to_beat. Only the
// hypotheses that the single-precision screening (MayBeat) cannot rule out get here; its AVX2
// clone still saves ~7 % of a fit. AVX2 without FMA keeps every lane's arithmetic that of the
// scalar code, so the plane does not depend on the CPU.
__attribute__((target_clones("avx2", "default"))) int ScorePlane(const CandidateArrays& pts,
                                                                 const Eigen::Vector3d& n, double d,
                                                                 double band, double below_margin,
                                                                 int to_beat) {
    constexpr Eigen::Index kBlock = 256;
    const double* __restrict x = pts.x.data();
    const double* __restrict y = pts.y.data();
    const double* __restrict z = pts.z.data();
    const Eigen::Index m = pts.size();
    const double nx = n.x(), ny = n.y(), nz = n.z();
    int score = 0;
    for (Eigen::Index start = 0; start < m; start += kBlock) {
        const Eigen::Index end = std::min(m, start + kBlock);
        int block_score = 0;
        for (Eigen::Index i = start; i < end; ++i) {
            const double dist = nx * x[i] + ny * y[i] + nz * z[i] + d;
            // Branch-free: inliers and outliers alternate at random, a branch would mispredict.
            const int inlier = int(std::abs(dist) <= band);
            const int below = int(dist < -below_margin) & (1 - inlier);
            block_score += inlier - below;
        }
        score += block_score;
        const long long best_possible = (long long)score + (m - end);
        if (best_possible <= (long long)to_beat) return int(best_possible);
    }
    return score;
}

// The candidates (finite, within the BEV range, below max_height) of the points, in point
// order, compacted without a branch: the stores always happen, a candidate advances the count.
// Returns their number.
size_t SelectCandidates(const float* xyz, size_t stride, size_t n, double range2, double max_height,
                        CandidateArrays* out) {
    out->Reserve(n + 1);  // +1: the spare of the branch-free store
    double *out_x = out->x.data(), *out_y = out->y.data(), *out_z = out->z.data();
    size_t count = 0;
    for (size_t i = 0; i < n; ++i) {
        const double x = xyz[stride * i], y = xyz[stride * i + 1], z = xyz[stride * i + 2];
        out_x[count] = x;
        out_y[count] = y;
        out_z[count] = z;
        // The sum of three floats (exact in double, no overflow) is finite iff all three are.
        count += size_t(std::isfinite(x + y + z) & (x * x + y * y <= range2) & (z < max_height));
    }
    return count;
}

// The hypotheses' subset again in single precision, eight points to a register: a screening
// pass that decides most hypotheses at twice the speed of the exact one. Padded with NaN.
constexpr size_t kFloatLanes = 8;
using FloatLanes = float __attribute__((vector_size(kFloatLanes * sizeof(float))));
using FloatLaneMask = std::int32_t __attribute__((vector_size(kFloatLanes * sizeof(float))));
struct FloatSubset {
    std::vector<float> x, y, z;
    double largest = 0.0;  ///< max |x| + |y| + |z| over the points [m]
    void Assign(const CandidateArrays& subset) {
        const size_t n = size_t(subset.size());
        const size_t padded = (n + kFloatLanes - 1) / kFloatLanes * kFloatLanes;
        largest = 0.0;
        for (auto* a : {&x, &y, &z}) a->assign(padded, std::nanf(""));
        for (size_t i = 0; i < n; ++i) {  // exact: the candidates were floats
            x[i] = float(subset.x[i]);
            y[i] = float(subset.y[i]);
            z[i] = float(subset.z[i]);
            largest = std::max(
                largest, std::abs(subset.x[i]) + std::abs(subset.y[i]) + std::abs(subset.z[i]));
        }
    }
};

// The screening pass: whether the hypothesis can beat `to_beat` at all. Each point is scored
// at the most it could score exactly: an inlier (+1) when its single precision distance is
// within `error` of the band, ground below it (-1) only when surely below and surely outside
// the band, else 0. The sum bounds the exact score from above; when it is not above `to_beat`,
// the hypothesis loses, which is decided exactly without the double pass.
__attribute__((target_clones("avx2", "default"))) bool MayBeat(const FloatSubset& pts,
                                                               const Eigen::Vector3d& n, double d,
                                                               double band, double below_margin,
                                                               int to_beat) {
    constexpr size_t kBlock = 256;
    const float nx = float(n.x()), ny = float(n.y()), nz = float(n.z()), offset = float(d);
    // n . p + d in floats, |n_k| <= 1 and |d| <= largest (the plane passes through a subset
    // point): the inputs' rounding to float and 4 products and sums, each off by at most 2^-24 of
    // what it adds up, keep it within 10 * 2^-24 * largest of the double sum; the thresholds'
    // rounding adds 2^-24 of their size. Twice that, and 1 um for the double sum's own rounding.
    const double thresholds = band + (std::isfinite(below_margin) ? below_margin : 0.0);
    const float error = float(std::ldexp(20.0 * pts.largest + 2.0 * thresholds, -24) + 1e-6);
    const float edge = float(band) + error, below = float(-below_margin) - error;
    const size_t m = pts.x.size();
    long long bound = 0;
    for (size_t start = 0; start < m; start += kBlock) {
        const size_t end = std::min(m, start + kBlock);
        FloatLaneMask block{};
        for (size_t i = start; i < end; i += kFloatLanes) {
            FloatLanes x, y, z;
            std::memcpy(&x, &pts.x[i], sizeof x);
            std::memcpy(&y, &pts.y[i], sizeof y);
            std::memcpy(&z, &pts.z[i], sizeof z);
            const FloatLanes dist = nx * x + ny * y + nz * z + offset;
            const FloatLanes magnitude =
                (FloatLanes)((FloatLaneMask)dist & std::numeric_limits<std::int32_t>::max());
            const FloatLaneMask inlier = magnitude <= edge;               // -1 or 0
            const FloatLaneMask surely_below = (dist < below) & ~inlier;  // -1 or 0
            block += surely_below - inlier;  // masks are -1: + inlier - below
        }
        long long sum = 0;
        for (size_t k = 0; k < kFloatLanes; ++k) sum += block[k];
        bound += sum;
        // NaN padding scores 0 and counts among the points left: the bound stays an upper one.
        if (bound + (long long)(m - end) <= (long long)to_beat) return false;
    }
    return bound > (long long)to_beat;
}

// Least-squares plane (smallest principal axis) through the inliers of (n, d); false when there
// are fewer than 3 inliers or they are degenerate.
bool RefitPlane(const CandidateArrays& pts, double band, Eigen::Vector3d* n, double* d) {
    // Shift by a point of the plane so the covariance does not lose precision far from the origin.
    const Eigen::Vector3d shift = -(*d) * (*n);
    const InlierMoments moments = MomentsOfInliers(pts, *n, *d, band, shift);
    Eigen::Vector3d normal, mean;
    if (!detail::PlaneFromMoments(long(moments.count), moments.sum, moments.outer, false, &normal,
                                  &mean)) {
        return false;
    }
    *n = normal;
    *d = -normal.dot(mean + shift);
    return true;
}

}  // namespace

void CheckGroundConfig(const GroundConfig& config) {
    ValidatePlane(config);
    ValidateLocal(config.local);
}

GroundPlane FitGroundPlane(const PointsView& frame_points, const GroundConfig& config) {
    CheckGroundConfig(config);
    GroundPlane plane;
    if (config.method == GroundConfig::Method::kNone) return plane;

    // Candidates: finite, within the BEV fit range and below max_height, in point order.
    thread_local CandidateArrays candidates, subset;
    thread_local std::vector<int> order;
    const double range2 = config.fit_range * config.fit_range;
    const size_t num_candidates =
        SelectCandidates(frame_points.data(), size_t(frame_points.outerStride()),
                         size_t(frame_points.cols()), range2, config.max_height, &candidates);
    candidates.Resize(num_candidates);
    if (num_candidates < 3) return plane;

    // Seeded subset (partial Fisher-Yates) on which hypotheses are drawn and scored.
    std::mt19937_64 rng(config.seed);
    order.resize(num_candidates);
    for (size_t i = 0; i < num_candidates; ++i) order[i] = int(i);
    const size_t subset_size = std::min(num_candidates, size_t(config.sample_points));
    if (subset_size < num_candidates) {
        for (size_t i = 0; i < subset_size; ++i) {
            const size_t j = i + size_t(UniformBelow(rng, std::uint64_t(num_candidates - i)));
            std::swap(order[i], order[j]);
        }
    }
    subset.Reserve(subset_size);
    for (size_t i = 0; i < subset_size; ++i) {
        subset.x[i] = candidates.x[size_t(order[i])];
        subset.y[i] = candidates.y[size_t(order[i])];
        subset.z[i] = candidates.z[size_t(order[i])];
    }
    subset.Resize(subset_size);
    thread_local FloatSubset screening;
    screening.Assign(subset);
    auto subset_point = [&](size_t i) {
        return Eigen::Vector3d(subset.x[i], subset.y[i], subset.z[i]);
    };

    const double min_cos = std::cos(config.max_normal_angle_deg * std::numbers::pi / 180.0);
    const double band = config.inlier_distance;
    int best_score = std::numeric_limits<int>::min();
    Eigen::Vector3d best_n = Eigen::Vector3d::UnitZ();
    double best_d = 0.0;
    // Hypotheses outside the cone (walls, poles) do not count against `iterations`, so a scene
    // dominated by vertical surfaces still gets its share of ground hypotheses; draws are capped.
    const long long max_draws = 20LL * config.iterations;
    int accepted = 0;
    for (long long draw = 0; draw < max_draws && accepted < config.iterations; ++draw) {
        const auto m = std::uint64_t(subset_size);
        const auto i0 = size_t(UniformBelow(rng, m));
        const auto i1 = size_t(UniformBelow(rng, m));
        const auto i2 = size_t(UniformBelow(rng, m));
        if (i0 == i1 || i0 == i2 || i1 == i2) continue;
        const Eigen::Vector3d a = subset_point(i0);
        const Eigen::Vector3d u = subset_point(i1) - a, v = subset_point(i2) - a;
        Eigen::Vector3d n = u.cross(v);
        const double norm = n.norm();
        if (!(norm > 1e-9 * u.squaredNorm() + 1e-12)) continue;  // collinear sample
        n /= norm;
        if (n.z() < 0.0) n = -n;
        if (n.z() < min_cos) continue;
        ++accepted;
        const double d = -n.dot(a);
        if (!MayBeat(screening, n, d, band, config.below_margin, best_score)) continue;
        const int score = ScorePlane(subset, n, d, band, config.below_margin, best_score);
        if (score > best_score) {
            best_score = score;
            best_n = n;
            best_d = d;
        }
    }
    if (best_score == std::numeric_limits<int>::min()) return plane;

    // Refit on the inliers among all candidates; a refit leaving the angle cone is not taken.
    for (int r = 0; r < config.refine_iterations; ++r) {
        Eigen::Vector3d n = best_n;
        double d = best_d;
        if (!RefitPlane(candidates, band, &n, &d) || n.z() < min_cos) break;
        best_n = n;
        best_d = d;
    }
    plane.normal = best_n;
    plane.offset = best_d;
    plane.inliers = int(MomentsOfInliers(candidates, best_n, best_d, band, -best_d * best_n).count);
    plane.valid = plane.inliers >= std::max(3, config.min_inliers);
    return plane;
}

void RemoveGround(const PointsView& points, const std::vector<int>& indices,
                  const GroundPlane& plane, const GroundConfig& config, std::vector<int>* kept) {
    detail::CheckRemovalInput(points, indices, kept);
    if (config.method == GroundConfig::Method::kNone || !plane.valid) {
        if (kept != &indices) kept->assign(indices.begin(), indices.end());
        return;
    }
    const double nx = plane.normal.x(), ny = plane.normal.y(), nz = plane.normal.z();
    const double offset = plane.offset;
    detail::KeepAboveBand(
        points, indices, config.inlier_distance,
        [&](const auto& p) { return nx * p.x() + ny * p.y() + nz * p.z() + offset; }, kept);
}

}  // namespace frustum3d
