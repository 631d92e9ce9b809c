#pragma once
// What the ESF tests share (core/features' and the PCL reference's on real clusters, in
// tests/datasets): the bins per histogram, L1 distance, correlation and median, a sphere's surface.

#include <algorithm>
#include <cmath>
#include <vector>

#include "frustum3d/core/base/random.hpp"
#include "frustum3d/core/base/types.hpp"

namespace frustum3d::testing {

inline constexpr int kBins = 64;

inline float L1(const Eigen::VectorXf& a, const Eigen::VectorXf& b) {
    return (a - b).cwiseAbs().sum();
}

inline double Pearson(const Eigen::VectorXf& a, const Eigen::VectorXf& b) {
    const Eigen::VectorXd x = a.cast<double>().array() - a.cast<double>().mean();
    const Eigen::VectorXd y = b.cast<double>().array() - b.cast<double>().mean();
    return x.dot(y) / std::sqrt(x.squaredNorm() * y.squaredNorm());
}

inline double Median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const size_t m = v.size() / 2;
    return v.size() % 2 == 1 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

// The surface of a sphere of radius 1 m.
inline Points Sphere() {
    SeededRng rng(14);
    Points points(3, 2000);
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
        Eigen::Vector3f p(float(rng.Normal()), float(rng.Normal()), float(rng.Normal()));
        points.col(i) = p.normalized() + Eigen::Vector3f(8.0f, 2.0f, 0.0f);
    }
    return points;
}

}  // namespace frustum3d::testing
