#include "frustum3d/core/segmentation/cluster_choice.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

namespace frustum3d {
namespace {

// Depth floor for the normalised distance: frustum points are at least 0.1 m deep.
constexpr double kMinDepth = 0.1;

struct ClusterStats {
    int count = 0;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
};

}  // namespace

ClusterChoice ChooseCluster(const PointsView& points, const std::vector<int>& indices,
                            const std::vector<int>& labels, const FrustumAxis& axis,
                            const ClusterChoiceConfig& config, std::vector<int>* chosen) {
    if (chosen == nullptr) throw std::invalid_argument("ChooseCluster: chosen is null");
    if (labels.size() != indices.size()) {
        throw std::invalid_argument("ChooseCluster: " + std::to_string(labels.size()) +
                                    " labels for " + std::to_string(indices.size()) + " points");
    }
    const int n = int(indices.size());
    int max_label = -1;
    for (int i = 0; i < n; ++i) {
        if (indices[i] < 0 || indices[i] >= points.cols()) {
            throw std::invalid_argument("ChooseCluster: index " + std::to_string(indices[i]) +
                                        " out of range");
        }
        if (labels[i] >= n) {
            throw std::invalid_argument("ChooseCluster: label " + std::to_string(labels[i]) +
                                        " exceeds the number of points");
        }
        max_label = std::max(max_label, labels[i]);
    }

    std::vector<ClusterStats> stats(std::size_t(max_label + 1));
    for (int i = 0; i < n; ++i) {
        if (labels[i] < 0) continue;
        ClusterStats& s = stats[labels[i]];
        ++s.count;
        s.sum += points.col(indices[i]).cast<double>();
    }
    int largest = -1;
    int num_clusters = 0;
    for (int k = 0; k <= max_label; ++k) {
        if (stats[k].count == 0) continue;  // labels need not be contiguous
        ++num_clusters;
        if (largest < 0 || stats[k].count > stats[largest].count) largest = k;
    }

    ClusterChoice result;
    result.num_clusters = num_clusters;
    chosen->clear();
    if (largest < 0) {
        result.fallback = true;
        if (n >= std::max(1, config.min_fallback_points))
            chosen->assign(indices.begin(), indices.end());
        result.size = int(chosen->size());
        result.empty = chosen->empty();
        return result;
    }

    int pick = largest;
    if (config.rule != ClusterChoiceConfig::Rule::kLargest) {
        const double min_count = config.min_cluster_share * stats[largest].count;
        double best = std::numeric_limits<double>::infinity();
        pick = -1;
        for (int k = 0; k <= max_label; ++k) {
            const ClusterStats& s = stats[k];
            if (s.count == 0 || (k != largest && double(s.count) < min_count)) continue;
            const Eigen::Vector3d w = s.sum / double(s.count) - axis.origin;
            const double depth = w.dot(axis.direction);
            double distance = (w - depth * axis.direction).norm();
            if (config.normalize_by_depth) distance /= std::max(depth, kMinDepth);
            // Strictly nearer wins; equal distance goes to the larger cluster, then the lower
            // label (k ascends, so an equal-size later cluster never replaces the pick).
            if (pick < 0 || distance < best || (distance == best && s.count > stats[pick].count)) {
                best = distance;
                pick = k;
            }
        }
    }

    for (int i = 0; i < n; ++i) {
        if (labels[i] == pick) chosen->push_back(indices[i]);
    }
    result.label = pick;
    result.size = int(chosen->size());
    return result;
}

}  // namespace frustum3d
