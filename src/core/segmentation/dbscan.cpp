#include "frustum3d/core/segmentation/dbscan.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <limits>
#include <nanoflann.hpp>
#include <numeric>
#include <stdexcept>
#include <string>

namespace frustum3d {

// Per-call scratch. "Gathered" points are the finite points of the subset, in input order; the
// grid path also keeps them sorted by cell ("sorted" arrays).
struct DbscanWorkspace::Buffers {
    std::vector<float> xyz;                // gathered points, 3 floats each
    std::vector<int> position;             // input position of each gathered point
    std::vector<std::uint8_t> core;        // per gathered point
    std::vector<int> label;                // per gathered point
    std::vector<int> point_cell;           // grid: cell of each gathered point
    std::vector<int> dense;                // grid: cell id per cell of the bounding box, or -1
    bool dense_dirty = false;              // grid: `dense` holds ids of an interrupted call
    std::vector<std::uint64_t> table;      // grid: open-addressing hash of cell keys (large boxes)
    std::vector<int> table_cell;           // grid: cell id of each hash slot
    std::vector<std::int32_t> cell_coord;  // grid: integer coordinates of each cell (3 each)
    std::vector<double> cell_box;          // grid: bounding box of each cell's points (lo, hi)
    std::vector<double> core_box;          // grid: bounding box of each cell's core points
    std::vector<int> cell_start;           // grid: CSR of the sorted points per cell
    std::vector<int> cursor;               // grid: counting-sort cursor, then neighbour reach
    std::vector<float> sorted_xyz;         // grid: points in cell order
    std::vector<int> sorted_point;         // grid: gathered id of each sorted point
    std::vector<int> nbr_start;            // grid: CSR of the non-empty neighbour cells
    std::vector<int> nbr_cell;             //
    std::vector<int> nbr_far;              // grid: where each cell's non-adjacent neighbours begin
    std::vector<int> core_start;           // grid: CSR of the core points per cell
    std::vector<float> core_xyz;           //
    std::vector<int> parent;               // grid: union-find over cells
    std::vector<int> cell_label;           // grid: cluster of a cell with core points
    std::vector<int> stack;                // kd-tree: expansion stack
    std::vector<std::uint32_t> hits;       // kd-tree: neighbours of one point
};

DbscanWorkspace::DbscanWorkspace() : buffers_(std::make_unique<Buffers>()) {}
DbscanWorkspace::~DbscanWorkspace() = default;
DbscanWorkspace::DbscanWorkspace(DbscanWorkspace&&) noexcept = default;
DbscanWorkspace& DbscanWorkspace::operator=(DbscanWorkspace&&) noexcept = default;

namespace {

using Buffers = DbscanWorkspace::Buffers;

// The neighbour test of the header, in double from the float coordinates.
inline double Dist2(const float* a, const float* b) {
    const double dx = double(a[0]) - double(b[0]);
    const double dy = double(a[1]) - double(b[1]);
    const double dz = double(a[2]) - double(b[2]);
    return dx * dx + dy * dy + dz * dz;
}

// ---------------------------------------------------------------------------------------------
// Grid path.
//
// Cells have side s slightly below eps / sqrt(3), so any two points of one cell are neighbours;
// a cell holding >= min_samples points is all core, and the core points of a cell are connected.
// Clusters are then components of a union-find over cells, joined when some core pair across two
// cells is within eps. Neighbours lie at most 2 cells away on each axis (2 s > eps > s).
// Per-point work is cut by distance bounds to the tight bounding box of a cell's points (or core
// points): a box wholly beyond eps is skipped, one wholly within eps counts without a scan.
// Cell ids are looked up in a dense array over the cloud's box of cells when it is small (any
// frustum), else in a hash table. Only the non-empty neighbour cells of each cell are listed;
// per-point neighbour lists, which are long for eps = 1.75 m, are never built.

constexpr int kAxisBits = 21;
constexpr std::int64_t kAxisCells = std::int64_t{1} << kAxisBits;
constexpr std::uint64_t kEmptyKey = ~std::uint64_t{0};
// s = eps / sqrt(3) * (1 - kShrink) leaves room for the rounding of the cell index computation.
constexpr double kShrink = 1e-6;

inline std::uint64_t CellKey(std::int64_t ix, std::int64_t iy, std::int64_t iz) {
    return std::uint64_t(ix) | (std::uint64_t(iy) << kAxisBits) |
           (std::uint64_t(iz) << (2 * kAxisBits));
}

inline std::size_t HashSlot(std::uint64_t key, std::size_t mask) {
    return std::size_t((key * 0x9E3779B97F4A7C15ull) >> 20) & mask;
}

int FindSlot(const Buffers& b, std::uint64_t key) {
    const std::size_t mask = b.table.size() - 1;
    std::size_t slot = HashSlot(key, mask);
    while (b.table[slot] != kEmptyKey) {
        if (b.table[slot] == key) return b.table_cell[slot];
        slot = (slot + 1) & mask;
    }
    return -1;
}

int Find(std::vector<int>& parent, int x) {
    while (parent[x] != x) {
        parent[x] = parent[parent[x]];  // path halving
        x = parent[x];
    }
    return x;
}

// Distance bounds from a point to the bounding box (lo[3], hi[3]) of some points. The box is
// widened by `pad` to absorb the rounding of the bound itself at large coordinates.
struct BoxBounds {
    double pad;
    double eps2;
    double eps2_inner;  // max distance^2 below this: every point of the box is a neighbour

