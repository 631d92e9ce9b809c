#include "frustum3d/core/learners/scaler.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace frustum3d {
namespace {

void CheckTraining(const Eigen::MatrixXd& X, const char* what) {
    if (X.rows() == 0 || X.cols() == 0) {
        throw std::invalid_argument(std::string(what) + ": empty training matrix");
    }
    if (!X.allFinite()) {
        throw std::invalid_argument(std::string(what) + ": non-finite training value");
    }
}

void CheckColumns(Eigen::Index got, Eigen::Index expected, const char* what) {
    if (expected == 0) throw std::invalid_argument(std::string(what) + ": not fitted");
    if (got != expected) {
        throw std::invalid_argument(std::string(what) + ": " + std::to_string(got) +
                                    " features, fitted on " + std::to_string(expected));
    }
}

}  // namespace

// --- MinMaxScaler ---------------------------------------------------------------------------

MinMaxScaler MinMaxScaler::FromParameters(Eigen::VectorXd data_min, Eigen::VectorXd data_max) {
    if (data_min.size() == 0 || data_min.size() != data_max.size() || !data_min.allFinite() ||
        !data_max.allFinite() || (data_max.array() < data_min.array()).any()) {
        throw std::invalid_argument("MinMaxScaler: inconsistent parameters");
    }
    MinMaxScaler scaler;
    scaler.SetParameters(std::move(data_min), std::move(data_max));
    return scaler;
}

void MinMaxScaler::SetParameters(Eigen::VectorXd data_min, Eigen::VectorXd data_max) {
    data_min_ = std::move(data_min);
    data_max_ = std::move(data_max);
    const Eigen::ArrayXd range = data_max_ - data_min_;
    scale_ = (range > 0.0).select(range.inverse(), 1.0).matrix();
}

void MinMaxScaler::Fit(const Eigen::MatrixXd& X) {
    CheckTraining(X, "MinMaxScaler");
    SetParameters(X.colwise().minCoeff().transpose(), X.colwise().maxCoeff().transpose());
}

Eigen::MatrixXd MinMaxScaler::Transform(const Eigen::MatrixXd& X) const {
    CheckColumns(X.cols(), features(), "MinMaxScaler");
    return ((X.rowwise() - data_min_.transpose()).array().rowwise() * scale_.transpose().array())
        .matrix();
}

void MinMaxScaler::Transform(const SampleIn& x, SampleOut out) const {
    CheckColumns(x.size(), features(), "MinMaxScaler");
    CheckColumns(out.size(), features(), "MinMaxScaler output");
    out = ((x - data_min_).array() * scale_.array()).matrix();
}

// --- StandardScaler -------------------------------------------------------------------------

StandardScaler StandardScaler::FromParameters(Eigen::VectorXd mean, Eigen::VectorXd scale) {
    if (mean.size() == 0 || mean.size() != scale.size() || !mean.allFinite() ||
        !scale.allFinite() || (scale.array() <= 0.0).any()) {
        throw std::invalid_argument("StandardScaler: inconsistent parameters");
    }
    StandardScaler scaler;
    scaler.mean_ = std::move(mean);
    scaler.scale_ = std::move(scale);
    return scaler;
}

void StandardScaler::Fit(const Eigen::MatrixXd& X) {
    CheckTraining(X, "StandardScaler");
    const double n = double(X.rows());
    mean_ = X.colwise().mean().transpose();
    scale_.resize(X.cols());
    constexpr double kEps = std::numeric_limits<double>::epsilon();
    for (Eigen::Index j = 0; j < X.cols(); ++j) {
        const auto column = X.col(j).array();
        const double variance = (column - mean_[j]).square().mean();  // ddof = 0
        // Constant: exactly equal values, or a variance no larger than the rounding error of the
        // mean itself (which would otherwise blow noise up to unit scale).
        const double rounding = n * kEps * variance + std::pow(n * mean_[j] * kEps, 2);
        if (column.maxCoeff() == column.minCoeff() || variance <= rounding) {
            if (column.maxCoeff() == column.minCoeff()) mean_[j] = X(0, j);
            scale_[j] = 1.0;
        } else {
            scale_[j] = std::sqrt(variance);
        }
    }
}

Eigen::MatrixXd StandardScaler::Transform(const Eigen::MatrixXd& X) const {
    CheckColumns(X.cols(), features(), "StandardScaler");
    return ((X.rowwise() - mean_.transpose()).array().rowwise() / scale_.transpose().array())
        .matrix();
}

void StandardScaler::Transform(const SampleIn& x, SampleOut out) const {
    CheckColumns(x.size(), features(), "StandardScaler");
    CheckColumns(out.size(), features(), "StandardScaler output");
    out = ((x - mean_).array() / scale_.array()).matrix();
}

}  // namespace frustum3d
