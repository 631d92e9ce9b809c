#pragma once
// Valid inputs the folder harnesses start from: a trained-looking observation store and fitted
// detectors, from random training samples (no dataset needed).

#include <random>
#include <string>
#include <vector>

#include "frustum3d/core/detector/detector.hpp"
#include "frustum3d/core/segmentation/cluster_scorer.hpp"
#include "frustum3d/io/observation_store.hpp"

namespace frustum3d::fuzz {

/// `n` objects of `classes` (in turn) with 1..3 candidates each (cues, raw features of
/// `features` values, anchors); every fifth is empty.
inline std::vector<TrainingSample> RandomSamples(int n, int features,
                                                 const std::vector<std::string>& classes,
                                                 uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-5.0, 5.0);
    std::vector<TrainingSample> samples;
    for (int i = 0; i < n; ++i) {
        TrainingSample s;
        s.detection_class = classes[size_t(i) % classes.size()];
        s.truth.center = {20.0 + u(rng), u(rng), u(rng) / 5.0};
        s.truth.w = 1.8 + u(rng) / 20.0;
        s.truth.l = 4.4 + u(rng) / 10.0;
        s.truth.h = 1.5 + u(rng) / 20.0;
        s.truth.yaw = u(rng) / 2.0;
        s.truth_depth = 20.0 + u(rng);
        s.empty = i % 5 == 4;
        s.choice_deferred = true;
        s.T_object_lidar.translation() = Eigen::Vector3d(0.0, 0.0, 1.7);
        if (!s.empty) {
            const int candidates = 1 + i % 3;
            s.chosen_candidate = 0;
            s.right_candidate = candidates - 1;
            s.cues = Eigen::MatrixXd::Random(candidates, kNumClusterCues);
            s.raw_features = Eigen::MatrixXd::Random(candidates, features);
            for (int k = 0; k < candidates; ++k) {
                s.described.push_back(k);
                s.anchors.emplace_back(20.0 + u(rng), u(rng), 0.0);
            }
        }
        samples.push_back(std::move(s));
    }
    return samples;
}

/// A small store of `n` objects observed with the default configuration.
inline ObservationStore RandomStore(int n) {
    ObservationStore store;
    store.source = {"nuscenes", "/data", "v1.0-tiny", "", "car", "default", 0, 0.0};
    const int features = Detector(store.config).models().front().features().RawSize();
    store.samples = RandomSamples(n, features, {"car"}, 7);
    for (int i = 0; i < n; ++i) {
        store.objects.push_back({"scene-" + std::to_string(i % 2), "sample" + std::to_string(i / 3),
                                 "ann" + std::to_string(i), "CAM_FRONT", "car", i / 3, i % 3});
    }
    return store;
}

/// A detector of `config` fitted on `n` random samples of `classes`.
inline Detector RandomDetector(const DetectorConfig& config, int n,
                               const std::vector<std::string>& classes) {
    Detector detector(config);
    detector.Fit(RandomSamples(n, detector.models().front().features().RawSize(), classes, 3));
    return detector;
}

}  // namespace frustum3d::fuzz
