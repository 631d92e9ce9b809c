#include "frustum3d/datasets/frame.hpp"

#include <algorithm>

namespace frustum3d {

bool PassesFilter(const Annotation& annotation, const AnnotationFilter& filter) {
    if (!filter.classes.empty() && std::find(filter.classes.begin(), filter.classes.end(),
                                             annotation.detection_class) == filter.classes.end()) {
        return false;
    }
    if (filter.min_visibility > 0 && annotation.visibility < filter.min_visibility) return false;
    if (filter.min_lidar_points > 0 && annotation.num_lidar_pts < filter.min_lidar_points) {
        return false;
    }
    return annotation.box.center.head<2>().norm() <= filter.max_distance;
}

FrameContext DetectorContextOf(const Frame& frame) {
    FrameContext context;
    context.T_ego_lidar = frame.T_global_ego.inverse(Eigen::Isometry) * frame.T_global_lidar;
    return context;
}

}  // namespace frustum3d
