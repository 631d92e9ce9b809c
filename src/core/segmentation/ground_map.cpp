#include "frustum3d/core/segmentation/ground_map.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "ground_internal.hpp"

namespace frustum3d {
namespace {

// Least-squares plane (smallest principal axis) through the selected window points (x, y, z
// relative to the cell's centre, then the height above the frame plane); false for fewer than 3
// points or a degenerate set.
template <typename Select>
bool FitPlane(const std::vector<Eigen::Vector4d>& window, Select selected, Eigen::Vector3d* normal,
              Eigen::Vector3d* mean, int* count) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
    int n = 0;
    for (const Eigen::Vector4d& p : window) {
        if (!selected(p)) continue;
        const Eigen::Vector3d q = p.head<3>();
        sum += q;
        outer.selfadjointView<Eigen::Lower>().rankUpdate(q);
        ++n;
    }
    *count = n;
    // The solver reads the lower half, which is all that rankUpdate fills.
    return detail::PlaneFromMoments(n, sum, outer, true, normal, mean);
}

}  // namespace

void GroundMap::Fit(const PointsView& points, const GroundPlane& frame_plane,
                    const GroundConfig& config) {
    CheckGroundConfig(config);
    const GroundConfig::Local& c = config.local;
    frame_ = frame_plane;
    cells_.clear();
    side_ = 0;
    fitted_ = 0;
    if (config.method != GroundConfig::Method::kLocal || !frame_plane.valid) return;
    cell_size_ = c.cell_size;
    range_ = c.range;
    side_ = std::max(1, int(std::ceil(2.0 * range_ / cell_size_)));
    const size_t num_cells = size_t(side_) * size_t(side_);
    cells_.assign(num_cells, Cell{});

    // The candidates bucketed by cell (a counting sort); heights_ holds each candidate's height
    // above the frame plane.
    const Eigen::Index n = points.cols();
    heights_.resize(size_t(n));
    bucket_start_.assign(num_cells + 1, 0);
    const double nx = frame_plane.normal.x(), ny = frame_plane.normal.y();
    const double nz = frame_plane.normal.z(), offset = frame_plane.offset;
    fill_.resize(size_t(n));  // each point's cell first, -1 for none
    for (Eigen::Index k = 0; k < n; ++k) {
        const double x = points(0, k), y = points(1, k), z = points(2, k);
        const double h = nx * x + ny * y + nz * z + offset;
        const double u = std::floor((x + range_) / cell_size_);
        const double v = std::floor((y + range_) / cell_size_);
        // NaN fails every comparison: a non-finite point is in no cell.
        const bool in =
            std::abs(h) <= c.max_offset && u >= 0.0 && v >= 0.0 && u < side_ && v < side_;
        const int cell = in ? int(u) * side_ + int(v) : -1;
        fill_[size_t(k)] = cell;
        if (in) {
            heights_[size_t(k)] = h;
            ++bucket_start_[size_t(cell) + 1];
        }
    }
    for (size_t b = 0; b < num_cells; ++b) bucket_start_[b + 1] += bucket_start_[b];
    bucket_points_.resize(size_t(bucket_start_[num_cells]));
    next_.assign(bucket_start_.begin(), bucket_start_.end() - 1);  // the fill positions
    for (Eigen::Index k = 0; k < n; ++k) {
        const int cell = fill_[size_t(k)];
        if (cell >= 0) bucket_points_[size_t(next_[size_t(cell)]++)] = int(k);
    }

    for (int i = 0; i < side_; ++i) {
        for (int j = 0; j < side_; ++j) FitCell(points, i, j, c);
    }
}

