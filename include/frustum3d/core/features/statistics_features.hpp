#pragma once
// The 22 statistics of a cluster used by the paper next to ESF, in this exact order:
//   mean x, y, z (3); median x, y, z (3); mid-range x, y, z (3) = (min + max) / 2;
//   axis-aligned box centre x, y, z (3); extent x, y, z (3) = max - min; volume (1) = the product
//   of the extents; angles [rad] between the first principal axis and the x, y, z axes (3); the
//   angles between its negative and the x, y, z axes (3) = pi minus the previous three.
// The box centre equals the mid-range; the paper lists both, and both are kept so that feature
// indices match it (the standard scaler and the SVR are unaffected by the duplicate).
//
// The first principal axis is the unit eigenvector of the covariance with the largest eigenvalue,
// signed so that its x component is >= 0 (then y, then z when those are zero): in the LiDAR frame
// this is the heading modulo pi mapped to (-pi/2, pi/2]. Its sign is otherwise arbitrary, which
// is why the paper adds the angles of the negative axis.
//
// Degenerate input, always finite: no points gives all zeros; when the covariance's largest
// eigenvalue is <= kStatisticsMinVariance (one point, identical points) the axis is undefined and
// taken as the zero vector, so all six angles are acos(0) = pi/2. Collinear and coplanar clouds
// have a well-defined largest eigenvector; when the two largest eigenvalues are equal (a circle,
// a sphere) the axis is an arbitrary but deterministic one of them. Median of an even count: the
// mean of the two middle values (as numpy). Non-finite coordinates throw std::invalid_argument.

#include <vector>

#include "frustum3d/core/base/types.hpp"

namespace frustum3d {

/// Index of each statistic in the 22-vector.
enum StatisticIndex : int {
    kStatMeanX = 0,
    kStatMeanY,
    kStatMeanZ,
    kStatMedianX,
    kStatMedianY,
    kStatMedianZ,
    kStatMidRangeX,
    kStatMidRangeY,
    kStatMidRangeZ,
    kStatBoxCenterX,
    kStatBoxCenterY,
    kStatBoxCenterZ,
    kStatExtentX,
    kStatExtentY,
    kStatExtentZ,
    kStatVolume,
    kStatAxisAngleX,
    kStatAxisAngleY,
    kStatAxisAngleZ,
    kStatNegAxisAngleX,
    kStatNegAxisAngleY,
    kStatNegAxisAngleZ,
};

inline constexpr int kStatisticsSize = 22;
/// Largest covariance eigenvalue [m^2] below which the principal axis counts as undefined.
inline constexpr double kStatisticsMinVariance = 1e-12;

/// Buffer reused across calls (the median's partial sort) so that ComputeStatistics does not
/// allocate once it has grown to the largest cloud seen. One workspace per thread.
struct StatisticsWorkspace {
    std::vector<float> values;
};

/// The 22 statistics of a cluster into `out` (22 values), computed in double precision.
void ComputeStatistics(const Points& cluster, StatisticsWorkspace* workspace,
                       Eigen::Ref<Eigen::VectorXd> out);

/// Convenience overload that allocates its workspace and result.
Eigen::VectorXd ComputeStatistics(const Points& cluster);

}  // namespace frustum3d
