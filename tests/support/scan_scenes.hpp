#pragma once
// Scenes for the velocity from past scans (core/tracking's tests and workflows' ScanVelocitiesOf
// on a frame): a car's box and a parked car whose roof the LiDAR's rings cross.

#include <cstdint>
#include <vector>

#include "frustum3d/core/base/types.hpp"
#include "frustum3d/core/geometry/box3d.hpp"

namespace frustum3d::testing {

/// The points as a 3 x N matrix.
Points ToPoints(const std::vector<Eigen::Vector3f>& v);

/// A car of 4.5 x 1.8 x 1.5 m centred at (cx, cy) on ground z = -1.8.
Box3D CarBox(double cx, double cy);

/// A scan from a sensor at (sensor_x, 0), 1.8 m above the road, of a parked car 3.4 m to its
/// side: its near side and both ends sampled anew (still), and its roof (0.3 m under the sensor)
/// as the LiDAR's rings see it: arcs around the sensor, 0.02 rad apart in elevation.
Points RoofRingScan(double sensor_x, uint32_t seed);

}  // namespace frustum3d::testing
