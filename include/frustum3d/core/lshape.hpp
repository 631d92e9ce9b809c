#pragma once
// A rectangle fitted to a cluster in bird's-eye view (x, y): the L-shape fit of Zhang et al.,
// "Efficient L-Shape Fitting for Vehicle Detection Using Laser Scanners" (IV 2017), with their
// closeness criterion. A LiDAR sees one or two faces of a car; the rectangle whose edges the points
// hug gives the heading up to pi/2 (which edge is the length, which end the front is left to the
// learners) and an amodal extent whose near faces are the visible ones.

#include "frustum3d/core/types.hpp"

namespace frustum3d {

struct LShapeConfig {
    int angle_steps = 90;        ///< orientations tried over [0, pi/2) (1 degree apart)
    int max_points = 256;        ///< larger clusters are subsampled evenly to this many
    double min_distance = 0.01;  ///< the closeness criterion's floor d0 [m]
};

struct BevRectangle {
    Eigen::Vector2d center = Eigen::Vector2d::Zero();  ///< [m]
    double heading = 0.0;  ///< direction of the longer edge, in [0, pi) [rad]
    double length = 0.0;   ///< the longer edge [m]
    double width = 0.0;    ///< the shorter edge [m]
    bool valid = false;    ///< false for fewer than 2 points (then everything is 0)
};

/// The amodal centre of a vehicle whose visible points span `rect`: each edge grown to at least the
/// prior size (the longer edge taken as the length), the growth going away from `sensor`, so that
/// the visible faces stay the near faces. Returns rect.center when the rectangle is invalid.
Eigen::Vector2d AmodalCentre(const BevRectangle& rect, const Eigen::Vector2d& sensor,
                             double prior_length, double prior_width);

/// The rectangle of `cluster` (x, y of its columns; z is ignored) that maximises the closeness of
/// the points to its nearest edges. Deterministic; no allocation beyond the call's own.
BevRectangle FitLShape(const Points& cluster, const LShapeConfig& config = {});

}  // namespace frustum3d
