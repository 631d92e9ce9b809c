#pragma once
// Epsilon support vector regression with an RBF kernel, trained by libsvm and kept as dense support
// vectors so that prediction needs no allocation and no libsvm structures.

#include <memory>
#include <vector>

#include "frustum3d/core/base/types.hpp"
#include "frustum3d/core/learners/svr_config.hpp"

namespace frustum3d {

/// scikit-learn's gamma = 'scale': 1 / (n_features * variance of all entries of X); 1 when X is
/// constant or empty.
double ScaleGamma(const Eigen::MatrixXd& X);

/// The RBF kernel matrix of one training set, computed once in libsvm's precomputed-kernel
/// layout, so that several SVRs on the same rows and gamma (the box targets) look their kernel
/// values up instead of each evaluating them. It takes (n + 2) x 16 bytes per row.
class RbfGram {
  public:
    /// Largest training set a Gram matrix is made for (n^2 memory: 268 MB at the limit).
    static constexpr Eigen::Index kMaxSamples = 4096;
    /// Null when X has more than kMaxSamples rows or no rows.
    static std::shared_ptr<const RbfGram> Of(const Eigen::MatrixXd& X, double gamma);
    ~RbfGram();
    double Gamma() const { return gamma_; }
    Eigen::Index Samples() const { return samples_; }
    struct Rows;  // libsvm's node rows (svr.cpp)
    const Rows& rows() const { return *rows_; }

  private:
    RbfGram() = default;
    double gamma_ = 1.0;
    Eigen::Index samples_ = 0;
    std::unique_ptr<Rows> rows_;
};

/// A trained RBF epsilon-SVR: f(x) = sum_i coef_i exp(-gamma |sv_i - x|^2) - rho.
class Svr {
  public:
    Svr() = default;
    /// Trains on rows of X (samples x features) and targets y. Throws std::invalid_argument for
    /// mismatched sizes, no samples or non-finite input.
    /// With a `gram` of these rows and the config's gamma (resolved), libsvm reads the kernel
    /// from it (the same model up to the kernel's rounding); otherwise it evaluates the RBF.
    static Svr Fit(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const SvrConfig& config,
                   const RbfGram* gram = nullptr);
    /// Rebuilds a trained model from its parameters (for model files).
    static Svr FromParameters(Eigen::MatrixXd support_vectors, Eigen::VectorXd coefficients,
                              double rho, double gamma);

    /// Prediction for one feature vector (no allocation).
    double Predict(const Eigen::Ref<const Eigen::VectorXd>& x) const;

    const Eigen::MatrixXd& SupportVectors() const { return support_vectors_; }  ///< features x n_sv
    const Eigen::VectorXd& Coefficients() const { return coefficients_; }
    double Rho() const { return rho_; }
    double Gamma() const { return gamma_; }
    int NumFeatures() const { return int(support_vectors_.rows()); }

  private:
    Eigen::MatrixXd support_vectors_;  // one support vector per column (contiguous)
    Eigen::VectorXd coefficients_;
    double rho_ = 0.0;
    double gamma_ = 1.0;
};

/// Several RBF SVRs with one gamma over the same features (the box targets), evaluated together:
/// the kernel values over the union of their support vectors come from one matrix-vector product,
/// and each target is then one dot product. The box regressor's targets draw their support
/// vectors from the same training rows: on PandaSet, 21 156 of them are 3264 distinct rows.
class SharedRbfKernel {
  public:
    SharedRbfKernel() = default;
    /// Null when the models are empty, differ in gamma or feature count.
    static std::unique_ptr<SharedRbfKernel> Of(const std::vector<const Svr*>& models);

    /// Writes one prediction per model into `out` (size NumModels()); `kernel` is the caller's
    /// scratch (resized to NumSupportVectors() the first time).
    void Predict(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::VectorXd* kernel,
                 Eigen::Ref<Eigen::VectorXd> out) const;

    int NumModels() const { return int(rho_.size()); }
    int NumSupportVectors() const { return int(support_vectors_.cols()); }

  private:
    Eigen::MatrixXd support_vectors_;  // features x union, one per column
    Eigen::VectorXd squared_norms_;    // |sv|^2 per column
    Eigen::MatrixXd coefficients_;     // union x models (0 where a model lacks the vector)
    Eigen::VectorXd rho_;
    double gamma_ = 1.0;
};

struct SvrGridSearchResult {
    SvrConfig best;              ///< the combination with the lowest mean CV squared error
    double best_mse = 0.0;       ///< its cross-validated mean squared error
    std::vector<double> cv_mse;  ///< per combination, in C-major, then epsilon, then gamma order
};

/// Chooses C, epsilon and gamma by k-fold CV; `base` gives the other settings. `threads` workers
/// evaluate combinations in parallel (0 = all cores).
SvrGridSearchResult GridSearchSvr(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                                  const SvrConfig& base, const SvrGridSearchConfig& grid,
                                  int threads = 0);

}  // namespace frustum3d
