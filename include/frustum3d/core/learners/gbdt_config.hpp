#pragma once
// The boosted-trees learner's settings (gbdt.hpp fits it), apart from its implementation.

#include <cstdint>

namespace frustum3d {

struct GbdtConfig {
    int max_rounds = 400;               ///< boosting rounds at most (one tree each)
    double learning_rate = 0.1;         ///< shrinkage of each tree (XGBoost's eta)
    int max_depth = 6;                  ///< tree depth
    double min_child_weight = 2.0;      ///< least hessian sum (samples, for squared error) per leaf
    double subsample = 0.8;             ///< rows drawn per tree
    double colsample_bytree = 0.8;      ///< features drawn per tree
    double lambda = 1.0;                ///< L2 penalty on leaf values
    int max_bin = 256;                  ///< histogram bins per feature
    double validation_fraction = 0.15;  ///< rows held out to choose the round count
    int early_stopping_rounds = 20;     ///< stop after this many rounds without a better fold RMSE
    bool refit_on_all = false;  ///< refit on every row with the chosen round count (2x the time)
    uint64_t seed = 0;          ///< the fold shuffle and XGBoost's row/column sampling
};

}  // namespace frustum3d
