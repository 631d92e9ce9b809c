#pragma once
// A rectangle fitted to a cluster in bird's-eye view (x, y): the search-based L-shape fit of Zhang
// et al., "Efficient L-Shape Fitting for Vehicle Detection Using Laser Scanners" (IV 2017). A LiDAR
// sees one or two faces of a car; every orientation over a quarter turn is tried, and the one whose
// bounding rectangle best fits the points by a criterion wins (the area it encloses, the closeness
// of the points to its nearest edges, or the variance of their distances to them). The rectangle
// gives the heading up to pi/2 (which edge is the length, which end the front is left to the
// learners and the axis check, axis_choice.hpp), an amodal extent whose near faces are the visible
// ones, and how well the points fit it.

#include "frustum3d/core/base/types.hpp"

namespace frustum3d {

/// At most this many points are searched (an even subsample of larger clusters).
inline constexpr int kMaxLShapePoints = 256;

struct LShapeConfig {
    /// Zhang et al.'s three criteria: the smallest area, the points closest to the edges (sum of
    /// 1 / max(d, d0)), the least variance of the distances to the two nearer edges.
    enum class Criterion { kArea, kCloseness, kVariance };
    Criterion criterion = Criterion::kCloseness;
    int angle_steps = 90;        ///< orientations tried over [0, pi/2) (1 degree apart)
    int max_points = 256;        ///< larger clusters are subsampled evenly (<= kMaxLShapePoints)
    double min_distance = 0.01;  ///< the closeness criterion's floor d0 [m]
    double edge_band = 0.15;     ///< a point this near an edge lies on it (the quality) [m]
};

struct BevRectangle {
    Eigen::Vector2d center = Eigen::Vector2d::Zero();  ///< [m]
    double heading = 0.0;  ///< direction of the longer edge, in [0, pi) [rad]
    double length = 0.0;   ///< the longer edge [m]
    double width = 0.0;    ///< the shorter edge [m]
    bool valid = false;    ///< false for fewer than 2 points (then everything is 0)
    // How well the points fit (over the searched points):
    double edge_distance = 0.0;  ///< mean distance of a point to its nearest edge [m]
    double edge_share = 0.0;     ///< share of the points within edge_band of an edge
    /// The visible faces: for the edges along `heading` (0) and across it (1), the extent of the
    /// points nearest to them, measured along that edge [m], and how many they are.
    double face_extent[2] = {0.0, 0.0};
    int face_points[2] = {0, 0};
    /// How much the best orientation stands out: 1 - its cost / the worst one's (cost: the area,
    /// 1 / closeness, or the variance), in [0, 1]; near 0 for a round blob.
    double contrast = 0.0;
    int points = 0;  ///< the points searched
};

/// The rectangle of `cluster` (x, y of its columns; z is ignored) that scores best by the
/// configured criterion. Deterministic; no heap allocation.
BevRectangle FitLShape(const Points& cluster, const LShapeConfig& config = {});

/// The same on (x, y) columns (at most kMaxLShapePoints of them are searched).
BevRectangle FitLShapeXY(const Eigen::Ref<const Eigen::Matrix2Xf>& xy, const LShapeConfig& config);

}  // namespace frustum3d
