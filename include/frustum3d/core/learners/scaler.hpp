#pragma once
// Column scalers fitted on the training split only and applied unchanged at test time, with the
// semantics of scikit-learn's MinMaxScaler and StandardScaler. Matrices hold one sample per row.
//
// Single-sample transforms take and write one sample through SampleIn / SampleOut, which bind
// without a copy to a VectorXd, a RowVectorXd, a segment of either, or a row or column of a
// MatrixXd; they do not allocate. Fit and the matrix transforms throw std::invalid_argument for
// an empty or non-finite training matrix or a column count that does not match the fit.

#include "frustum3d/core/base/types.hpp"

namespace frustum3d {

/// One sample as input: any vector-shaped block of doubles, contiguous or strided.
using SampleIn = Eigen::Ref<const Eigen::VectorXd, 0, Eigen::InnerStride<>>;
/// One sample as output.
using SampleOut = Eigen::Ref<Eigen::VectorXd, 0, Eigen::InnerStride<>>;

/// Maps each column to [0, 1] by its training min and max: (x - min) / (max - min). A constant
/// training column gets scale 1, so its training value maps to 0 (scikit-learn's behaviour).
/// Test values outside the training range map outside [0, 1] (no clipping, as scikit-learn's
/// default).
class MinMaxScaler {
  public:
    MinMaxScaler() = default;

    /// A fitted scaler from its serialized parameters (data_min <= data_max, same size, finite).
    static MinMaxScaler FromParameters(Eigen::VectorXd data_min, Eigen::VectorXd data_max);

    void Fit(const Eigen::MatrixXd& X);
    Eigen::MatrixXd Transform(const Eigen::MatrixXd& X) const;
    void Transform(const SampleIn& x, SampleOut out) const;

    bool fitted() const { return data_min_.size() > 0; }
    Eigen::Index features() const { return data_min_.size(); }
    const Eigen::VectorXd& data_min() const { return data_min_; }  ///< training column minima
    const Eigen::VectorXd& data_max() const { return data_max_; }  ///< training column maxima
    const Eigen::VectorXd& scale() const { return scale_; }        ///< 1 / range, 1 if constant

  private:
    void SetParameters(Eigen::VectorXd data_min, Eigen::VectorXd data_max);

    Eigen::VectorXd data_min_;
    Eigen::VectorXd data_max_;
    Eigen::VectorXd scale_;
};

/// Zero mean and unit variance per column: (x - mean) / std with the population std (ddof = 0)
/// as scikit-learn. A constant training column gets scale 1, so it maps to 0: max == min, or (as
/// scikit-learn) a variance no larger than the rounding error of computing the mean.
class StandardScaler {
  public:
    StandardScaler() = default;

    /// A fitted scaler from its serialized parameters (scale > 0, same size, finite).
    static StandardScaler FromParameters(Eigen::VectorXd mean, Eigen::VectorXd scale);

    void Fit(const Eigen::MatrixXd& X);
    Eigen::MatrixXd Transform(const Eigen::MatrixXd& X) const;
    void Transform(const SampleIn& x, SampleOut out) const;

    bool fitted() const { return mean_.size() > 0; }
    Eigen::Index features() const { return mean_.size(); }
    const Eigen::VectorXd& mean() const { return mean_; }    ///< training column means
    const Eigen::VectorXd& scale() const { return scale_; }  ///< population std, 1 if constant

  private:
    Eigen::VectorXd mean_;
    Eigen::VectorXd scale_;
};

}  // namespace frustum3d
