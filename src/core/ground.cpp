#include "frustum3d/core/ground.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

namespace frustum3d {
namespace {

// Uniform integer in [0, n) from the raw engine output. std::uniform_int_distribution is not
// specified across standard libraries; this is (Lemire's multiply-shift with rejection).
std::uint64_t UniformBelow(std::mt19937_64& rng, std::uint64_t n) {
    unsigned __int128 product = static_cast<unsigned __int128>(rng()) * n;
    auto low = static_cast<std::uint64_t>(product);
    if (low < n) {
        const std::uint64_t threshold = (0 - n) % n;
        while (low < threshold) {
            product = static_cast<unsigned __int128>(rng()) * n;
            low = static_cast<std::uint64_t>(product);
        }
    }
    return static_cast<std::uint64_t>(product >> 64);
}

void Validate(const GroundConfig& c) {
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

// The candidates as structure of arrays (x, y, z apart) so that the scoring loops vectorize; in
// double precision, as the plane arithmetic always was. Reused by every fit on this thread.
struct CandidateArrays {
    std::vector<double> x, y, z;
    Eigen::Index size() const { return Eigen::Index(x.size()); }
    void resize(size_t n) {
        x.resize(n);
        y.resize(n);
        z.resize(n);
    }
};

// Inliers among the candidates of the plane n . p + d = 0.
int CountInliers(const CandidateArrays& pts, const Eigen::Vector3d& n, double d, double band) {
    const double *x = pts.x.data(), *y = pts.y.data(), *z = pts.z.data();
    const Eigen::Index m = pts.size();
    const double nx = n.x(), ny = n.y(), nz = n.z();
    int count = 0;
    for (Eigen::Index i = 0; i < m; ++i) {
        const double dist = nx * x[i] + ny * y[i] + nz * z[i] + d;
        count += std::abs(dist) <= band ? 1 : 0;
    }
    return count;
}

// RANSAC score of a hypothesis: its inliers minus the points clearly below it. The ground is the
// lowest large surface, so a plane through car roofs, bonnets or a raised platform, which has the
// road beneath it, loses even where it collects more inliers than a sparse or curved road.
//
// Each remaining point adds at most 1, so once the score so far plus the points left cannot pass
// `to_beat`, the hypothesis cannot win and scoring stops (the bound is exact: the chosen plane is
// the one full scoring would choose). The returned value is then <= to_beat.
//
// This loop is most of the fit's time: an AVX2 clone (chosen at load time where the CPU has it)
// scores four points at once. AVX2 without FMA keeps every lane's arithmetic that of the scalar
// code, so the plane does not depend on the CPU.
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

// Least-squares plane (smallest principal axis) through the inliers of (n, d); false when there
// are fewer than 3 inliers or they are degenerate.
bool RefitPlane(const CandidateArrays& pts, double band, Eigen::Vector3d* n, double* d) {
    // Shift by a point of the plane so the covariance does not lose precision far from the origin.
    const Eigen::Vector3d shift = -(*d) * (*n);
    const double nx = n->x(), ny = n->y(), nz = n->z(), offset = *d;
    const double cx = shift.x(), cy = shift.y(), cz = shift.z();
    const double *x = pts.x.data(), *y = pts.y.data(), *z = pts.z.data();
    // Branch-free sums (inliers and outliers alternate at random): an outlier adds exact zeros,
    // so the sums are those of the inliers alone, in the same order.
    double sx = 0, sy = 0, sz = 0, xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
    Eigen::Index count = 0;
    for (Eigen::Index i = 0; i < pts.size(); ++i) {
        const double dist = nx * x[i] + (ny * y[i] + nz * z[i]) + offset;  // Eigen's dot order
        const bool inlier = std::abs(dist) <= band;
        const double w = inlier ? 1.0 : 0.0;
        const double qx = (x[i] - cx) * w, qy = (y[i] - cy) * w, qz = (z[i] - cz) * w;
        sx += qx;
        sy += qy;
        sz += qz;
        xx += qx * qx;
        xy += qx * qy;
        xz += qx * qz;
        yy += qy * qy;
        yz += qy * qz;
        zz += qz * qz;
        count += inlier;
    }
    if (count < 3) return false;
    const Eigen::Vector3d sum(sx, sy, sz);
    Eigen::Matrix3d outer;
    outer << xx, xy, xz, xy, yy, yz, xz, yz, zz;
    const Eigen::Vector3d mean = sum / double(count);
    const Eigen::Matrix3d cov = outer / double(count) - mean * mean.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(cov);
    if (solver.info() != Eigen::Success) return false;
    Eigen::Vector3d normal = solver.eigenvectors().col(0);  // smallest eigenvalue first
    if (!normal.allFinite() || normal.norm() < 0.5) return false;
    normal.normalize();
    if (normal.z() < 0.0) normal = -normal;
    *n = normal;
    *d = -normal.dot(mean + shift);
    return true;
}

}  // namespace

GroundPlane FitGroundPlane(const PointsView& frame_points, const GroundConfig& config) {
    Validate(config);
    GroundPlane plane;
    if (config.method == GroundConfig::Method::kNone) return plane;

    // Candidates: finite, within the BEV fit range and below max_height, in point order.
    thread_local CandidateArrays candidates, subset;
    thread_local std::vector<int> order;
    const double range2 = config.fit_range * config.fit_range;
    candidates.resize(size_t(frame_points.cols()) + 1);  // +1: the branch-free store's spare
    size_t num_candidates = 0;
    for (Eigen::Index i = 0; i < frame_points.cols(); ++i) {
        const auto p = frame_points.col(i);
        const double x = p.x(), y = p.y(), z = p.z();
        // Compacted without a branch: the stores always happen, a candidate advances the count.
        // The sum of three floats (exact in double, no overflow) is finite iff all three are.
        candidates.x[num_candidates] = x;
        candidates.y[num_candidates] = y;
        candidates.z[num_candidates] = z;
        num_candidates +=
            size_t(std::isfinite(x + y + z) & (x * x + y * y <= range2) & (z < config.max_height));
    }
    candidates.resize(num_candidates);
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
    subset.resize(subset_size);
    for (size_t i = 0; i < subset_size; ++i) {
        subset.x[i] = candidates.x[size_t(order[i])];
        subset.y[i] = candidates.y[size_t(order[i])];
        subset.z[i] = candidates.z[size_t(order[i])];
    }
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
    plane.inliers = CountInliers(candidates, best_n, best_d, band);
    plane.valid = plane.inliers >= std::max(3, config.min_inliers);
    return plane;
}

void RemoveGround(const PointsView& points, const std::vector<int>& indices,
                  const GroundPlane& plane, const GroundConfig& config, std::vector<int>* kept) {
    if (kept == nullptr) throw std::invalid_argument("RemoveGround: kept is null");
    const Eigen::Index cols = points.cols();
    for (const int index : indices) {
        if (index < 0 || index >= cols) {
            throw std::invalid_argument("RemoveGround: index " + std::to_string(index) +
                                        " out of range for " + std::to_string(cols) + " points");
        }
    }
    if (config.method == GroundConfig::Method::kNone || !plane.valid) {
        if (kept != &indices) kept->assign(indices.begin(), indices.end());
        return;
    }
    const double nx = plane.normal.x(), ny = plane.normal.y(), nz = plane.normal.z();
    const double offset = plane.offset, band = config.inlier_distance;
    // In-place compaction works for kept == &indices as well: the write position never passes
    // the read position.
    const std::size_t n = indices.size();
    if (kept != &indices) kept->resize(n);
    int* out = kept->data();
    std::size_t written = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const int index = indices[i];
        const auto p = points.col(index);
        const double height = nx * p.x() + ny * p.y() + nz * p.z() + offset;
        out[written] = index;
        written += height > band ? 1 : 0;  // NaN compares false: dropped
    }
    kept->resize(written);
}

}  // namespace frustum3d
