#include "frustum3d/core/scan_growth.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace frustum3d {

void CheckScanGrowthConfig(const ScanGrowthConfig& config) {
    if (!(config.reach >= 0.0) || !std::isfinite(config.reach) || !(config.link > 0.0) ||
        !std::isfinite(config.link)) {
        throw std::invalid_argument(
            "scan growth: reach must be finite and >= 0 (0 = off), link finite and > 0");
    }
}

void GrowThroughScan(const PointsView& points, const GroundPlane& plane, const GroundConfig& ground,
                     const std::vector<const std::vector<int>*>& seeds,
                     const ScanGrowthConfig& config, ScanGrowthWorkspace* workspace,
                     std::vector<std::vector<int>>* grown) {
    CheckScanGrowthConfig(config);
    if (workspace == nullptr || grown == nullptr) {
        throw std::invalid_argument("scan growth: null workspace or output");
    }
    ScanGrowthWorkspace& w = *workspace;
    grown->resize(seeds.size());
    for (std::vector<int>& g : *grown) g.clear();
    const Eigen::Index n = points.cols();
    const auto finite = [&](int i) { return points.col(i).allFinite(); };
    // Each seed's points and bird's-eye centroid.
    w.owner.assign(size_t(n), 0);
    std::vector<Eigen::Vector2d> centroids(seeds.size(), Eigen::Vector2d::Zero());
    std::vector<int> counts(seeds.size(), 0);
    for (size_t s = 0; s < seeds.size(); ++s) {
        if (seeds[s] == nullptr) throw std::invalid_argument("scan growth: null seed");
        for (const int i : *seeds[s]) {
            if (i < 0 || i >= n) {
                throw std::invalid_argument("scan growth: index " + std::to_string(i) +
                                            " out of range for " + std::to_string(n) + " points");
            }
            if (!finite(i)) continue;
            w.owner[size_t(i)] = int(s) + 1;
            centroids[s] += points.col(i).head<2>().cast<double>();
            ++counts[s];
        }
        if (counts[s] > 0) centroids[s] /= counts[s];
    }
    const double reach2 = config.reach * config.reach;
    const auto near = [&](int i, size_t s) {
        return counts[s] > 0 &&
               (points.col(i).head<2>().cast<double>() - centroids[s]).squaredNorm() <= reach2;
    };

    // The scan's other points near a seed, then those above the ground: one pass over the scan.
    w.nearby.clear();
    for (Eigen::Index i = 0; i < n; ++i) {
        if (w.owner[size_t(i)] != 0 || !finite(int(i))) continue;
        for (size_t s = 0; s < seeds.size(); ++s) {
            if (near(int(i), s)) {
                w.nearby.push_back(int(i));
                break;
            }
        }
    }
    RemoveGround(points, w.nearby, plane, ground, &w.nearby);

    // Per seed, chains of links through its own reach: DBSCAN with one point per core is single
    // linkage at `link`.
    DbscanConfig links;
    links.eps = config.link;
    links.min_samples = 1;
    for (size_t s = 0; s < seeds.size(); ++s) {
        if (counts[s] == 0) continue;
        const int own = int(s) + 1;
        w.local.clear();
        for (const int i : *seeds[s]) {
            if (w.owner[size_t(i)] == own) w.local.push_back(i);
        }
        const size_t own_points = w.local.size();
        for (const int i : w.nearby) {
            if (near(i, s)) w.local.push_back(i);
        }
        // Another seed's points inside this one's reach are scan points like the rest.
        for (size_t t = 0; t < seeds.size(); ++t) {
            if (t == s) continue;
            for (const int i : *seeds[t]) {
                if (w.owner[size_t(i)] != 0 && near(i, s)) w.local.push_back(i);
            }
        }
        const int components = Dbscan(points, w.local, links, &w.labels, &w.dbscan);
        w.touched.assign(size_t(components), 0);
        for (size_t j = 0; j < own_points; ++j) w.touched[size_t(w.labels[j])] = 1;
        std::vector<int>& out = (*grown)[s];
        for (size_t j = own_points; j < w.local.size(); ++j) {
            if (w.touched[size_t(w.labels[j])] != 0) out.push_back(w.local[j]);
        }
        std::sort(out.begin(), out.end());
    }
}

}  // namespace frustum3d