void GroundMap::FitCell(const PointsView& points, int i, int j, const GroundConfig::Local& c) {
    const double cx = -range_ + (i + 0.5) * cell_size_;
    const double cy = -range_ + (j + 0.5) * cell_size_;
    const Eigen::Vector3d shift(cx, cy, frame_.HeightAt(cx, cy));
    // The window's points, compact and relative to the cell's centre; dense cells are thinned
    // evenly (the ground needs a few hundred points).
    window_.clear();
    for (int a = std::max(0, i - c.window); a <= std::min(side_ - 1, i + c.window); ++a) {
        for (int b = std::max(0, j - c.window); b <= std::min(side_ - 1, j + c.window); ++b) {
            const size_t cell = size_t(a) * size_t(side_) + size_t(b);
            const int begin = bucket_start_[cell], count = bucket_start_[cell + 1] - begin;
            const int stride = (count + c.max_cell_points - 1) / c.max_cell_points;
            for (int k = 0; k < count; k += stride) {
                const int index = bucket_points_[size_t(begin + k)];
                const Eigen::Vector3d q = points.col(index).cast<double>() - shift;
                window_.emplace_back(q.x(), q.y(), q.z(), heights_[size_t(index)]);
            }
        }
    }
    if (int(window_.size()) < c.min_points) return;
    // The seed height: the mean of the lowest points (the lowest point representative).
    scratch_.clear();
    for (const Eigen::Vector4d& p : window_) scratch_.push_back(p.w());
    const size_t lowest = std::min(scratch_.size(), size_t(c.lowest_points));
    std::nth_element(scratch_.begin(), scratch_.begin() + std::ptrdiff_t(lowest - 1),
                     scratch_.end());
    double seed_height = 0.0;
    for (size_t k = 0; k < lowest; ++k) seed_height += scratch_[k];
    seed_height = seed_height / double(lowest) + c.seed_band;

    Eigen::Vector3d normal, mean;
    int count = 0;
    bool ok = FitPlane(
        window_, [&](const Eigen::Vector4d& p) { return p.w() < seed_height; }, &normal, &mean,
        &count);
    for (int r = 0; ok && r < c.refine_iterations; ++r) {
        const Eigen::Vector3d n_r = normal, m_r = mean;
        ok = FitPlane(
            window_,
            [&](const Eigen::Vector4d& p) {
                return n_r.dot(p.head<3>() - m_r) < c.fit_band;  // below counts: the lowest layer
            },
            &normal, &mean, &count);
    }
    const double min_cos = std::cos(c.max_normal_angle_deg * std::numbers::pi / 180.0);
    if (!ok || count < c.min_points || normal.z() < min_cos) return;
    Cell& cell = cells_[size_t(i) * size_t(side_) + size_t(j)];
    cell.slope_x = -normal.x() / normal.z();
    cell.slope_y = -normal.y() / normal.z();
    // The plane's height at the cell's centre (the origin of the window's coordinates).
    cell.height = shift.z() + mean.z() - cell.slope_x * mean.x() - cell.slope_y * mean.y();
    cell.fitted = std::isfinite(cell.height);
    fitted_ += cell.fitted ? 1 : 0;
}

double GroundMap::CellHeightAt(int i, int j, double x, double y) const {
    if (i >= 0 && j >= 0 && i < side_ && j < side_) {
        const Cell& cell = cells_[size_t(i) * size_t(side_) + size_t(j)];
        if (cell.fitted) {
            const double cx = -range_ + (i + 0.5) * cell_size_;
            const double cy = -range_ + (j + 0.5) * cell_size_;
            return cell.height + cell.slope_x * (x - cx) + cell.slope_y * (y - cy);
        }
    }
    return frame_.HeightAt(x, y);
}

double GroundMap::HeightAt(double x, double y) const {
    if (side_ == 0 || !frame_.valid) return frame_.HeightAt(x, y);
    if (!std::isfinite(x) || !std::isfinite(y)) return std::nan("");
    // Cell coordinates of the point relative to the cell centres.
    const double u = (x + range_) / cell_size_ - 0.5, v = (y + range_) / cell_size_ - 0.5;
    if (u < -1.0 || v < -1.0 || u > side_ || v > side_) return frame_.HeightAt(x, y);
    const int i = int(std::floor(u)), j = int(std::floor(v));
    const double tu = u - i, tv = v - j;
    return (1.0 - tu) *
               ((1.0 - tv) * CellHeightAt(i, j, x, y) + tv * CellHeightAt(i, j + 1, x, y)) +
           tu * ((1.0 - tv) * CellHeightAt(i + 1, j, x, y) + tv * CellHeightAt(i + 1, j + 1, x, y));
}

GroundPlane GroundMap::PlaneAt(double x, double y) const {
    if (side_ == 0) return frame_;
    GroundPlane plane = frame_;
    const double height = HeightAt(x, y);
    plane.normal = Eigen::Vector3d::UnitZ();
    plane.offset = -height;
    plane.valid = frame_.valid && std::isfinite(height);
    return plane;
}

void RemoveGround(const PointsView& points, const std::vector<int>& indices, const GroundMap& map,
                  const GroundConfig& config, std::vector<int>* kept) {
    if (map.fitted_cells() == 0 || config.method != GroundConfig::Method::kLocal) {
        RemoveGround(points, indices, map.frame_plane(), config, kept);
        return;
    }
    detail::CheckRemovalInput(points, indices, kept);
    detail::KeepAboveBand(
        points, indices, config.inlier_distance,
        [&](const auto& p) { return double(p.z()) - map.HeightAt(p.x(), p.y()); }, kept);
}

}  // namespace frustum3d
