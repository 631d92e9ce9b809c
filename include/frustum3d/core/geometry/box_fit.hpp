#pragma once
// Step 4's geometric check: a box must hold the object's points. The learners place the centre
// from features; where those describe a car unlike the training cars (another LiDAR, another
// country's cars) the centre can land metres along the viewing ray, beyond the points it was
// regressed from. Depth along the ray is what a frustum knows least, so the box moves along its
// viewing ray, by the smallest shift that puts a given share of the cluster's points inside its
// bird's-eye-view footprint. A box that already holds them stays where it is.

#include "frustum3d/core/base/types.hpp"
#include "frustum3d/core/geometry/box3d.hpp"

namespace frustum3d {

/// At most this many points describe a cluster's footprint (an even subsample).
inline constexpr int kMaxFootprintPoints = 256;

/// (x, y) of a cluster's points, with storage for kMaxFootprintPoints columns and no heap.
using BevFootprint =
    Eigen::Matrix<float, 2, Eigen::Dynamic, Eigen::ColMajor, 2, kMaxFootprintPoints>;

struct BoxFitConfig {
    /// Share of the footprint's points the box must hold, in (0, 1]; 0 = off (the paper). 0.9
    /// was chosen on the PandaSet validation split (docs/ACCURACY.md).
    double min_share = 0.9;
    double margin = 0.0;  ///< [m] the footprint test grows the box's sides by this much (>= 0)
};

/// The (x, y) of up to kMaxFootprintPoints columns of `cluster`, every k-th for larger clusters.
void FootprintOf(const Points& cluster, BevFootprint* footprint);

/// `box` moved along the ray from the frame's origin (the sensor) through its centre, by the
/// smallest shift after which at least min_share of the footprint's points lie inside its BEV
/// rectangle (grown by margin). Unchanged when the box holds them already, when no shift along the
/// ray does (a footprint wider than the box), when the fit is off, or for an empty footprint or a
/// box centred on the sensor.
Box3D FitBoxToFootprint(const Box3D& box, const BevFootprint& footprint,
                        const BoxFitConfig& config);

}  // namespace frustum3d
