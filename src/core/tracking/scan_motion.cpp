#include "frustum3d/core/tracking/scan_motion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <unordered_set>

namespace frustum3d {

IndexedCloud::IndexedCloud(Points points, double age, double bucket)
    : points_(std::move(points)), age_(age), bucket_(bucket) {
    if (!(bucket > 0.0) || !std::isfinite(bucket)) {
        throw std::invalid_argument("IndexedCloud: bucket must be a positive number of metres");
    }
    double x0 = std::numeric_limits<double>::infinity(), y0 = x0;
    double x1 = -x0, y1 = -x0;
    const Eigen::Index n = points_.cols();
    for (Eigen::Index i = 0; i < n; ++i) {
        if (!points_.col(i).allFinite()) continue;
        x0 = std::min(x0, double(points_(0, i)));
        x1 = std::max(x1, double(points_(0, i)));
        y0 = std::min(y0, double(points_(1, i)));
        y1 = std::max(y1, double(points_(1, i)));
    }
    if (!(x1 >= x0)) {  // no finite point
        points_.resize(3, 0);
        return;
    }
    origin_x_ = x0, origin_y_ = y0;
    // At most 4096 buckets a side: a far stray point makes buckets coarser, not the grid huge
    // (clamped as doubles: a range beyond an int's would not convert).
    nx_ = int(std::min(4095.0, (x1 - x0) / bucket_)) + 1;
    ny_ = int(std::min(4095.0, (y1 - y0) / bucket_)) + 1;
    bucket_ = std::max({bucket_, (x1 - x0) / (nx_ - 0.5), (y1 - y0) / (ny_ - 0.5)});
    std::vector<uint32_t> bucket_of(size_t(n), std::numeric_limits<uint32_t>::max());
    starts_.assign(size_t(nx_) * size_t(ny_) + 1, 0);
    for (Eigen::Index i = 0; i < n; ++i) {
        if (!points_.col(i).allFinite()) continue;
        const int bx = std::min(nx_ - 1, int((points_(0, i) - x0) / bucket_));
        const int by = std::min(ny_ - 1, int((points_(1, i) - y0) / bucket_));
        bucket_of[size_t(i)] = uint32_t(by) * uint32_t(nx_) + uint32_t(bx);
        ++starts_[bucket_of[size_t(i)] + 1];
    }
    for (size_t b = 1; b < starts_.size(); ++b) starts_[b] += starts_[b - 1];
    // The points themselves are stored grouped by bucket, so that a window's visit reads memory
    // in order (non-finite points are dropped).
    std::vector<uint32_t> fill(starts_.begin(), starts_.end() - 1);
    Points sorted(3, Eigen::Index(starts_.back()));
    for (Eigen::Index i = 0; i < n; ++i) {
        if (bucket_of[size_t(i)] != std::numeric_limits<uint32_t>::max()) {
            sorted.col(Eigen::Index(fill[bucket_of[size_t(i)]]++)) = points_.col(i);
        }
    }
    points_ = std::move(sorted);
}

namespace {

/// The object's points in BEV and the height band they come from.
struct ObjectPoints {
    std::vector<Eigen::Vector2f> all;     ///< at most max_points
    std::vector<Eigen::Vector2f> coarse;  ///< at most a third of them, for the wide search
    double z0 = 0.0, z1 = 0.0;            ///< the band above the ground [m]
    double x0 = 0.0, y0 = 0.0, x1 = 0.0, y1 = 0.0;  ///< BEV bounds of `all` [m]
};

std::vector<Eigen::Vector2f> EvenSubsample(const std::vector<Eigen::Vector2f>& points, int max) {
    if (int(points.size()) <= max) return points;
    std::vector<Eigen::Vector2f> kept;
    kept.reserve(size_t(max));
    for (int k = 0; k < max; ++k) kept.push_back(points[size_t(k) * points.size() / size_t(max)]);
    return kept;
}

/// The first point of every BEV voxel of side `voxel` (0: all points), in input order.
std::vector<Eigen::Vector2f> VoxelSubsample(const std::vector<Eigen::Vector2f>& points,
                                            double voxel) {
    if (!(voxel > 0.0)) return points;
    std::unordered_set<uint64_t> taken;
    std::vector<Eigen::Vector2f> kept;
    for (const Eigen::Vector2f& q : points) {
        const auto ix = uint64_t(int64_t(std::floor(q.x() / voxel)) + (int64_t(1) << 31));
        const auto iy = uint64_t(int64_t(std::floor(q.y() / voxel)) + (int64_t(1) << 31));
        if (taken.insert((ix << 32) | (iy & 0xFFFFFFFFu)).second) kept.push_back(q);
    }
    return kept;
}

/// The heights of the box's points that are matched.
HeightBand ObjectBand(const Box3D& box, const ScanMotionConfig& config, double ground_height) {
    // The band starts above the ground, when that is above the box's bottom: a box whose bottom
    // lies below the road takes in the road's scan rings, which are circles around the sensor and
    // so match best when moving with it (a parked truck read at the ego's 10 m/s). A plane far
    // above the bottom (a road falling away, a poor fit) lifts it by max_ground_lift at most.
    double ground = box.Bottom();
    if (std::isfinite(ground_height) && ground_height > ground) {
        ground = std::min(ground_height, ground + config.max_ground_lift);
    }
    HeightBand band;
    band.z0 = ground + config.ground_clearance;
    // Only a top below the sensor (the LiDAR frame's origin) is seen from above.
    band.z1 = config.top_clearance > 0.0 && box.Top() < 0.0
                  ? std::max(band.z0 + kMinScanBand, box.Top() - config.top_clearance)
                  : box.Top() + config.box_margin;
    return band;
}

ObjectPoints GatherObject(const IndexedCloud& current, const Box3D& box,
                          const ScanMotionConfig& config, double ground_height) {
    ObjectPoints object;
    const HeightBand band = ObjectBand(box, config, ground_height);
    object.z0 = band.z0;
    object.z1 = band.z1;
    const double c = std::cos(box.yaw), s = std::sin(box.yaw);
    const double half_l = 0.5 * box.l + config.box_margin, half_w = 0.5 * box.w + config.box_margin;
    const double reach = std::hypot(half_l, half_w);
    const double cx = box.center.x(), cy = box.center.y();
    std::vector<Eigen::Vector2f> inside;
    const Points& p = current.points();
    current.ForEachNear(cx - reach, cy - reach, cx + reach, cy + reach, [&](uint32_t i) {
        const double z = p(2, i);
        if (z < object.z0 || z > object.z1) return;
        const double dx = p(0, i) - cx, dy = p(1, i) - cy;
        if (std::abs(c * dx + s * dy) > half_l || std::abs(-s * dx + c * dy) > half_w) return;
        inside.emplace_back(p(0, i), p(1, i));
    });
    // One point per voxel first: near the sensor a car's side holds most of its points, and
    // sliding along the side changes their match little, so the ends, which fix the motion,
    // must weigh by their area, not by their point count.
    // A pedestrian's voxels are finer: the voxel is at most a twentieth of the box's length.
    const double voxel = std::min(config.voxel, std::max(box.l, box.w) / 20.0);
    object.all = EvenSubsample(VoxelSubsample(inside, voxel), config.max_points);
    object.coarse = EvenSubsample(object.all, std::max(config.min_points, config.max_points / 3));
    if (object.all.empty()) return object;
    object.x0 = object.x1 = object.all[0].x();
    object.y0 = object.y1 = object.all[0].y();
    for (const Eigen::Vector2f& q : object.all) {
        object.x0 = std::min(object.x0, double(q.x()));
        object.x1 = std::max(object.x1, double(q.x()));
        object.y0 = std::min(object.y0, double(q.y()));
        object.y1 = std::max(object.y1, double(q.y()));
    }
    return object;
}

/// The largest match grid's side [cells]: 102 m at the default cell.
constexpr int kMaxGridSide = 1024;

/// A past scan's match over a window: per cell 1 - d^2 / r^2 for the distance d to the nearest
/// past point (0 beyond r), so that a point's match is one bilinear read.
class MatchGrid {
  public:
    /// The points of `cloud` in the band [z0, z1] within the window [x0, x1] x [y0, y1].
    void Build(const IndexedCloud& cloud, double x0, double y0, double x1, double y1, double z0,
               double z1, const ScanMotionConfig& config) {
        cell_ = config.cell;
        inv_cell_ = 1.0 / cell_;
        r2_ = config.match_radius * config.match_radius;
        x0_ = x0, y0_ = y0;
        // At most kMaxGridSide cells a side (the search's windows stay well inside it).
        nx_ = int(std::clamp(std::ceil((x1 - x0) / cell_), 1.0, double(kMaxGridSide - 1))) + 1;
        ny_ = int(std::clamp(std::ceil((y1 - y0) / cell_), 1.0, double(kMaxGridSide - 1))) + 1;
        match_.assign(size_t(nx_) * size_t(ny_), float(r2_));
        const int reach = int(std::ceil(config.match_radius / cell_));
        thread_local std::vector<double> dx2;
        dx2.resize(size_t(2 * reach + 1));
        const Points& p = cloud.points();
        const double r = config.match_radius;
        cloud.ForEachNear(x0 - r, y0 - r, x1 + r, y1 + r, [&](uint32_t i) {
            const double z = p(2, i);
            if (z < z0 || z > z1) return;
            const double px = p(0, i), py = p(1, i);
            const int gx = int(std::lround((px - x0_) / cell_));
            const int gy = int(std::lround((py - y0_) / cell_));
            const int xx0 = std::max(0, gx - reach), xx1 = std::min(nx_ - 1, gx + reach);
            if (xx0 > xx1) return;
            // The columns' squared offsets once per point, not once per row.
            for (int xx = xx0; xx <= xx1; ++xx) {
                const double dx = x0_ + xx * cell_ - px;
                dx2[size_t(xx - xx0)] = dx * dx;
            }
            for (int yy = std::max(0, gy - reach); yy <= std::min(ny_ - 1, gy + reach); ++yy) {
                const double dy = y0_ + yy * cell_ - py;
                const double dy2 = dy * dy;
                float* row = match_.data() + size_t(yy) * size_t(nx_) + size_t(xx0);
                for (int k = 0; k <= xx1 - xx0; ++k) {
                    row[k] = std::min(row[k], float(dx2[size_t(k)] + dy2));
                }
            }
        });
        // Each cell's match, so that a point's is one bilinear read.
        const float inv_r2 = float(1.0 / r2_);
        for (float& v : match_) v = std::max(0.0f, 1.0f - v * inv_r2);
    }

