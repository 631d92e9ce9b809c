#include "frustum3d/core/learners/parameters.hpp"

#include <stdexcept>

namespace frustum3d {
namespace {

template <typename Map>
const typename Map::mapped_type& Find(const Map& map, const std::string& name, const char* what) {
    const auto it = map.find(name);
    if (it == map.end()) {
        throw std::invalid_argument(std::string("missing ") + what + " parameter '" + name + "'");
    }
    return it->second;
}

}  // namespace

double Parameters::Scalar(const std::string& name) const { return Find(scalars, name, "scalar"); }
const Eigen::VectorXd& Parameters::Vector(const std::string& name) const {
    return Find(vectors, name, "vector");
}
const Eigen::MatrixXd& Parameters::Matrix(const std::string& name) const {
    return Find(matrices, name, "matrix");
}

}  // namespace frustum3d
