#pragma once
// Where the Python module lets boosted trees be fitted outside this process (frustum3d.distributed:
// XGBoost's Dask backend), through the library's SetGbdtFitHook (core/learners/gbdt.hpp): the fit
// of every "gbdt" learner goes to the hook while a guard is alive. Everything else of training
// (which rows and targets each learner gets, in which order, the folds, the checks) stays the
// library's.

#include "frustum3d/core/learners/gbdt.hpp"

namespace frustum3d::python {

using frustum3d::GbdtFitHook;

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
