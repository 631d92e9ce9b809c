#pragma once
// Step 5a (beyond the paper): an object's velocity from the LiDAR scans before the frame. The
// object's points now (those in its box, above the ground) are matched against each earlier scan,
// moved into the current LiDAR frame so that the world stands still: the velocity v that puts the
// points, shifted back by v x age, onto the past scan's points is the object's. A parked car
// matches at v = 0, a car passing at 10 m/s one metre back in a scan 0.1 s old. So a track's
// first sample has a velocity, and a still object reads as still without waiting for its box
// centres to settle.
//
// The search: over every displacement the class's top speed allows in the newest scan (a grid
// of the match cell), then each of the few best candidates refined through the older scans, whose
// longer baselines make the velocity finer; the candidate whose velocity matches all scans best
// wins. A point's match is 1 - d^2 / r^2 for its distance d to the nearest past point within r.

#include <cstdint>
#include <limits>
#include <vector>

#include "frustum3d/core/base/types.hpp"
#include "frustum3d/core/geometry/box3d.hpp"

namespace frustum3d {

/// A point cloud bucketed by BEV position, to visit the points of a window without a scan of
/// the whole cloud. Non-finite points are left out, and the points are kept in bucket order.
class IndexedCloud {
  public:
    IndexedCloud() = default;
    /// `age`: how long before the current frame the cloud was taken [s] (0 for the current one).
    explicit IndexedCloud(Points points, double age = 0.0, double bucket = 2.0);

    const Points& points() const { return points_; }  ///< the finite points, in bucket order
    double age() const { return age_; }
    size_t size() const { return size_t(points_.cols()); }

    /// Calls visit(index) (a column of points()) for every point whose bucket overlaps
    /// [x0, x1] x [y0, y1]: a superset of the points inside, which the caller tests.
    template <typename Visit>
    void ForEachNear(double x0, double y0, double x1, double y1, Visit&& visit) const;

