#include "frustum3d/core/segmentation/scan_growth.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace frustum3d {

void CheckScanGrowthConfig(const ScanGrowthConfig& config) {
    if (!(config.reach >= 0.0) || !std::isfinite(config.reach) || !(config.link > 0.0) ||
        !std::isfinite(config.link) || !(config.min_height >= 0.0) ||
        !std::isfinite(config.min_height)) {
        throw std::invalid_argument(
            "scan growth: reach must be finite and >= 0 (0 = off), link finite and > 0, "
            "min_height finite and >= 0");
    }
}

namespace {

// Cells of side link / sqrt(3): any two points of one cell are within the link of each other.
// A cell's index along an axis is packed in 21 bits.
constexpr int64_t kCellBits = 21;
constexpr int64_t kCellOffset = int64_t(1) << (kCellBits - 1);
constexpr uint64_t kNoKey = ~uint64_t(0);

uint64_t CellKey(int64_t x, int64_t y, int64_t z) {
    return (uint64_t(x + kCellOffset) << (2 * kCellBits)) |
           (uint64_t(y + kCellOffset) << kCellBits) | uint64_t(z + kCellOffset);
}

// Fibonacci hashing: the product's top bits depend on every bit of the key (x, y and z).
size_t Slot(uint64_t key, int shift) { return size_t((key * 0x9E3779B97F4A7C15ull) >> shift); }

// The cells of `local` in an open-addressing table, and each cell's points (positions in local)
// by a counting sort.
void IndexCells(const PointsView& points, const std::vector<int>& local, double side,
                ScanGrowthWorkspace* w) {
    const size_t m = local.size();
    size_t capacity = 16;
    int bits = 4;
    while (capacity < 2 * m) {
        capacity *= 2;
        ++bits;
    }
    w->table_keys.assign(capacity, kNoKey);
    w->table_cells.resize(capacity);
    w->table_shift = 64 - bits;
    w->cell_keys.clear();
    w->point_cells.resize(m);
    const size_t mask = capacity - 1;
    for (size_t j = 0; j < m; ++j) {
        const auto p = points.col(local[j]);
        const uint64_t key =
            CellKey(int64_t(std::floor(p.x() / side)), int64_t(std::floor(p.y() / side)),
                    int64_t(std::floor(p.z() / side)));
        size_t slot = Slot(key, w->table_shift);
        while (w->table_keys[slot] != kNoKey && w->table_keys[slot] != key)
            slot = (slot + 1) & mask;
        if (w->table_keys[slot] == kNoKey) {
            w->table_keys[slot] = key;
            w->table_cells[slot] = int(w->cell_keys.size());
            w->cell_keys.push_back(key);
        }
        w->point_cells[j] = w->table_cells[slot];
    }
    const size_t cells = w->cell_keys.size();
    w->cell_starts.assign(cells + 1, 0);
    for (const int c : w->point_cells) ++w->cell_starts[size_t(c) + 1];
    for (size_t c = 0; c < cells; ++c) w->cell_starts[c + 1] += w->cell_starts[c];
    w->cell_points.resize(m);
    w->fill.assign(w->cell_starts.begin(), w->cell_starts.end() - 1);
    for (size_t j = 0; j < m; ++j)
        w->cell_points[size_t(w->fill[size_t(w->point_cells[j])]++)] = int(j);
}

int FindCell(const ScanGrowthWorkspace& w, uint64_t key) {
    const size_t mask = w.table_keys.size() - 1;
    for (size_t slot = Slot(key, w.table_shift);; slot = (slot + 1) & mask) {
        if (w.table_keys[slot] == key) return w.table_cells[slot];
        if (w.table_keys[slot] == kNoKey) return -1;
    }
}

// Breadth-first over the cells from those holding the seed's points (positions [0, seed_count)
// of local): a cell joins when one of its points lies within the link of a point of a joined cell.
// Exact single linkage: the points of one cell are within the link of each other. Leaves
// w->visited set for the joined cells.
void LinkFromSeed(const PointsView& points, const std::vector<int>& local, size_t seed_count,
                  double link, ScanGrowthWorkspace* w) {
    const double side = link / std::sqrt(3.0) * (1.0 - 1e-12);
    IndexCells(points, local, side, w);
    const size_t cells = w->cell_keys.size();
    w->visited.assign(cells, 0);
    w->queue.clear();
    for (size_t j = 0; j < seed_count; ++j) {
        const int c = w->point_cells[j];
        if (!w->visited[size_t(c)]) {
            w->visited[size_t(c)] = 1;
            w->queue.push_back(c);
        }
    }
    const double link2 = link * link;
    const auto within = [&](int a, int b) {
        for (int p = w->cell_starts[size_t(a)]; p < w->cell_starts[size_t(a) + 1]; ++p) {
            const auto x = points.col(local[size_t(w->cell_points[size_t(p)])]);
            for (int q = w->cell_starts[size_t(b)]; q < w->cell_starts[size_t(b) + 1]; ++q) {
                const auto y = points.col(local[size_t(w->cell_points[size_t(q)])]);
                if ((x - y).cast<double>().squaredNorm() <= link2) return true;
            }
        }
        return false;
    };
    const uint64_t mask = (uint64_t(1) << kCellBits) - 1;
    for (size_t head = 0; head < w->queue.size(); ++head) {
        const int a = w->queue[head];
        const uint64_t key = w->cell_keys[size_t(a)];
        const int64_t x = int64_t((key >> (2 * kCellBits)) & mask) - kCellOffset;
        const int64_t y = int64_t((key >> kCellBits) & mask) - kCellOffset;
        const int64_t z = int64_t(key & mask) - kCellOffset;
        // The cells up to two away along each axis can hold points within the link.
        for (int64_t dx = -2; dx <= 2; ++dx) {
            for (int64_t dy = -2; dy <= 2; ++dy) {
                for (int64_t dz = -2; dz <= 2; ++dz) {
                    const int b = FindCell(*w, CellKey(x + dx, y + dy, z + dz));
                    if (b < 0 || w->visited[size_t(b)] || !within(a, b)) continue;
                    w->visited[size_t(b)] = 1;
                    w->queue.push_back(b);
                }
            }
        }
    }
}

}  // namespace

