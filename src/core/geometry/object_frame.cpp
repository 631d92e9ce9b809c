#include "frustum3d/core/geometry/object_frame.hpp"

#include <cmath>

#include "frustum3d/core/base/median.hpp"

namespace frustum3d {

Transform ObjectFrameOf(const FrustumAxis& axis, const GroundPlane& plane) {
    const double bearing = std::atan2(axis.direction.y(), axis.direction.x());
    Transform T = Transform::Identity();
    T.linear() = Eigen::AngleAxisd(-bearing, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    // Minus the plane's height at the sensor: heights then count from the road, whatever the
    // sensor's mounting height.
    const double road_at_sensor = plane.HeightAt(0.0, 0.0);
    if (std::isfinite(road_at_sensor)) T.translation().z() = -road_at_sensor;
    return T;
}

Box3D TransformBox(const Transform& T, const Box3D& box) {
    Box3D out = box;
    out.center = T * box.center;
    out.yaw = TransformYaw(T.linear(), box.yaw);
    return out;
}

double MedianDepth(const PointsView& points, const std::vector<int>& indices,
                   const FrustumAxis& axis, std::vector<double>* scratch) {
    scratch->clear();
    for (const int i : indices) {
        scratch->push_back((points.col(i).cast<double>() - axis.origin).dot(axis.direction));
    }
    return MedianInPlace(*scratch, 0.0);
}

}  // namespace frustum3d
