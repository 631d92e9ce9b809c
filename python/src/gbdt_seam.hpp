#pragma once
// Where the Python module lets boosted trees be fitted outside this process (frustum3d.distributed:
// XGBoost's Dask backend). The library's "gbdt" learner (src/core/gbdt_learner.cpp) is replaced in
// this module only, at link time, by gbdt_seam.cpp's: the same learner, whose fit goes to the hook
// while one is installed and to GbdtForest::Fit otherwise. Everything else of training (which rows
// and targets each learner gets, in which order, the folds, the checks) stays the library's.

#include <functional>

#include "frustum3d/core/gbdt.hpp"

namespace frustum3d::python {

/// Fits one forest as GbdtForest::Fit(X, y, config, threads) would. Called from the detector's
/// training threads, possibly several at once.
using GbdtFitHook = std::function<GbdtForest(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                                             const GbdtConfig& config, int threads)>;

/// Sends every "gbdt" fit of this process to `hook` until the guard is destroyed (one guard at a
/// time: a second throws std::logic_error).
class GbdtFitHookGuard {
  public:
    explicit GbdtFitHookGuard(GbdtFitHook hook);
    ~GbdtFitHookGuard();
    GbdtFitHookGuard(const GbdtFitHookGuard&) = delete;
    GbdtFitHookGuard& operator=(const GbdtFitHookGuard&) = delete;
};

}  // namespace frustum3d::python
