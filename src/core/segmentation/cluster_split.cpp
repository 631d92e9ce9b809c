#include "frustum3d/core/segmentation/cluster_split.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace frustum3d {

std::pair<double, double> PrincipalExtents(const PointsView& points,
                                           const std::vector<int>& indices, const int* members,
                                           int count) {
    if (count < 2) return {0.0, 0.0};
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (int k = 0; k < count; ++k) {
        mean += points.col(indices[size_t(members[k])]).head<2>().cast<double>();
    }
    mean /= double(count);
    Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
    for (int k = 0; k < count; ++k) {
        const Eigen::Vector2d d =
            points.col(indices[size_t(members[k])]).head<2>().cast<double>() - mean;
        scatter += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(scatter);
    // Eigenvalues ascending: column 1 is the principal axis.
    const Eigen::Vector2d along = eigen.eigenvectors().col(1), across = eigen.eigenvectors().col(0);
    double a_min = std::numeric_limits<double>::infinity(), a_max = -a_min, c_min = a_min,
           c_max = -a_min;
    for (int k = 0; k < count; ++k) {
        const Eigen::Vector2d d =
            points.col(indices[size_t(members[k])]).head<2>().cast<double>() - mean;
        a_min = std::min(a_min, d.dot(along));
        a_max = std::max(a_max, d.dot(along));
        c_min = std::min(c_min, d.dot(across));
        c_max = std::max(c_max, d.dot(across));
    }
    return {a_max - a_min, c_max - c_min};
}

void CheckClusterSplitConfig(const ClusterSplitConfig& config) {
    if (!(config.eps_ratio >= 0.0 && config.eps_ratio < 1.0) || !(config.max_growth > 0.0) ||
        !std::isfinite(config.max_growth)) {
        throw std::invalid_argument(
            "cluster split: eps_ratio must be in [0, 1) and max_growth finite and > 0");
    }
}

int SplitOversizedClusters(const PointsView& points, const std::vector<int>& indices,
                           const DbscanConfig& dbscan, const ClusterSplitConfig& config,
                           double length, double width, int clusters, std::vector<int>* labels,
                           ClusterSplitWorkspace* workspace) {
    CheckClusterSplitConfig(config);
    if (!(length > 0.0 && width > 0.0 && std::isfinite(length) && std::isfinite(width))) {
        throw std::invalid_argument("cluster split: the typical size must be finite and > 0");
    }
    if (labels->size() != indices.size()) {
        throw std::invalid_argument("cluster split: labels and indices differ in size");
    }
    if (!config.enabled() || clusters <= 0) return clusters;
    ClusterSplitWorkspace& w = *workspace;
    // The members of each cluster, contiguous (a counting sort by label).
    w.starts.assign(size_t(clusters) + 1, 0);
    for (const int label : *labels) {
        if (label >= clusters) throw std::invalid_argument("cluster split: label out of range");
        if (label >= 0) ++w.starts[size_t(label) + 1];
    }
    for (int c = 0; c < clusters; ++c) w.starts[size_t(c) + 1] += w.starts[size_t(c)];
    w.order.resize(size_t(w.starts.back()));
    {
        std::vector<int>& next = w.parts;  // reused as the fill cursor
        next.assign(w.starts.begin(), w.starts.end() - 1);
        for (size_t i = 0; i < labels->size(); ++i) {
            const int label = (*labels)[i];
            if (label >= 0) w.order[size_t(next[size_t(label)]++)] = int(i);
        }
    }
    DbscanConfig second = dbscan;
    second.eps = dbscan.eps * config.eps_ratio;
    // A barrier's typical width (across its heading) is its long side: compare the larger size
    // along the principal axis.
    const double max_length = config.max_growth * std::max(length, width);
    const double max_width = config.max_growth * std::min(length, width);
    int total = clusters;
    for (int c = 0; c < clusters; ++c) {
        const int* members = w.order.data() + w.starts[size_t(c)];
        const int count = w.starts[size_t(c) + 1] - w.starts[size_t(c)];
        const auto [along, across] = PrincipalExtents(points, indices, members, count);
        if (along <= max_length && across <= max_width) continue;
        w.subset.resize(size_t(count));
        for (int k = 0; k < count; ++k) w.subset[size_t(k)] = indices[size_t(members[k])];
        const int parts = Dbscan(points, w.subset, second, &w.parts, &w.dbscan);
        if (parts < 2) continue;  // one object after all, or too sparse to tell: keep it whole
        for (int k = 0; k < count; ++k) {
            const int part = w.parts[size_t(k)];
            (*labels)[size_t(members[k])] = part < 0 ? -1 : part == 0 ? c : total + part - 1;
        }
        total += parts - 1;
    }
    return total;
}

}  // namespace frustum3d
