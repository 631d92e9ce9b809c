#pragma once
// Principal component analysis fitted on the training split only (scikit-learn's PCA semantics):
// the data are centred by the training mean, the components are the eigenvectors of the
// covariance (denominator n - 1, as scikit-learn's explained_variance_) in descending order of
// variance, and Transform(x) = (x - mean) * components^T.
//
// Sign convention (deterministic): the entry of largest magnitude of each component is positive
// (the first such entry on a tie).
//
// k (the requested number of components) larger than the data supports: the output always has k
// values, so downstream sizes do not depend on the training set. Components beyond the numerical
// rank of the centred training data (eigenvalue <= 1e-12 times the largest, or beyond the n - 1
// a centred sample of n rows can span, or beyond the number of features) are zero rows with zero
// explained variance, so they transform every sample to 0. rank() tells how many are real.
// k < 1, an empty or non-finite training matrix, or a column count that does not match the fit
// throw std::invalid_argument.

#include "frustum3d/core/learners/scaler.hpp"

namespace frustum3d {

class Pca {
  public:
    Pca() = default;

    /// A fitted PCA from its serialized parameters: mean (d), components (k x d, one per row),
    /// explained_variance (k). Throws std::invalid_argument on inconsistent sizes.
    static Pca FromParameters(Eigen::VectorXd mean, Eigen::MatrixXd components,
                              Eigen::VectorXd explained_variance);

    /// Fits k components on X (rows = samples).
    void Fit(const Eigen::MatrixXd& X, int k);

    Eigen::MatrixXd Transform(const Eigen::MatrixXd& X) const;
    /// One sample: `out` (k values) = components * (x - mean). Does not allocate.
    void Transform(const SampleIn& x, SampleOut out) const;
    /// Back to the input space: Z * components + mean (exact with all components).
    Eigen::MatrixXd InverseTransform(const Eigen::MatrixXd& Z) const;

    bool fitted() const { return components_.rows() > 0; }
    int components_count() const { return int(components_.rows()); }  ///< k
    Eigen::Index features() const { return mean_.size(); }            ///< d
    int rank() const;  ///< number of components with non-zero explained variance

    const Eigen::VectorXd& mean() const { return mean_; }
    const Eigen::MatrixXd& components() const { return components_; }  ///< k x d, rows
    const Eigen::VectorXd& explained_variance() const { return explained_variance_; }

  private:
    Eigen::VectorXd mean_;
    Eigen::MatrixXd components_;
    Eigen::VectorXd explained_variance_;
};

}  // namespace frustum3d
