#pragma once
// core-internal: what the frame's ground plane and the local ground share: the least-squares
// plane of points from their moments, and the removal's index check and compaction.

#include <Eigen/Eigenvalues>
#include <stdexcept>
#include <string>
#include <vector>

#include "frustum3d/core/base/types.hpp"

namespace frustum3d::detail {

/// The plane through the mean of `count` points whose normal is the covariance's smallest
/// principal axis, pointing up (z >= 0). The moments are relative to any shift; `mean` is in
/// the same coordinates. `closed_form` solves the 3 x 3 eigenproblem directly (faster, to a few
/// ulps of the iterative solver). False for fewer than 3 points or a degenerate covariance.
inline bool PlaneFromMoments(long count, const Eigen::Vector3d& sum, const Eigen::Matrix3d& outer,
                             bool closed_form, Eigen::Vector3d* normal, Eigen::Vector3d* mean) {
    if (count < 3) return false;
    const Eigen::Vector3d m = sum / double(count);
    const Eigen::Matrix3d cov = outer / double(count) - m * m.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
    if (closed_form) {
        solver.computeDirect(cov);
    } else {
        solver.compute(cov);
    }
    if (solver.info() != Eigen::Success) return false;
    Eigen::Vector3d v = solver.eigenvectors().col(0);  // smallest eigenvalue first
    if (!v.allFinite() || v.norm() < 0.5) return false;
    v.normalize();
    if (v.z() < 0.0) v = -v;
    *normal = v;
    *mean = m;
    return true;
}

/// Throws std::invalid_argument for a null `kept` or an index out of range of `points`.
inline void CheckRemovalInput(const PointsView& points, const std::vector<int>& indices,
                              const std::vector<int>* kept) {
    if (kept == nullptr) throw std::invalid_argument("RemoveGround: kept is null");
    const Eigen::Index cols = points.cols();
    for (const int index : indices) {
        if (index < 0 || index >= cols) {
            throw std::invalid_argument("RemoveGround: index " + std::to_string(index) +
                                        " out of range for " + std::to_string(cols) + " points");
        }
    }
}

/// Keeps the indices whose point's height_of(point) is above `band` (NaN is dropped). In-place
/// compaction works for kept == &indices as well: the write position never passes the read one.
template <typename HeightOf>
void KeepAboveBand(const PointsView& points, const std::vector<int>& indices, double band,
                   HeightOf height_of, std::vector<int>* kept) {
    const std::size_t n = indices.size();
    if (kept != &indices) kept->resize(n);
    int* out = kept->data();
    std::size_t written = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const int index = indices[i];
        out[written] = index;
        written += height_of(points.col(index)) > band ? 1 : 0;  // NaN compares false: dropped
    }
    kept->resize(written);
}

}  // namespace frustum3d::detail
