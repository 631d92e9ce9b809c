#include "frustum3d/core/features/statistics_features.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "frustum3d/core/base/median.hpp"

namespace frustum3d {
namespace {}  // namespace

void ComputeStatistics(const Points& cluster, StatisticsWorkspace* workspace,
                       Eigen::Ref<Eigen::VectorXd> out) {
    if (workspace == nullptr) throw std::invalid_argument("statistics: null workspace");
    if (out.size() != kStatisticsSize) {
        throw std::invalid_argument("statistics: output has " + std::to_string(out.size()) +
                                    " values, expected 22");
    }
    out.setZero();
    const Eigen::Index n = cluster.cols();
    if (n == 0) return;
    if (!cluster.allFinite()) {
        throw std::invalid_argument("statistics: non-finite point coordinates");
    }

    const Eigen::Vector3d mean = cluster.cast<double>().rowwise().sum() / double(n);
    const Eigen::Vector3d lo = cluster.rowwise().minCoeff().cast<double>();
    const Eigen::Vector3d hi = cluster.rowwise().maxCoeff().cast<double>();
    const Eigen::Vector3d mid = 0.5 * (lo + hi);
    const Eigen::Vector3d extent = hi - lo;

    std::vector<float>& values = workspace->values;
    values.resize(size_t(n));
    Eigen::Vector3d median;
    for (int axis = 0; axis < 3; ++axis) {
        for (Eigen::Index i = 0; i < n; ++i) values[size_t(i)] = cluster(axis, i);
        median[axis] = MedianInPlace(values);
    }

    // Two-pass covariance about the mean: exact zero for identical points, and no cancellation
    // for clusters far from the sensor.
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
    for (Eigen::Index i = 0; i < n; ++i) {
        const Eigen::Vector3d d = cluster.col(i).cast<double>() - mean;
        covariance.noalias() += d * d.transpose();
    }
    covariance /= double(n);
    Eigen::Vector3d axis = Eigen::Vector3d::Zero();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
    if (solver.info() == Eigen::Success && solver.eigenvalues()[2] > kStatisticsMinVariance) {
        axis = solver.eigenvectors().col(2).normalized();  // eigenvalues ascend
        const int lead = axis.x() != 0.0 ? 0 : (axis.y() != 0.0 ? 1 : 2);
        if (axis[lead] < 0.0) axis = -axis;
    }

    out.segment<3>(kStatMeanX) = mean;
    out.segment<3>(kStatMedianX) = median;
    out.segment<3>(kStatMidRangeX) = mid;
    out.segment<3>(kStatBoxCenterX) = mid;
    out.segment<3>(kStatExtentX) = extent;
    out[kStatVolume] = extent.prod();
    for (int k = 0; k < 3; ++k) {
        const double c = std::clamp(axis[k], -1.0, 1.0);
        out[kStatAxisAngleX + k] = std::acos(c);
        out[kStatNegAxisAngleX + k] = std::acos(-c);
    }
}

Eigen::VectorXd ComputeStatistics(const Points& cluster) {
    StatisticsWorkspace workspace;
    Eigen::VectorXd out(kStatisticsSize);
    ComputeStatistics(cluster, &workspace, out);
    return out;
}

}  // namespace frustum3d
