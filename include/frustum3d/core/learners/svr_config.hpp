#pragma once
// The SVR learner's settings (svr.hpp fits it), apart from its implementation so that
// configurations need not include libsvm's side.

#include <cstdint>
#include <vector>

namespace frustum3d {

struct SvrConfig {
    double C = 10.0;          ///< penalty on errors beyond the tube (paper: 10)
    double epsilon = 0.01;    ///< half-width of the insensitive tube [target units] (paper: 0.01)
    double gamma = 0.0;       ///< RBF gamma [1 / feature^2]; 0 = 'scale': 1 / (n_features Var(X))
    double tolerance = 1e-3;  ///< libsvm stopping tolerance
    double cache_mb = 100.0;  ///< libsvm kernel cache [MiB]
};

/// Grid search with k-fold cross-validation (contiguous folds after a seeded shuffle).
struct SvrGridSearchConfig {
    std::vector<double> C = {1.0, 10.0, 100.0};          ///< candidate penalties
    std::vector<double> epsilon = {0.01, 0.1};           ///< candidate tube half-widths
    std::vector<double> gamma_factor = {0.5, 1.0, 2.0};  ///< multiples of the 'scale' gamma
    int folds = 5;                                       ///< k of k-fold CV
    uint64_t seed = 0;                                   ///< fold assignment shuffle
};

}  // namespace frustum3d
