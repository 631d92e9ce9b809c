#pragma once
// Local ground: where the ground is not one plane (a parking lot raised above the road, a ramp,
// a kerb line), one plane per frame leaves the ground under far objects in their frustums, or
// cuts their lower half away. The map fits a plane per bird's-eye-view cell, seeded from the
// lowest points near it (Zermas et al. 2017, "Fast segmentation of 3D point clouds"), and
// answers the ground's height anywhere by blending the four nearest cells' planes.

#include <vector>

#include "frustum3d/core/base/types.hpp"
#include "frustum3d/core/segmentation/ground.hpp"

namespace frustum3d {

class GroundMap {
  public:
    /// No cells: every query answers from an invalid frame plane (nothing is ground).
    GroundMap() = default;
    /// No cells: every query answers from `frame_plane` alone.
    explicit GroundMap(const GroundPlane& frame_plane) : frame_(frame_plane) {}

    /// Fits the cells of config.local on the finite points within config.local.max_offset of
    /// `frame_plane` (for GroundConfig::Method::kLocal and a valid frame plane; otherwise the
    /// map keeps no cells). Buffers are reused from fit to fit. Throws std::invalid_argument for
    /// an unusable configuration.
    void Fit(const PointsView& points, const GroundPlane& frame_plane, const GroundConfig& config);

    const GroundPlane& frame_plane() const { return frame_; }
    /// Cells whose plane was fitted.
    int fitted_cells() const { return fitted_; }

    /// The ground's z at (x, y) [m, LiDAR frame]: the bilinear blend of the four nearest cells'
    /// planes, the frame plane standing in for a cell without a fit or outside the map; NaN when
    /// the frame plane is invalid.
    double HeightAt(double x, double y) const;

    /// The ground to count heights from near (x, y): a level plane at HeightAt(x, y) when the
    /// map has cells, else the frame plane itself.
    GroundPlane PlaneAt(double x, double y) const;

  private:
    struct Cell {
        double height = 0.0;                  ///< z at the cell's centre [m]
        double slope_x = 0.0, slope_y = 0.0;  ///< dz/dx, dz/dy
        bool fitted = false;
    };
    double CellHeightAt(int i, int j, double x, double y) const;
    void FitCell(const PointsView& points, int i, int j, const GroundConfig::Local& config);

    GroundPlane frame_;
    std::vector<Cell> cells_;  ///< row-major, side_ x side_
    int side_ = 0;
    double cell_size_ = 1.0, range_ = 0.0;
    int fitted_ = 0;
    // Fit's buffers.
    std::vector<int> bucket_start_, bucket_points_, fill_, next_;
    std::vector<double> heights_, scratch_;
    std::vector<Eigen::Vector4d> window_;  ///< a cell's window: x, y, z from its centre; height
};

/// RemoveGround against the map: a point is ground when it is within config.inlier_distance
/// above map.HeightAt(x, y), or below it. A map without cells removes exactly what RemoveGround
/// with its frame plane removes. Same contract as RemoveGround otherwise.
void RemoveGround(const PointsView& points, const std::vector<int>& indices, const GroundMap& map,
                  const GroundConfig& config, std::vector<int>* kept);

}  // namespace frustum3d
