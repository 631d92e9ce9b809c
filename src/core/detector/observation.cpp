#include "frustum3d/core/detector/observation.hpp"

namespace frustum3d {

void StageTimes::Add(const StageTimes& other) {
    frustum_ms += other.frustum_ms;
    ground_ms += other.ground_ms;
    projection_ms += other.projection_ms;
    ground_fit_ms += other.ground_fit_ms;
    segmentation_ms += other.segmentation_ms;
    features_ms += other.features_ms;
    regression_ms += other.regression_ms;
    motion_ms += other.motion_ms;
    objects += other.objects;
    frames += other.frames;
}

double DetectionScore(double score_2d, const ObjectObservation& observation, int cluster_points,
                      double confidence) {
    if (observation.empty) return 0.01 * score_2d * confidence;
    const double n = cluster_points >= 0 ? double(cluster_points) : observation.cluster_points;
    // More points make a more trustworthy box; a fallback cluster is less trustworthy.
    const double quality = n / (n + 10.0);
    return score_2d * quality * confidence * (observation.fallback ? 0.5 : 1.0);
}

}  // namespace frustum3d
