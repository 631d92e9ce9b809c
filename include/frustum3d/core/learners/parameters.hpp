#pragma once
// The fitted state of a learner or a feature block as plain named numbers: what a model file
// stores. The core knows no file format; io serializes this generically, so a new learner or block
// needs no change there.

#include <map>
#include <string>

#include "frustum3d/core/base/types.hpp"

namespace frustum3d {

struct Parameters {
    std::map<std::string, double> scalars;
    std::map<std::string, Eigen::VectorXd> vectors;
    std::map<std::string, Eigen::MatrixXd> matrices;

    /// The named value; throws std::invalid_argument naming it when it is missing.
    double Scalar(const std::string& name) const;
    const Eigen::VectorXd& Vector(const std::string& name) const;
    const Eigen::MatrixXd& Matrix(const std::string& name) const;
};

/// A learner's hyper-parameters as used by its fit (for the SVR: C, epsilon and the gamma it
/// resolved, which grid search may have chosen), by name.
using Settings = std::map<std::string, double>;

}  // namespace frustum3d
