#pragma once
// Ground removal: one plane per frame fitted by seeded RANSAC and refined by least squares, then
// each frustum drops the points within (or below) the plane band. Ground that is not one plane
// (a parking lot raised above the road, ramps) gets local planes on top:
// core/segmentation/ground_map.hpp.

#include <cstdint>
#include <limits>
#include <vector>

#include "frustum3d/core/base/types.hpp"
#include "frustum3d/core/geometry/ground_plane.hpp"

namespace frustum3d {

struct GroundConfig {
    enum class Method {
        kRansac,  ///< fit a plane per frame and remove the points near or below it
        kLocal,   ///< the frame's plane, then a plane per bird's-eye-view cell (GroundMap)
        kNone     ///< keep every point
    };

    Method method = Method::kRansac;
    double inlier_distance =
        0.08;  ///< plane band half-width for fitting and for removal [m] (paper)
    double max_normal_angle_deg = 10.0;  ///< the normal must be within this of LiDAR +z [deg]
    int iterations = 200;      ///< RANSAC hypotheses inside the cone (at most 20x as many draws)
    int sample_points = 8000;  ///< hypotheses are scored on a random subset of this size (speed)
    double fit_range = 30.0;   ///< only points within this BEV distance of the sensor fit [m]
    /// Only points with z below this fit the plane [m, LiDAR frame]. The sensor sits 1.7-1.9 m
    /// above the road, so 0 keeps all of the road within fit_range (slopes up to ~6 %) while
    /// excluding overhead planes (bridge undersides, canopies, bus roofs). +inf disables it.
    double max_height = 0.0;
    /// A hypothesis loses one point of score for every point further than this below it, so the
    /// lowest large surface wins over car roofs or platforms with the road beneath them [m];
    /// +inf scores by inliers only.
    double below_margin = 0.5;
    int min_inliers = 100;      ///< fewer final inliers make the plane invalid (nothing removed)
    int refine_iterations = 2;  ///< least-squares refits on the inliers of the current plane
    std::uint64_t seed = 42;    ///< std::mt19937_64 seed

    /// Method::kLocal: each cell's plane is fitted, as Zermas et al. 2017 fit theirs, on the
    /// lowest points of its neighbourhood and refined on the points near it.
    struct Local {
        double cell_size = 5.0;     ///< cell side in bird's-eye view [m]
        int window = 1;             ///< a cell fits on its (2 window + 1)^2 cells' points
        double range = 80.0;        ///< the cells cover |x|, |y| < range [m, LiDAR frame]
        double max_offset = 2.5;    ///< only points within this of the frame's plane fit [m]
        int lowest_points = 20;     ///< their mean height is the seed height
        double seed_band = 0.3;     ///< the seeds: up to this above the seed height [m]
        double fit_band = 0.15;     ///< the refits' inliers: below the plane or this above [m]
        int refine_iterations = 3;  ///< refits on the points near the current plane
        int min_points = 20;        ///< fewer final inliers: the frame's plane stands in
        int max_cell_points = 64;   ///< a denser cell is thinned evenly to this many for the fit
        double max_normal_angle_deg = 15.0;  ///< a steeper cell plane is not taken [deg]
    } local;
};

/// Throws std::invalid_argument naming the first setting out of range (the plane's or, whatever
/// the method, the local cells').
void CheckGroundConfig(const GroundConfig& config);

/// Fits the ground plane of a frame (LiDAR frame, z up). Candidates are the finite points within
/// fit_range (BEV) and below max_height; RANSAC scores (inliers minus points more than
/// below_margin below the plane, so the lowest large surface wins) up to `iterations` 3-point
/// hypotheses whose normal is within max_normal_angle_deg of +z on a seeded subset of at most
/// sample_points candidates (ties: the first best hypothesis), then refits by least squares (PCA)
/// on the inliers among all candidates. The result depends only on the input and the seed. An
/// invalid plane is returned for Method::kNone, for fewer than 3 candidates, when no hypothesis
/// passes the angle test, or when fewer than min_inliers candidates support the plane. Throws
/// std::invalid_argument for an unusable configuration.
GroundPlane FitGroundPlane(const PointsView& frame_points, const GroundConfig& config);

/// Keeps the indices of the points more than inlier_distance above the plane (points in the band
/// and below it are ground). Method::kNone or an invalid plane keeps every index. `kept` is
/// cleared first and its capacity reused; it may be the same vector as `indices`. A point with a
/// non-finite coordinate is dropped when a plane is applied. Throws std::invalid_argument for an
/// index out of range.
void RemoveGround(const PointsView& points, const std::vector<int>& indices,
                  const GroundPlane& plane, const GroundConfig& config, std::vector<int>* kept);

}  // namespace frustum3d
