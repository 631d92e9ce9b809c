#include "frustum3d/core/learners/pca.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

namespace frustum3d {
namespace {

constexpr double kRelativeRankTolerance = 1e-12;

void CheckColumns(Eigen::Index got, Eigen::Index expected, const char* what) {
    if (expected == 0) throw std::invalid_argument(std::string(what) + ": not fitted");
    if (got != expected) {
        throw std::invalid_argument(std::string(what) + ": " + std::to_string(got) +
                                    " values, expected " + std::to_string(expected));
    }
}

}  // namespace

Pca Pca::FromParameters(Eigen::VectorXd mean, Eigen::MatrixXd components,
                        Eigen::VectorXd explained_variance) {
    if (components.rows() == 0 || mean.size() == 0 || components.cols() != mean.size() ||
        explained_variance.size() != components.rows() || !mean.allFinite() ||
        !components.allFinite() || !explained_variance.allFinite() ||
        (explained_variance.array() < 0.0).any()) {
        throw std::invalid_argument("Pca: inconsistent parameters");
    }
    Pca pca;
    pca.mean_ = std::move(mean);
    pca.components_ = std::move(components);
    pca.explained_variance_ = std::move(explained_variance);
    return pca;
}

void Pca::Fit(const Eigen::MatrixXd& X, int k) {
    if (k < 1) throw std::invalid_argument("Pca: k must be >= 1, got " + std::to_string(k));
    if (X.rows() == 0 || X.cols() == 0) throw std::invalid_argument("Pca: empty training matrix");
    if (!X.allFinite()) throw std::invalid_argument("Pca: non-finite training value");
    const Eigen::Index n = X.rows();
    const Eigen::Index d = X.cols();

    mean_ = X.colwise().mean().transpose();
    const Eigen::MatrixXd centred = X.rowwise() - mean_.transpose();
    // Only the lower triangle is formed (and read by the solver): half the cost of C^T C.
    Eigen::MatrixXd covariance = Eigen::MatrixXd::Zero(d, d);
    covariance.selfadjointView<Eigen::Lower>().rankUpdate(
        centred.transpose(), 1.0 / double(std::max<Eigen::Index>(1, n - 1)));
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(covariance);
    if (solver.info() != Eigen::Success) throw std::invalid_argument("Pca: eigen solver failed");

    components_ = Eigen::MatrixXd::Zero(k, d);
    explained_variance_ = Eigen::VectorXd::Zero(k);
    const Eigen::Index max_rank = std::min(d, n - 1);
    // Below this an eigenvalue is rounding noise: relative to the largest one, and absolute
    // for data whose centred values are all rounding error of the mean (identical rows).
    const double mean_noise =
        double(n) * std::numeric_limits<double>::epsilon() * mean_.cwiseAbs().maxCoeff();
    const double floor = std::max(kRelativeRankTolerance * solver.eigenvalues()[d - 1],
                                  mean_noise * mean_noise);  // eigenvalues ascend
    for (Eigen::Index i = 0; i < std::min<Eigen::Index>(k, max_rank); ++i) {
        const double value = solver.eigenvalues()[d - 1 - i];
        if (!(value > floor) || !(value > 0.0)) break;
        Eigen::VectorXd component = solver.eigenvectors().col(d - 1 - i);
        Eigen::Index lead = 0;
        component.cwiseAbs().maxCoeff(&lead);  // first index of the largest magnitude
        if (component[lead] < 0.0) component = -component;
        components_.row(i) = component.transpose();
        explained_variance_[i] = value;
    }
}

Eigen::MatrixXd Pca::Transform(const Eigen::MatrixXd& X) const {
    CheckColumns(X.cols(), features(), "Pca");
    return (X.rowwise() - mean_.transpose()) * components_.transpose();
}

void Pca::Transform(const SampleIn& x, SampleOut out) const {
    CheckColumns(x.size(), features(), "Pca");
    CheckColumns(out.size(), components_.rows(), "Pca output");
    // Column by column: contiguous reads of the components and no temporary for x - mean.
    out.setZero();
    for (Eigen::Index j = 0; j < components_.cols(); ++j) {
        out += components_.col(j) * (x[j] - mean_[j]);
    }
}

Eigen::MatrixXd Pca::InverseTransform(const Eigen::MatrixXd& Z) const {
    CheckColumns(Z.cols(), components_.rows(), "Pca inverse");
    return (Z * components_).rowwise() + mean_.transpose();
}

int Pca::rank() const { return int((explained_variance_.array() > 0.0).count()); }

}  // namespace frustum3d