    double MinDist2(const float* p, const double* box) const {
        double acc = 0.0;
        for (int a = 0; a < 3; ++a) {
            const double v = p[a];
            const double below = (box[a] - pad) - v;
            const double above = v - (box[3 + a] + pad);
            if (below > 0.0) {
                acc += below * below;
            } else if (above > 0.0) {
                acc += above * above;
            }
        }
        return acc;
    }
    double MaxDist2(const float* p, const double* box) const {
        double acc = 0.0;
        for (int a = 0; a < 3; ++a) {
            const double v = p[a];
            const double d = std::max(v - (box[a] - pad), (box[3 + a] + pad) - v);
            acc += d * d;
        }
        return acc;
    }
};

// Bounding box of points [begin, end) of a 3-float array, as lo[3], hi[3] appended to `out`.
void AppendBox(const float* xyz, int begin, int end, std::vector<double>* out) {
    double box[6] = {
        std::numeric_limits<double>::infinity(),  std::numeric_limits<double>::infinity(),
        std::numeric_limits<double>::infinity(),  -std::numeric_limits<double>::infinity(),
        -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
    for (int k = begin; k < end; ++k) {
        for (int a = 0; a < 3; ++a) {
            box[a] = std::min(box[a], double(xyz[3 * std::size_t(k) + a]));
            box[3 + a] = std::max(box[3 + a], double(xyz[3 * std::size_t(k) + a]));
        }
    }
    out->insert(out->end(), box, box + 6);
}

// The 124 neighbour offsets, nearest first (fewest coordinates of magnitude 2, then of 1), so
// that counting stops early and unions happen before the farther pairs are examined. The first
// kNumAdjacent are the cells sharing a face, edge or corner.
constexpr int kNumOffsets = 124;
constexpr int kNumAdjacent = 26;
struct Offset {
    int d[3];
};
const std::vector<Offset>& NeighbourOffsets() {
    static const std::vector<Offset> offsets = [] {
        std::vector<Offset> out;
        for (int dz = -2; dz <= 2; ++dz) {
            for (int dy = -2; dy <= 2; ++dy) {
                for (int dx = -2; dx <= 2; ++dx) {
                    if (dx != 0 || dy != 0 || dz != 0) out.push_back({{dx, dy, dz}});
                }
            }
        }
        auto rank = [](const Offset& o) {
            int twos = 0, ones = 0;
            for (const int v : o.d) {
                twos += std::abs(v) == 2;
                ones += std::abs(v) == 1;
            }
            return 4 * twos + ones;
        };
        std::stable_sort(out.begin(), out.end(),
                         [&](const Offset& a, const Offset& b) { return rank(a) < rank(b); });
        return out;
    }();
    return offsets;
}

// Boxes of up to this many cells (or 8 per point) use a dense id array instead of the hash.
constexpr double kMaxDenseCells = double(1 << 18);

// The cell grid of one call: cells of side eps / sqrt(3) (shrunk a little, so that any two
// points of one cell are within eps), over the points' bounding box.
struct Grid {
    double lo[3], hi[3];
    double inv_side = 0.0;
    std::int64_t dims[3];
    std::int64_t padded[3];  ///< dims + a margin of 2 empty cells on every side
    bool dense = false;      ///< cell ids in the dense array (else the hash table)

    std::size_t Linear(std::int64_t x, std::int64_t y, std::int64_t z) const {
        return std::size_t(((z + 2) * padded[1] + (y + 2)) * padded[0] + (x + 2));
    }
};

// Plans the grid; false when the cloud is too spread out for 21-bit cell indices.
bool PlanGrid(const Buffers& b, double eps, Grid* grid) {
    const int m = int(b.position.size());
    for (int a = 0; a < 3; ++a) {
        grid->lo[a] = std::numeric_limits<double>::infinity();
        grid->hi[a] = -std::numeric_limits<double>::infinity();
    }
    for (int g = 0; g < m; ++g) {
        for (int a = 0; a < 3; ++a) {
            grid->lo[a] = std::min(grid->lo[a], double(b.xyz[3 * g + a]));
            grid->hi[a] = std::max(grid->hi[a], double(b.xyz[3 * g + a]));
        }
    }
    const double side = eps / std::sqrt(3.0) * (1.0 - kShrink);
    grid->inv_side = 1.0 / side;
    for (int a = 0; a < 3; ++a) {
        // NaN-safe: an infinite or huge ratio fails this test.
        if (!((grid->hi[a] - grid->lo[a]) * grid->inv_side < double(kAxisCells - 4))) return false;
        grid->dims[a] = std::int64_t((grid->hi[a] - grid->lo[a]) * grid->inv_side) + 1;
        grid->padded[a] = grid->dims[a] + 4;
    }
    grid->dense = double(grid->padded[0]) * double(grid->padded[1]) * double(grid->padded[2]) <=
                  std::max(kMaxDenseCells, 8.0 * double(m));
    return true;
}

// Cell ids, which follow the first point of each cell in input order. The dense array is all -1
// between calls: only the entries used are reset (FindNeighbourCells).
void AssignCells(Buffers& b, const Grid& grid) {
    const int m = int(b.position.size());
    if (grid.dense) {
        const std::size_t total = std::size_t(grid.padded[0] * grid.padded[1] * grid.padded[2]);
        if (b.dense_dirty) std::fill(b.dense.begin(), b.dense.end(), -1);
        if (b.dense.size() < total) b.dense.resize(total, -1);
        b.dense_dirty = true;
    } else {
        std::size_t capacity = 64;
        while (capacity < 2 * std::size_t(m)) capacity *= 2;
        b.table.assign(capacity, kEmptyKey);
        b.table_cell.resize(capacity);
    }
    const std::size_t mask = b.table.size() - 1;
    b.point_cell.resize(m);
    b.cell_coord.clear();
    for (int g = 0; g < m; ++g) {
        std::int64_t c[3];
        for (int a = 0; a < 3; ++a) {
            c[a] = std::int64_t((double(b.xyz[3 * g + a]) - grid.lo[a]) * grid.inv_side);
        }
        int* id = nullptr;
        if (grid.dense) {
            id = &b.dense[grid.Linear(c[0], c[1], c[2])];
        } else {
            const std::uint64_t key = CellKey(c[0], c[1], c[2]);
            std::size_t slot = HashSlot(key, mask);
            while (b.table[slot] != kEmptyKey && b.table[slot] != key) slot = (slot + 1) & mask;
            if (b.table[slot] == kEmptyKey) {
                b.table[slot] = key;
                b.table_cell[slot] = -1;
            }
            id = &b.table_cell[slot];
        }
        if (*id < 0) {
            *id = int(b.cell_coord.size() / 3);
            for (int a = 0; a < 3; ++a) b.cell_coord.push_back(std::int32_t(c[a]));
        }
        b.point_cell[g] = *id;
    }
}

int NumCells(const Buffers& b) { return int(b.cell_coord.size() / 3); }
int CellSize(const Buffers& b, int c) { return b.cell_start[c + 1] - b.cell_start[c]; }
int CoreCount(const Buffers& b, int c) { return b.core_start[c + 1] - b.core_start[c]; }

// Counting sort of the points by cell (stable: input order within a cell), and each cell's box.
void SortByCell(Buffers& b) {
    const int m = int(b.position.size()), num_cells = NumCells(b);
    b.cell_start.assign(num_cells + 1, 0);
    for (int g = 0; g < m; ++g) ++b.cell_start[b.point_cell[g] + 1];
    for (int c = 0; c < num_cells; ++c) b.cell_start[c + 1] += b.cell_start[c];
    b.cursor.assign(b.cell_start.begin(), b.cell_start.end() - 1);
    b.sorted_xyz.resize(3 * std::size_t(m));
    b.sorted_point.resize(m);
    for (int g = 0; g < m; ++g) {
        const int k = b.cursor[b.point_cell[g]]++;
        for (int a = 0; a < 3; ++a) b.sorted_xyz[3 * k + a] = b.xyz[3 * g + a];
        b.sorted_point[k] = g;
    }
    b.cell_box.clear();
    for (int c = 0; c < num_cells; ++c) {
        AppendBox(b.sorted_xyz.data(), b.cell_start[c], b.cell_start[c + 1], &b.cell_box);
    }
}

// Non-empty cells within 2 cells on every axis, nearest first. `cursor` then holds each cell's
// reach: its points plus all of these, a bound on the neighbour count of any of its points.
void FindNeighbourCells(Buffers& b, const Grid& grid) {
    const int num_cells = NumCells(b);
    b.nbr_start.resize(num_cells + 1);
    b.nbr_far.resize(num_cells);
    b.nbr_cell.clear();
    const std::vector<Offset>& offsets = NeighbourOffsets();
    std::int64_t offset_linear[kNumOffsets];
    for (int k = 0; k < kNumOffsets; ++k) {
        const int* d = offsets[k].d;
        offset_linear[k] = (d[2] * grid.padded[1] + d[1]) * grid.padded[0] + d[0];
    }
    for (int c = 0; c < num_cells; ++c) {
        b.nbr_start[c] = int(b.nbr_cell.size());
        const std::int32_t* cc = &b.cell_coord[3 * std::size_t(c)];
        const std::size_t base = grid.dense ? grid.Linear(cc[0], cc[1], cc[2]) : 0;
        int reach = CellSize(b, c);
        for (int k = 0; k < kNumOffsets; ++k) {
            if (k == kNumAdjacent) b.nbr_far[c] = int(b.nbr_cell.size());
            int other = -1;
            if (grid.dense) {
                other = b.dense[std::size_t(std::int64_t(base) + offset_linear[k])];
            } else {
                const int* d = offsets[k].d;
                const std::int64_t x = cc[0] + d[0], y = cc[1] + d[1], z = cc[2] + d[2];
                if (x >= 0 && y >= 0 && z >= 0 && x < grid.dims[0] && y < grid.dims[1] &&
                    z < grid.dims[2]) {
                    other = FindSlot(b, CellKey(x, y, z));
                }
            }
            if (other < 0) continue;
            b.nbr_cell.push_back(other);
            reach += CellSize(b, other);
        }
        b.cursor[c] = reach;
    }
    b.nbr_start[num_cells] = int(b.nbr_cell.size());
    if (grid.dense) {
        for (int c = 0; c < num_cells; ++c) {
            const std::int32_t* cc = &b.cell_coord[3 * std::size_t(c)];
            b.dense[grid.Linear(cc[0], cc[1], cc[2])] = -1;
        }
        b.dense_dirty = false;
    }
}

// Core points: a full cell is all core; otherwise count neighbours, stopping at min_samples.
void MarkCorePoints(Buffers& b, const BoxBounds& geo, int min_samples) {
    b.core.assign(b.position.size(), 0);
    for (int c = 0; c < NumCells(b); ++c) {
        const int begin = b.cell_start[c], end = b.cell_start[c + 1];
        if (end - begin >= min_samples) {
            for (int k = begin; k < end; ++k) b.core[b.sorted_point[k]] = 1;
            continue;
        }
        if (b.cursor[c] < min_samples) continue;  // too few points within reach
        for (int k = begin; k < end; ++k) {
            const float* p = &b.sorted_xyz[3 * std::size_t(k)];
            int count = end - begin;
            for (int n = b.nbr_start[c]; n < b.nbr_start[c + 1] && count < min_samples; ++n) {
                const int o = b.nbr_cell[n];
                const double* obox = &b.cell_box[6 * std::size_t(o)];
                if (geo.MinDist2(p, obox) > geo.eps2) continue;
                const int obegin = b.cell_start[o], oend = b.cell_start[o + 1];
                if (geo.MaxDist2(p, obox) <= geo.eps2_inner) {
                    count += oend - obegin;
                    continue;
                }
                for (int j = obegin; j < oend && count < min_samples; ++j) {
                    if (Dist2(p, &b.sorted_xyz[3 * std::size_t(j)]) <= geo.eps2) ++count;
                }
            }
            if (count >= min_samples) b.core[b.sorted_point[k]] = 1;
        }
    }
}

// Core points per cell, contiguous, with their tight boxes: two dense surfaces just over eps
// apart are then told apart by one box test per point instead of a scan of all pairs.
void GatherCorePoints(Buffers& b) {
    const int num_cells = NumCells(b);
    b.core_start.resize(num_cells + 1);
    b.core_xyz.clear();
    for (int c = 0; c < num_cells; ++c) {
        b.core_start[c] = int(b.core_xyz.size() / 3);
        for (int k = b.cell_start[c]; k < b.cell_start[c + 1]; ++k) {
            if (!b.core[b.sorted_point[k]]) continue;
            for (int a = 0; a < 3; ++a) b.core_xyz.push_back(b.sorted_xyz[3 * std::size_t(k) + a]);
        }
    }
    b.core_start[num_cells] = int(b.core_xyz.size() / 3);
    b.core_box.clear();
    for (int c = 0; c < num_cells; ++c) {
        AppendBox(b.core_xyz.data(), b.core_start[c], b.core_start[c + 1], &b.core_box);
    }
}

// Whether `p` is within eps of some core point of cell o.
bool ReachesCore(const Buffers& b, const BoxBounds& geo, const float* p, int o) {
    const double* obox = &b.core_box[6 * std::size_t(o)];
    if (geo.MinDist2(p, obox) > geo.eps2) return false;
    if (geo.MaxDist2(p, obox) <= geo.eps2_inner) return true;  // o has a core point
    for (int j = b.core_start[o]; j < b.core_start[o + 1]; ++j) {
        if (Dist2(p, &b.core_xyz[3 * std::size_t(j)]) <= geo.eps2) return true;
    }
    return false;
}

// Joins cells that have a core pair within eps (union-find over cells).
void JoinCells(Buffers& b, const BoxBounds& geo) {
    const int num_cells = NumCells(b);
    b.parent.resize(num_cells);
    std::iota(b.parent.begin(), b.parent.end(), 0);
    // Adjacent cells first: afterwards most farther pairs already share a root and are skipped.
    for (const bool far : {false, true}) {
        for (int c = 0; c < num_cells; ++c) {
            if (CoreCount(b, c) == 0) continue;
            const int begin = far ? b.nbr_far[c] : b.nbr_start[c];
            const int end = far ? b.nbr_start[c + 1] : b.nbr_far[c];
            for (int n = begin; n < end; ++n) {
                const int o = b.nbr_cell[n];
                if (o < c || CoreCount(b, o) == 0) continue;
                const int rc = Find(b.parent, c), ro = Find(b.parent, o);
                if (rc == ro) continue;
                for (int k = b.core_start[c]; k < b.core_start[c + 1]; ++k) {
                    if (ReachesCore(b, geo, &b.core_xyz[3 * std::size_t(k)], o)) {
                        b.parent[std::max(rc, ro)] = std::min(rc, ro);
                        break;
                    }
                }
            }
        }
    }
}

// Labels: clusters numbered in the order of their first core point; a border point takes the
// lowest label among the cells whose core points reach it. Returns the number of clusters.
int LabelPoints(Buffers& b, const BoxBounds& geo) {
    const int m = int(b.position.size()), num_cells = NumCells(b);
    b.cell_label.assign(num_cells, -1);
    b.label.assign(m, -1);
    int clusters = 0;
    for (int g = 0; g < m; ++g) {
        if (!b.core[g]) continue;
        const int root = Find(b.parent, b.point_cell[g]);
        if (b.cell_label[root] < 0) b.cell_label[root] = clusters++;
        b.label[g] = b.cell_label[root];
    }
    for (int c = 0; c < num_cells; ++c) {
        if (CoreCount(b, c) > 0) b.cell_label[c] = b.cell_label[Find(b.parent, c)];
    }
    for (int g = 0; g < m; ++g) {
        if (b.core[g]) continue;
        const int c = b.point_cell[g];
        const float* p = &b.xyz[3 * std::size_t(g)];
        int best = CoreCount(b, c) > 0 ? b.cell_label[c] : INT_MAX;  // same cell: within eps
        for (int n = b.nbr_start[c]; n < b.nbr_start[c + 1] && best > 0; ++n) {
            const int o = b.nbr_cell[n];
            if (CoreCount(b, o) == 0 || b.cell_label[o] >= best) continue;
            if (ReachesCore(b, geo, p, o)) best = b.cell_label[o];
        }
        if (best != INT_MAX) b.label[g] = best;
    }
    return clusters;
}

// Returns false (and does nothing) when the cloud is too spread out for 21-bit cell indices.
bool GridDbscan(Buffers& b, double eps, int min_samples, int* num_clusters) {
    Grid grid;
    if (!PlanGrid(b, eps, &grid)) return false;
    AssignCells(b, grid);
    SortByCell(b);
    FindNeighbourCells(b, grid);
    // Covers the rounding of coordinate differences at large magnitudes.
    double max_abs = 0.0;
    for (int a = 0; a < 3; ++a) {
        max_abs = std::max({max_abs, std::abs(grid.lo[a]), std::abs(grid.hi[a])});
    }
    BoxBounds geo;
    geo.pad = max_abs * 1e-14 + 1e-30;
    geo.eps2 = eps * eps;
    geo.eps2_inner = geo.eps2 * (1.0 - 1e-9);
    MarkCorePoints(b, geo, min_samples);
    GatherCorePoints(b);
    JoinCells(b, geo);
    *num_clusters = LabelPoints(b, geo);
    return true;
}

// ---------------------------------------------------------------------------------------------
// kd-tree path: scikit-learn's expansion, with an early-exit count for core points.

struct CloudAdaptor {
    const float* xyz;
    std::size_t n;
    std::size_t kdtree_get_point_count() const { return n; }
    float kdtree_get_pt(std::size_t i, std::size_t d) const { return xyz[3 * i + d]; }
    template <class Bbox>
    bool kdtree_get_bbox(Bbox&) const {
        return false;
    }
};
using KdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, CloudAdaptor, float>,
                                        CloudAdaptor, 3, std::uint32_t>;

// nanoflann measures in float; search a slightly larger radius and decide with Dist2.
float SearchRadius2(double eps2) {
    const float r2 = float(eps2 * (1.0 + 1e-5));
    return std::max(std::nextafter(r2, std::numeric_limits<float>::infinity()),
                    std::numeric_limits<float>::denorm_min());
}

struct CountNeighbours {
    const float* xyz;
    const float* query;
    double eps2;
    float radius2;
    int target;
    int count = 0;
    std::size_t size() const { return std::size_t(count); }
    bool full() const { return true; }
    float worstDist() const { return radius2; }
    bool addPoint(float, std::uint32_t i) {
        if (Dist2(query, xyz + 3 * std::size_t(i)) <= eps2) ++count;
        return count < target;  // false stops the search
    }
};

struct CollectNeighbours {
    const float* xyz;
    const float* query;
    double eps2;
    float radius2;
    std::vector<std::uint32_t>* out;
    std::size_t size() const { return out->size(); }
    bool full() const { return true; }
    float worstDist() const { return radius2; }
    bool addPoint(float, std::uint32_t i) {
        if (Dist2(query, xyz + 3 * std::size_t(i)) <= eps2) out->push_back(i);
        return true;
    }
};

int KdTreeDbscan(Buffers& b, double eps, int min_samples) {
    const int m = int(b.position.size());
    const CloudAdaptor cloud{b.xyz.data(), std::size_t(m)};
    const KdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
    const nanoflann::SearchParams params(32, 0.0f, false);
    const double eps2 = eps * eps;
    const float radius2 = SearchRadius2(eps2);

    b.core.assign(m, 0);
    for (int g = 0; g < m; ++g) {
        if (min_samples <= 1) {
            b.core[g] = 1;
            continue;
        }
        CountNeighbours counter{b.xyz.data(), &b.xyz[3 * std::size_t(g)], eps2, radius2,
                                min_samples};
        tree.findNeighbors(counter, counter.query, params);
        b.core[g] = counter.count >= min_samples ? 1 : 0;
    }

    b.label.assign(m, -1);
    int clusters = 0;
    for (int g = 0; g < m; ++g) {
        if (!b.core[g] || b.label[g] >= 0) continue;
        b.label[g] = clusters;
        b.stack.assign(1, g);
        while (!b.stack.empty()) {
            const int q = b.stack.back();
            b.stack.pop_back();
            b.hits.clear();
            CollectNeighbours collect{b.xyz.data(), &b.xyz[3 * std::size_t(q)], eps2, radius2,
                                      &b.hits};
            tree.findNeighbors(collect, collect.query, params);
            for (const std::uint32_t v : b.hits) {
                if (b.label[v] >= 0) continue;
                b.label[v] = clusters;  // a border point keeps the first cluster reaching it
                if (b.core[v]) b.stack.push_back(int(v));
            }
        }
        ++clusters;
    }
    return clusters;
}

}  // namespace

int Dbscan(const PointsView& points, const std::vector<int>& indices, const DbscanConfig& config,
           std::vector<int>* labels, DbscanWorkspace* workspace, std::vector<std::uint8_t>* core) {
    if (!(std::isfinite(config.eps) && config.eps > 0.0)) {
        throw std::invalid_argument("Dbscan: eps must be finite and positive, got " +
                                    std::to_string(config.eps));
    }
    if (config.min_samples < 1) {
        throw std::invalid_argument("Dbscan: min_samples must be >= 1, got " +
                                    std::to_string(config.min_samples));
    }
    if (labels == nullptr) throw std::invalid_argument("Dbscan: labels is null");

    DbscanWorkspace local;
    Buffers& b = workspace != nullptr ? workspace->buffers() : local.buffers();
    const int n = int(indices.size());
    const Eigen::Index cols = points.cols();
    b.xyz.clear();
    b.position.clear();
    for (int i = 0; i < n; ++i) {
        const int index = indices[i];
        if (index < 0 || index >= cols) {
            throw std::invalid_argument("Dbscan: index " + std::to_string(index) +
                                        " out of range for " + std::to_string(cols) + " points");
        }
        const auto p = points.col(index);
        if (!p.allFinite()) continue;
        b.xyz.insert(b.xyz.end(), {p.x(), p.y(), p.z()});
        b.position.push_back(i);
    }

    labels->assign(n, -1);
    if (core != nullptr) core->assign(n, 0);
    if (b.position.empty()) return 0;

    int clusters = 0;
    const bool gridded = config.algorithm == DbscanConfig::Algorithm::kGrid &&
                         GridDbscan(b, config.eps, config.min_samples, &clusters);
    if (!gridded) clusters = KdTreeDbscan(b, config.eps, config.min_samples);

    for (std::size_t g = 0; g < b.position.size(); ++g) {
        (*labels)[b.position[g]] = b.label[g];
        if (core != nullptr) (*core)[b.position[g]] = b.core[g];
    }
    return clusters;
}

DbscanConfig DbscanConfig::AtDepth(double depth) const {
    DbscanConfig out = *this;
    if (!(reference_depth > 0.0) || !(depth > reference_depth)) return out;
    const double ratio = reference_depth / depth;
    const double scaled = std::round(min_samples * ratio * ratio);
    out.min_samples = std::min(min_samples, std::max(std::max(1, min_samples_far), int(scaled)));
    return out;
}

DbscanConfig DbscanConfig::AtScanPoints(int64_t scan_points) const {
    DbscanConfig out = *this;
    if (reference_scan_points <= 0 || scan_points >= reference_scan_points) return out;
    const double share = double(std::max<int64_t>(scan_points, 0)) / reference_scan_points;
    const double scaled = std::round(min_samples * share);
    out.min_samples = std::min(min_samples, std::max(std::max(1, min_samples_far), int(scaled)));
    return out;
}

std::vector<int> Dbscan(const PointsView& points, const DbscanConfig& config) {
    std::vector<int> indices(points.cols());
    std::iota(indices.begin(), indices.end(), 0);
    std::vector<int> labels;
    Dbscan(points, indices, config, &labels);
    return labels;
}

}  // namespace frustum3d