    /// The mean match of `points` shifted by (-dx, -dy): bilinear in the cells' matches.
    double MeanMatch(const std::vector<Eigen::Vector2f>& points, double dx, double dy) const {
        const float ox = float((x0_ + dx) * inv_cell_), oy = float((y0_ + dy) * inv_cell_);
        const float inv_cell = float(inv_cell_);
        const float max_x = float(nx_ - 1), max_y = float(ny_ - 1);
        float sum = 0.0f;
        for (const Eigen::Vector2f& q : points) {
            const float gx = q.x() * inv_cell - ox, gy = q.y() * inv_cell - oy;
            if (!(gx >= 0.0f && gy >= 0.0f && gx < max_x && gy < max_y)) continue;
            const int ix = int(gx), iy = int(gy);
            const float fx = gx - float(ix), fy = gy - float(iy);
            const float* row = match_.data() + size_t(iy) * size_t(nx_) + size_t(ix);
            sum += (1.0f - fy) * ((1.0f - fx) * row[0] + fx * row[1]) +
                   fy * ((1.0f - fx) * row[nx_] + fx * row[nx_ + 1]);
        }
        return points.empty() ? 0.0 : double(sum) / double(points.size());
    }

    /// `out` becomes this grid with each cell's match replaced by the largest within `radius`
    /// cells (a square): MeanMatch on it bounds the match of any shift that moves the reads by
    /// at most radius - 1 cells (the bilinear reads' four cells all lie within reach).
    void Dilate(int radius, MatchGrid* out) const {
        *out = *this;
        std::vector<float>& rows = out->match_;
        // Per thread, so that the line keeps its capacity from box to box.
        thread_local std::vector<float> line;
        line.resize(size_t(std::max(nx_, ny_)));
        // Rows, then columns: the square's maximum is the maximum of the rows' maxima.
        for (int y = 0; y < ny_; ++y) {
            float* row = rows.data() + size_t(y) * size_t(nx_);
            std::copy(row, row + nx_, line.begin());
            for (int x = 0; x < nx_; ++x) {
                float m = line[size_t(x)];
                for (int k = std::max(0, x - radius); k <= std::min(nx_ - 1, x + radius); ++k) {
                    m = std::max(m, line[size_t(k)]);
                }
                row[x] = m;
            }
        }
        for (int x = 0; x < nx_; ++x) {
            for (int y = 0; y < ny_; ++y)
                line[size_t(y)] = rows[size_t(y) * size_t(nx_) + size_t(x)];
            for (int y = 0; y < ny_; ++y) {
                float m = line[size_t(y)];
                for (int k = std::max(0, y - radius); k <= std::min(ny_ - 1, y + radius); ++k) {
                    m = std::max(m, line[size_t(k)]);
                }
                rows[size_t(y) * size_t(nx_) + size_t(x)] = m;
            }
        }
    }

