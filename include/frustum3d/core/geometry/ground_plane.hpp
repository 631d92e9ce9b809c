#pragma once
// The ground as one plane: what ground removal fits (segmentation/ground.hpp) and what the object
// frame stands on (object_frame.hpp).

#include <Eigen/Core>
#include <limits>

namespace frustum3d {

struct GroundPlane {
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit normal, pointing up (z > 0)
    double offset = 0.0;  ///< normal . p + offset is the height above the plane [m]
    bool valid = false;   ///< false: no plane found (or Method::kNone); RemoveGround keeps all
    int inliers = 0;      ///< fit candidates within inlier_distance of the final plane

    /// Signed height of a point above the plane [m] (negative below).
    double SignedDistance(const Eigen::Vector3d& p) const { return normal.dot(p) + offset; }
    /// The plane's z at (x, y) [m]; NaN for an invalid plane or one steeper than 60 degrees.
    double HeightAt(double x, double y) const {
        if (!valid || !(normal.z() > 0.5)) return std::numeric_limits<double>::quiet_NaN();
        return -(normal.x() * x + normal.y() * y + offset) / normal.z();
    }
};

}  // namespace frustum3d
