#include "frustum3d/datasets/nuscenes_ground_truth.hpp"

#include <algorithm>
#include <stdexcept>

#include "frustum3d/core/geometry/transform.hpp"
#include "frustum3d/datasets/nuscenes.hpp"

namespace frustum3d {

NuScenesEvalSample NuScenesEvalSampleOf(const Frame& frame) {
    NuScenesEvalSample sample;
    sample.sample_token = frame.token;
    sample.ego_translation = frame.T_global_ego.translation();
    for (const Annotation& a : frame.annotations) {
        if (a.category == "static_object.bicycle_rack") sample.bike_racks.push_back(a.box_global);
        if (a.detection_class.empty()) continue;
        if (a.attributes.size() > 1) {
            throw std::invalid_argument("annotation " + a.token + " of sample " + frame.token +
                                        " has " + std::to_string(a.attributes.size()) +
                                        " attributes; the detection evaluation allows one");
        }
        NuScenesBox box;
        box.sample_token = frame.token;
        box.translation = a.box_global.center;
        box.size = {a.box_global.w, a.box_global.l, a.box_global.h};
        box.rotation = QuaternionToWxyz(QuaternionFromYaw(a.box_global.yaw));
        box.velocity = a.velocity_global;
        box.detection_name = a.detection_class;
        box.detection_score = -1.0;
        box.attribute_name = a.attributes.empty() ? "" : a.attributes.front();
        if (a.num_lidar_pts >= 0 || a.num_radar_pts >= 0) {
            box.num_pts = std::max(a.num_lidar_pts, 0) + std::max(a.num_radar_pts, 0);
        }
        sample.gt.push_back(std::move(box));
    }
    return sample;
}

std::vector<NuScenesEvalSample> NuScenesEvalSamples(const NuScenesDataset& dataset) {
    const AnnotationFilter& filter = dataset.filter();
    if (!filter.classes.empty() || filter.min_visibility > 0 || filter.min_lidar_points > 0 ||
        filter.max_distance != AnnotationFilter{}.max_distance) {
        throw std::invalid_argument(
            "the nuScenes detection evaluation needs every annotation: open the dataset without "
            "annotation filters (classes, visibility, points, distance)");
    }
    std::vector<NuScenesEvalSample> samples;
    samples.reserve(dataset.NumFrames());
    for (size_t i = 0; i < dataset.NumFrames(); ++i) {
        samples.push_back(NuScenesEvalSampleOf(dataset.LoadFrame(i, false)));
    }
    return samples;
}

}  // namespace frustum3d