    /// MeanMatch with the reads clamped into the grid rather than left out: on a dilated grid,
    /// an upper bound of MeanMatch for every shift near (dx, dy), including those whose reads
    /// fall inside where this one's fall outside.
    double ClampedMeanMatch(const std::vector<Eigen::Vector2f>& points, double dx,
                            double dy) const {
        const float ox = float((x0_ + dx) * inv_cell_), oy = float((y0_ + dy) * inv_cell_);
        const float inv_cell = float(inv_cell_);
        const float max_x = std::nextafter(float(nx_ - 1), 0.0f);
        const float max_y = std::nextafter(float(ny_ - 1), 0.0f);
        float sum = 0.0f;
        for (const Eigen::Vector2f& q : points) {
            const float gx = std::clamp(q.x() * inv_cell - ox, 0.0f, max_x);
            const float gy = std::clamp(q.y() * inv_cell - oy, 0.0f, max_y);
            const int ix = int(gx), iy = int(gy);
            const float* row = match_.data() + size_t(iy) * size_t(nx_) + size_t(ix);
            // The largest of the four: a bound whatever the weights' rounding.
            sum += std::max(std::max(row[0], row[1]), std::max(row[nx_], row[nx_ + 1]));
        }
        return points.empty() ? 0.0 : double(sum) / double(points.size());
    }