void GrowThroughScan(const PointsView& points, const GroundPlane& plane, const GroundConfig& ground,
                     const std::vector<int>& seed, const ScanGrowthConfig& config,
                     ScanGrowthWorkspace* workspace, std::vector<int>* grown,
                     const PointBlocks* blocks) {
    CheckScanGrowthConfig(config);
    if (workspace == nullptr || grown == nullptr) {
        throw std::invalid_argument("scan growth: null workspace or output");
    }
    ScanGrowthWorkspace& w = *workspace;
    grown->clear();
    const Eigen::Index n = points.cols();
    if (blocks != nullptr && blocks->points != size_t(n)) {
        throw std::invalid_argument("scan growth: point blocks of " +
                                    std::to_string(blocks->points) + " points for a cloud of " +
                                    std::to_string(n));
    }
    for (const int i : seed) {
        if (i < 0 || i >= n) {
            throw std::invalid_argument("scan growth: index " + std::to_string(i) +
                                        " out of range for " + std::to_string(n) + " points");
        }
    }
    // Beyond about 2^20 cells from the origin a cell's index does not pack: such points stay out.
    const double limit = 0.99 * double(kCellOffset - 2) * config.link / std::sqrt(3.0);
    const auto usable = [&](Eigen::Index i) {
        const auto p = points.col(i);
        return p.allFinite() && p.cast<double>().cwiseAbs().maxCoeff() < limit;
    };
    // Without a ground plane there is no height to stand on: the chain would run over the road.
    if (ground.method == GroundConfig::Method::kNone || !plane.valid) return;
    // The seed's points (stamped with this call's generation: no reset, even when a call throws)
    // and centroid.
    if (w.stamps.size() < size_t(n)) w.stamps.resize(size_t(n), 0);
    if (++w.generation == 0) {  // wrapped: old stamps could match again
        std::fill(w.stamps.begin(), w.stamps.end(), 0);
        w.generation = 1;
    }
    const auto in_seed = [&](Eigen::Index i) { return w.stamps[size_t(i)] == w.generation; };
    w.local.clear();
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    for (const int i : seed) {
        if (!usable(i) || in_seed(i)) continue;
        w.stamps[size_t(i)] = w.generation;
        w.local.push_back(i);
        centroid += points.col(i).head<2>().cast<double>();
    }
    const size_t seed_count = w.local.size();
    if (seed_count == 0) return;
    centroid /= double(seed_count);
    const double reach2 = config.reach * config.reach;

    // The scan's other points within reach (runs of the scan skipped whole when far), then
    // those above the ground and the height floor.
    w.nearby.clear();
    const Eigen::Index step = blocks != nullptr ? kPointBlockSize : std::max<Eigen::Index>(n, 1);
    for (Eigen::Index first = 0; first < n; first += step) {
        if (blocks != nullptr) {
            const float* b = &blocks->bounds[size_t(6 * (first / kPointBlockSize))];
            const double dx =
                std::max({double(b[0]) - centroid.x(), 0.0, centroid.x() - double(b[3])});
            const double dy =
                std::max({double(b[1]) - centroid.y(), 0.0, centroid.y() - double(b[4])});
            if (dx * dx + dy * dy > reach2) continue;
        }
        const Eigen::Index end = std::min(n, first + step);
        for (Eigen::Index i = first; i < end; ++i) {
            if (in_seed(i) || !usable(i)) continue;
            if ((points.col(i).head<2>().cast<double>() - centroid).squaredNorm() <= reach2)
                w.nearby.push_back(int(i));
        }
    }
    GroundConfig above = ground;
    above.inlier_distance = std::max(ground.inlier_distance, config.min_height);
    RemoveGround(points, w.nearby, plane, above, &w.nearby);
    w.local.insert(w.local.end(), w.nearby.begin(), w.nearby.end());

    LinkFromSeed(points, w.local, seed_count, config.link, &w);
    for (size_t j = seed_count; j < w.local.size(); ++j) {
        if (w.visited[size_t(w.point_cells[j])] != 0) grown->push_back(w.local[j]);
    }
    std::sort(grown->begin(), grown->end());
}

}  // namespace frustum3d