  private:
    Points points_;
    double age_ = 0.0;
    double bucket_ = 2.0;
    double origin_x_ = 0.0, origin_y_ = 0.0;
    int nx_ = 0, ny_ = 0;
    std::vector<uint32_t> starts_;  ///< per bucket (row-major), into points_; nx * ny + 1
};

/// The band of an object's points is at least this tall [m].
inline constexpr double kMinScanBand = 0.2;

struct ScanMotionConfig {
    double match_radius =
        0.3;            ///< r: a point farther than this from every past point matches 0 [m]
    double cell = 0.1;  ///< the match grid's cell, also the newest scan's search step [m]
    /// Points lower than this above the ground are left out [m]: the ground is the box's
    /// bottom, or the ground's height under the box when that is higher.
    double ground_clearance = 0.3;
    /// The ground under the box lifts the band above the box's bottom by at most this [m]: a plane
    /// that far above a box is more likely the plane's error than the box's.
    double max_ground_lift = 0.5;
    double box_margin = 0.3;  ///< the object's points are those inside its box grown by this [m]
    /// For a box whose top lies below the sensor (the LiDAR frame's origin), points within this of
    /// the top are left out [m]; other boxes' band reaches box_margin above their top. A roof
    /// under the sensor shows the scan's rings, circles around the sensor that match best moving
    /// with it, as the road's do: two stopped cars 3.3 m beside the demo's ego read 2.7 and
    /// 5.6 m/s, and their headings turned to that motion. The band keeps kMinScanBand.
    /// ScanVelocitiesOf uses it for vehicles only. 0 = off.
    double top_clearance = 0.3;
    /// The object's points are thinned to one per BEV voxel of this side first, or of a
    /// twentieth of the box's length when smaller (0: none) [m].
    double voxel = 0.15;
    int max_points = 128;  ///< then at most this many of them (an even subsample)
    int min_points = 10;   ///< fewer object points: no velocity
    /// Displacements of the newest scan refined through the older ones (a third changed almost
    /// nothing on PandaSet, for more time per box).
    int candidates = 2;
    /// No velocity unless the newest past scan is at most this old [s]: in a scan 0.5 s old a
    /// car parked in a row of bays matches its neighbour 2.7 m away as well as itself, and a fast
    /// car has gone 15 m.
    double max_newest_age = 0.2;
    /// Past scans younger than this are left out [s]: a damaged chain's scan microseconds old
    /// would ask for a search of km/s.
    double min_age = 0.01;
    double min_match = 0.4;  ///< a best mean match below this gives no velocity (0..1)
    /// Standing still wins when its mean match is within this of the best velocity's: as the
    /// vehicle drives by, its scans see other parts of a parked car, whose points then match
    /// a little better slid along the car's side.
    double still_margin = 0.02;
    /// The wide search evaluates every displacement of its lattice, without the branch and
    /// bound that skips those that cannot win: the same result, slower (the reference for
    /// tests and benchmarks).
    bool exhaustive_wide_search = false;
};

/// An object's velocity from past scans.
struct ScanMotion {
    bool known = false;
    /// In the current LiDAR frame's axes, relative to the world (the scans are ego-compensated)
    /// [m/s]; zero when unknown.
    Eigen::Vector2d velocity = Eigen::Vector2d::Zero();
    double match = 0.0;  ///< the object's points' mean match at that velocity over the scans, 0..1
    double still_match = 0.0;  ///< their mean match standing still
    int points = 0;            ///< object points used
    int scans = 0;             ///< past scans used
};

/// The velocity of the object boxed by `box` (current LiDAR frame) from the `past` clouds, each
/// already in the current LiDAR frame and at least min_age old (others are skipped); a box that
/// is not finite gives no velocity. `max_speed` bounds the search [m/s]; 0 (a static class)
/// gives no velocity. `ground_height` is the ground's z under the box (e.g. the frame's ground
/// plane; NaN or infinite: unknown, the box's bottom stands for it) [m, current LiDAR frame].
/// Throws std::invalid_argument for a non-finite or negative max_speed or a bad config.
ScanMotion EstimateScanMotion(const IndexedCloud& current, const Box3D& box,
                              const std::vector<IndexedCloud>& past, double max_speed,
                              const ScanMotionConfig& config = {},
                              double ground_height = std::numeric_limits<double>::quiet_NaN());

/// Heights [m]: z0 <= z <= z1.
struct HeightBand {
    double z0 = -std::numeric_limits<double>::infinity();
    double z1 = std::numeric_limits<double>::infinity();
};

/// The heights from which EstimateScanMotion reads the past scans for any of `boxes`, each with
/// its `ground_heights` entry (as EstimateScanMotion's ground_height; empty: all unknown), under
/// `config` with or without its top clearance: a past point outside this band never changes a
/// velocity, so the scans may leave it out (the ground, mostly). Non-finite boxes are left out;
/// no box gives an empty band (z0 > z1). Throws std::invalid_argument unless ground_heights is
/// empty or has one entry per box.
HeightBand ScanHeightBand(const std::vector<Box3D>& boxes,
                          const std::vector<double>& ground_heights = {},
                          const ScanMotionConfig& config = {});

template <typename Visit>
void IndexedCloud::ForEachNear(double x0, double y0, double x1, double y1, Visit&& visit) const {
    if (nx_ == 0 || !(x1 >= x0) || !(y1 >= y0)) return;
    // Clamped as doubles: a window far beyond the cloud would not convert to an int.
    const auto clamp_x = [&](double x) {
        return int(std::clamp((x - origin_x_) / bucket_, 0.0, double(nx_ - 1)));
    };
    const auto clamp_y = [&](double y) {
        return int(std::clamp((y - origin_y_) / bucket_, 0.0, double(ny_ - 1)));
    };
    if (x1 < origin_x_ || y1 < origin_y_ || x0 > origin_x_ + nx_ * bucket_ ||
        y0 > origin_y_ + ny_ * bucket_) {
        return;
    }
    const int bx0 = clamp_x(x0), bx1 = clamp_x(x1), by0 = clamp_y(y0), by1 = clamp_y(y1);
    for (int by = by0; by <= by1; ++by) {
        for (int bx = bx0; bx <= bx1; ++bx) {
            const size_t b = size_t(by) * size_t(nx_) + size_t(bx);
            for (uint32_t k = starts_[b]; k < starts_[b + 1]; ++k) visit(k);
        }
    }
}

}  // namespace frustum3d