  private:
    double cell_ = 0.1, inv_cell_ = 10.0, r2_ = 0.09, x0_ = 0.0, y0_ = 0.0;
    int nx_ = 0, ny_ = 0;
    std::vector<float> match_;  ///< per cell: first the squared distance, then the match
};

/// The grid of `cloud` covering the object displaced back by v x age, +- `slack` [m].
void BuildAround(const IndexedCloud& cloud, const ObjectPoints& object, const Eigen::Vector2d& v,
                 double slack, const ScanMotionConfig& config, MatchGrid* grid) {
    const double dx = v.x() * cloud.age(), dy = v.y() * cloud.age();
    grid->Build(cloud, object.x0 - dx - slack, object.y0 - dy - slack, object.x1 - dx + slack,
                object.y1 - dy + slack, object.z0, object.z1, config);
}

/// The wide search's step over displacements up to `reach`: the cell, coarser for an old newest
/// scan (at most 61 steps across, never beyond the match radius, within which a point still
/// matches).
double WideStep(double reach, const ScanMotionConfig& config) {
    return std::clamp(reach / 30.0, config.cell, config.match_radius);
}

struct Candidate {
    Eigen::Vector2d velocity = Eigen::Vector2d::Zero();
    double match = 0.0;
};

/// A candidate of the wide search, with its place in the search's row-major scan of the lattice
/// (ties go to the earlier).
struct Scanned {
    Candidate candidate;
    int order = 0;
};

/// The best candidate not near one kept, again and again (the earlier of equal matches): what a
/// scan of them sorted by match would keep, without the sort.
std::vector<Candidate> KeepApart(const std::vector<Scanned>& all, int count, double apart) {
    std::vector<Candidate> kept;
    while (int(kept.size()) < count) {
        const Scanned* best = nullptr;
        for (const Scanned& s : all) {
            if (best != nullptr &&
                !(s.candidate.match > best->candidate.match ||
                  (s.candidate.match == best->candidate.match && s.order < best->order))) {
                continue;
            }
            const bool near = std::any_of(kept.begin(), kept.end(), [&](const Candidate& k) {
                return (k.velocity - s.candidate.velocity).norm() < apart;
            });
            if (!near) best = &s;
        }
        if (best == nullptr) break;
        kept.push_back(best->candidate);
    }
    return kept;
}

/// Displacements of the wide search's lattice taken together: the bound is an upper bound of
/// every one's match.
struct LatticeBlock {
    double bound = 0.0;
    int ix0 = 0, ix1 = 0, iy0 = 0, iy1 = 0;  ///< lattice indices, inclusive
};

/// The wide search's lattice points (indices within +-steps, displacements within the reach)
/// in blocks of kBlock x kBlock, each with a bound from `dilated`; blocks that hold no point, or
/// (unless keep_all) bound nothing above 0, are left out. Sorted by bound, largest first.
std::vector<LatticeBlock> BoundedBlocks(const MatchGrid& dilated, const ObjectPoints& object,
                                        int steps, double step, double reach, bool keep_all) {
    constexpr int kBlock = 4;
    std::vector<LatticeBlock> blocks;
    const auto nearest = [](int i0, int i1) { return i0 > 0 ? i0 : i1 < 0 ? -i1 : 0; };
    for (int iy0 = -steps; iy0 <= steps; iy0 += kBlock) {
        for (int ix0 = -steps; ix0 <= steps; ix0 += kBlock) {
            LatticeBlock b{0.0, ix0, std::min(steps, ix0 + kBlock - 1), iy0,
                           std::min(steps, iy0 + kBlock - 1)};
            const double closest = step * std::hypot(nearest(b.ix0, b.ix1), nearest(b.iy0, b.iy1));
            if (closest > reach + 0.5 * step) continue;
            b.bound = dilated.ClampedMeanMatch(object.coarse, 0.5 * step * (b.ix0 + b.ix1),
                                               0.5 * step * (b.iy0 + b.iy1));
            if (b.bound > 0.0 || keep_all) blocks.push_back(b);
        }
    }
    std::stable_sort(
        blocks.begin(), blocks.end(),
        [](const LatticeBlock& a, const LatticeBlock& b) { return a.bound > b.bound; });
    return blocks;
}

/// The newest scan's best displacements (at least 0.5 m apart), as velocities: the best matches
/// of the displacements on a lattice of the wide step within the reach. Branch and bound, exact:
/// the lattice's blocks are searched in the order of their bound, and the search stops once the
/// candidates kept match better than any block left could.
std::vector<Candidate> WideSearch(const IndexedCloud& newest, const ObjectPoints& object,
                                  double max_speed, const ScanMotionConfig& config) {
    const double reach = max_speed * newest.age();
    thread_local MatchGrid grid, dilated;
    BuildAround(newest, object, Eigen::Vector2d::Zero(), reach + config.cell, config, &grid);
    const double step = WideStep(reach, config);
    const int steps = int(std::ceil(reach / step));
    const int side = 2 * steps + 1;
    // A block's shifts lie within 1.5 steps of its centre: reads within that plus two cells.
    grid.Dilate(int(std::ceil(1.5 * step / config.cell)) + 2, &dilated);
    const std::vector<LatticeBlock> blocks =
        BoundedBlocks(dilated, object, steps, step, reach, config.exhaustive_wide_search);
    const double apart = 0.5 / newest.age();
    // Below this the bound's float sum may round under the match it bounds.
    constexpr double kBoundSlack = 1e-4;
    std::vector<Scanned> all;
    for (size_t b = 0; b < blocks.size(); ++b) {
        if (!config.exhaustive_wide_search && b > 0 && ((b & (b - 1)) == 0 || b % 16 == 0)) {
            const std::vector<Candidate> kept = KeepApart(all, config.candidates, apart);
            if (int(kept.size()) == config.candidates &&
                kept.back().match > blocks[b].bound + kBoundSlack) {
                break;
            }
        }
        const LatticeBlock& block = blocks[b];
        for (int iy = block.iy0; iy <= block.iy1; ++iy) {
            for (int ix = block.ix0; ix <= block.ix1; ++ix) {
                const double dx = ix * step, dy = iy * step;
                if (std::hypot(dx, dy) > reach + 0.5 * step) continue;
                const double match = grid.MeanMatch(object.coarse, dx, dy);
                if (match > 0.0) {
                    all.push_back({{Eigen::Vector2d(dx, dy) / newest.age(), match},
                                   (iy + steps) * side + (ix + steps)});
                }
            }
        }
    }
    return KeepApart(all, config.candidates, apart);
}

/// One candidate refined through the scans (newest first): at each, a grid search around the
/// velocity so far, as fine as the scan's baseline allows, of the summed match of the scans up to
/// it. Returns the velocity and its mean match over every scan.
Candidate Refine(const std::vector<const IndexedCloud*>& scans, const ObjectPoints& object,
                 Candidate start, double max_speed, const ScanMotionConfig& config) {
    thread_local std::vector<MatchGrid> grids;
    thread_local std::vector<double> lattice_sums;
    grids.resize(std::max(grids.size(), scans.size()));
    Eigen::Vector2d v = start.velocity;
    double total = 0.0;  // the summed match of the scans so far at v
    // [m/s], of the wide search
    double uncertainty = std::min(
        2.0 * max_speed, 1.5 * WideStep(max_speed * scans[0]->age(), config) / scans[0]->age());
    for (size_t k = 0; k < scans.size(); ++k) {
        const double age = scans[k]->age();
        BuildAround(*scans[k], object, v, uncertainty * age + config.cell, config, &grids[k]);
        const double step = std::max(0.5 * config.cell / age, uncertainty / 8.0);
        const int n = int(std::ceil(uncertainty / step));
        auto sum_at = [&](const Eigen::Vector2d& u) {
            double sum = 0.0;
            for (size_t j = 0; j <= k; ++j) {
                sum += grids[j].MeanMatch(object.all, u.x() * scans[j]->age(),
                                          u.y() * scans[j]->age());
            }
            return sum;
        };
        // Hill climbing on the lattice of `step` within n steps of v: to the best of the eight
        // neighbours while one is better: as good as the exhaustive lattice (17 x 17 sums) on
        // PandaSet, for less (docs/ACCURACY.md). Neighbourhoods of successive moves overlap, so
        // each lattice point's sum is kept once computed.
        const int side = 2 * n + 1;
        lattice_sums.assign(size_t(side) * size_t(side), std::numeric_limits<double>::quiet_NaN());
        auto sum_on_lattice = [&](const Eigen::Vector2i& c) {
            double& kept = lattice_sums[size_t(c.y() + n) * size_t(side) + size_t(c.x() + n)];
            if (std::isnan(kept)) kept = sum_at(v + step * c.cast<double>());
            return kept;
        };
        Eigen::Vector2i at(0, 0);
        double best_sum = sum_on_lattice(at);
        for (int moves = 0; moves < 4 * n + 4; ++moves) {
            Eigen::Vector2i next = at;
            double next_sum = best_sum;
            for (int dy = -1; dy <= 1; ++dy) {
                for (int dx = -1; dx <= 1; ++dx) {
                    const Eigen::Vector2i c = at + Eigen::Vector2i(dx, dy);
                    if ((dx == 0 && dy == 0) || std::abs(c.x()) > n || std::abs(c.y()) > n) {
                        continue;
                    }
                    const double sum = sum_on_lattice(c);
                    if (sum > next_sum) next_sum = sum, next = c;
                }
            }
            if (next == at) break;
            at = next;
            best_sum = next_sum;
        }
        const Eigen::Vector2d best = v + step * at.cast<double>();
        v = best;
        total = best_sum;
        uncertainty = std::min(2.0 * max_speed, 2.0 * step);
    }
    // The last stage's sum is over every scan.
    return {v, total / double(scans.size())};
}

/// The object's mean match over the scans moving at `v`.
double MatchAt(const std::vector<const IndexedCloud*>& scans, const ObjectPoints& object,
               const Eigen::Vector2d& v, const ScanMotionConfig& config) {
    double total = 0.0;
    MatchGrid grid;
    for (const IndexedCloud* scan : scans) {
        BuildAround(*scan, object, v, config.cell, config, &grid);
        total += grid.MeanMatch(object.all, v.x() * scan->age(), v.y() * scan->age());
    }
    return total / double(scans.size());
}

void Validate(const ScanMotionConfig& c, double max_speed) {
    const bool ok = c.match_radius > 0.0 && std::isfinite(c.match_radius) && c.cell > 0.0 &&
                    c.cell <= c.match_radius && std::isfinite(c.ground_clearance) &&
                    c.box_margin >= 0.0 && std::isfinite(c.box_margin) && c.max_points >= 1 &&
                    c.min_points >= 1 && c.candidates >= 1 && c.min_match >= 0.0 &&
                    c.min_match <= 1.0 && c.still_margin >= 0.0 && c.still_margin <= 1.0 &&
                    c.min_age > 0.0 && c.max_newest_age >= c.min_age && c.max_ground_lift >= 0.0 &&
                    std::isfinite(c.max_ground_lift) && c.top_clearance >= 0.0 &&
                    std::isfinite(c.top_clearance);
    if (!ok) {
        throw std::invalid_argument(
            "ScanMotionConfig: match_radius and cell must be positive (cell <= match_radius), "
            "margins finite, point counts and candidates >= 1, min_match and still_margin in "
            "[0, 1], 0 < min_age <= max_newest_age, max_ground_lift and top_clearance "
            "finite and >= 0");
    }
    if (!(max_speed >= 0.0) || !std::isfinite(max_speed)) {
        throw std::invalid_argument(
            "EstimateScanMotion: max_speed must be a finite speed >= 0, got " +
            std::to_string(max_speed));
    }
}

}  // namespace

HeightBand ScanHeightBand(const std::vector<Box3D>& boxes,
                          const std::vector<double>& ground_heights,
                          const ScanMotionConfig& config) {
    if (!ground_heights.empty() && ground_heights.size() != boxes.size()) {
        throw std::invalid_argument("ScanHeightBand: one ground height per box, or none");
    }
    HeightBand band{std::numeric_limits<double>::infinity(),
                    -std::numeric_limits<double>::infinity()};
    const ScanMotionConfig without_top = [&] {
        ScanMotionConfig c = config;
        c.top_clearance = 0.0;
        return c;
    }();
    for (size_t i = 0; i < boxes.size(); ++i) {
        const Box3D& box = boxes[i];
        if (!std::isfinite(box.Bottom()) || !std::isfinite(box.Top())) continue;
        const double ground =
            ground_heights.empty() ? std::numeric_limits<double>::quiet_NaN() : ground_heights[i];
        // The band with the top clearance and without: the union holds either.
        for (const ScanMotionConfig* c : {&config, &without_top}) {
            const HeightBand b = ObjectBand(box, *c, ground);
            band.z0 = std::min(band.z0, b.z0);
            band.z1 = std::max(band.z1, b.z1);
        }
    }
    return band;
}

ScanMotion EstimateScanMotion(const IndexedCloud& current, const Box3D& box,
                              const std::vector<IndexedCloud>& past, double max_speed,
                              const ScanMotionConfig& config, double ground_height) {
    Validate(config, max_speed);
    ScanMotion result;
    const bool finite_box = box.center.allFinite() && std::isfinite(box.w) &&
                            std::isfinite(box.l) && std::isfinite(box.h) && std::isfinite(box.yaw);
    if (max_speed <= 0.0 || !finite_box) return result;
    std::vector<const IndexedCloud*> scans;
    for (const IndexedCloud& cloud : past) {
        if (cloud.age() >= config.min_age && std::isfinite(cloud.age())) scans.push_back(&cloud);
    }
    std::stable_sort(scans.begin(), scans.end(), [](const IndexedCloud* a, const IndexedCloud* b) {
        return a->age() < b->age();
    });
    if (scans.empty() || scans[0]->age() > config.max_newest_age) return result;
    const ObjectPoints object = GatherObject(current, box, config, ground_height);
    result.points = int(object.all.size());
    result.scans = int(scans.size());
    if (result.points < config.min_points) return result;
    Candidate best;
    for (const Candidate& start : WideSearch(*scans[0], object, max_speed, config)) {
        const Candidate refined = Refine(scans, object, start, max_speed, config);
        if (refined.match > best.match) best = refined;
    }
    result.still_match = MatchAt(scans, object, Eigen::Vector2d::Zero(), config);
    const bool still = result.still_match >= best.match - config.still_margin;
    if (still) best = {Eigen::Vector2d::Zero(), result.still_match};
    result.match = best.match;
    if (best.match >= config.min_match && best.match > 0.0) {
        result.known = true;
        result.velocity = best.velocity;
    }
    return result;
}

}  // namespace frustum3d
