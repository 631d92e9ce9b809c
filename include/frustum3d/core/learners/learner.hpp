#pragma once
// Step 4's learners: one scalar target learned from feature rows. The box regressor holds one per
// target and knows them only through this interface; model files store a learner as its kind, its
// settings and its Parameters. Implementations register by name in learners.cpp: "svr" (libsvm's
// epsilon-SVR, the paper's), "gbdt" (XGBoost's boosted trees, gbdt.hpp) and "mean" (the training
// targets' mean: a baseline for tests).

#include <memory>
#include <string>
#include <vector>

#include "frustum3d/core/learners/gbdt_config.hpp"
#include "frustum3d/core/learners/parameters.hpp"
#include "frustum3d/core/learners/svr_config.hpp"

namespace frustum3d {

class Svr;

struct LearnerConfig {
    std::string kind = "svr";  ///< a name of LearnerKinds()
    SvrConfig svr;             ///< "svr": C, epsilon, gamma
    bool grid_search = false;  ///< "svr": choose C, epsilon, gamma by k-fold CV per target
    SvrGridSearchConfig grid;  ///< "svr": the grid and folds when grid_search is on
    GbdtConfig gbdt;           ///< "gbdt": rounds, depth, shrinkage, early stopping
    int threads = 1;           ///< worker threads inside one fit (0 = all cores)
};

/// What several fits on the same feature rows can share (the SVR's kernel matrix). Made by
/// Learner::PrepareSharedFit, read-only while the fits run (in parallel).
class SharedFit {
  public:
    virtual ~SharedFit() = default;
};

class Learner {
  public:
    virtual ~Learner() = default;
    /// The registered name ("svr", ...).
    virtual std::string Kind() const = 0;
    /// Fits on rows of `features` (samples x features) and one target value per row. Throws
    /// std::invalid_argument for mismatched sizes, no samples or non-finite input.
    virtual void Fit(const Eigen::MatrixXd& features, const Eigen::VectorXd& target) = 0;
    /// What fits of this learner's configuration on these rows share, or null (the default).
    virtual std::shared_ptr<const SharedFit> PrepareSharedFit(const Eigen::MatrixXd&) const {
        return nullptr;
    }
    /// Fit with what PrepareSharedFit gave for the same rows (null: plain Fit).
    virtual void Fit(const Eigen::MatrixXd& features, const Eigen::VectorXd& target,
                     const SharedFit*) {
        Fit(features, target);
    }
    /// The prediction for one feature vector; no allocation.
    virtual double Predict(const Eigen::Ref<const Eigen::VectorXd>& features) const = 0;
    /// Features the fitted learner expects.
    virtual int NumFeatures() const = 0;
    /// The hyper-parameters the fit used.
    virtual Settings UsedSettings() const = 0;
    /// The fitted state, for model files (LoadLearner rebuilds the learner from it).
    virtual Parameters Save() const = 0;
    /// The fitted RBF expansion when the learner is one ("svr"), else null: learners that share a
    /// kernel can then be evaluated together (SharedRbfKernel).
    virtual const Svr* RbfExpansion() const { return nullptr; }
};

/// The registered learner kinds.
std::vector<std::string> LearnerKinds();

/// An unfitted learner. Throws std::invalid_argument for an unknown kind (naming the known ones).
std::unique_ptr<Learner> MakeLearner(const LearnerConfig& config);

/// A fitted learner from what Save gave. Throws std::invalid_argument for an unknown kind or
/// missing or inconsistent parameters.
std::unique_ptr<Learner> LoadLearner(const std::string& kind, const Settings& settings,
                                     const Parameters& parameters);

}  // namespace frustum3d
