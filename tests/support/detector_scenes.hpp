#pragma once
// Synthetic detector scenes for core/detector's tests and io's model-file tests: flat ground and
// one car (or a box of a class's size) whose faces towards the sensor carry points, seen by
// testing::ForwardCamera(); a detector trained on 150 of them (TrainedDetector) and per-class
// objects observed for training (Observe).

#include <gtest/gtest.h>

#include <optional>
#include <random>
#include <string>
#include <vector>

#include "frustum3d/core/detector/class_settings.hpp"
#include "frustum3d/core/detector/detector.hpp"

namespace frustum3d::testing {

struct SyntheticFrame {
    Points points;
    Box3D car;
    int car_points_above_ground_band = 0;  ///< car points the ground removal must keep
};

/// Samples the box's surface every `spacing` metres and keeps the points of the faces that look
/// at the sensor (no occlusion); returns how many lie above the ground band (z > -1.7).
int AddVisibleFaces(const Box3D& car, double spacing, std::vector<Eigen::Vector3f>* points);

/// Ground at z = -1.8 (LiDAR 1.8 m up) and one car whose faces towards the sensor carry points.
/// With `clutter`, a dense 0.5 m block 6 m behind the car, centred on the frustum axis of the
/// car's 2D box: nearer the axis than the car's visible faces, so the nearest-to-axis rule picks
/// it. `centre_xy` places the car instead of drawing its position.
SyntheticFrame MakeFrame(std::mt19937_64* rng, double spacing = 0.08, bool clutter = false,
                         double clutter_step = 0.05,
                         std::optional<Eigen::Vector2d> centre_xy = std::nullopt);

/// Few ESF samples, 2 threads, the front and axis checks on and trained on 150 objects.
DetectorConfig FastConfig();

/// A detector of FastConfig() fitted on 150 MakeFrame scenes (every other with clutter), and 40
/// held-out ones, observed by the untrained detector.
class TrainedDetector : public ::testing::Test {
  protected:
    static void SetUpTestSuite();
    static void TearDownTestSuite() { delete detector_; }

    static Detector* detector_;
    static std::vector<ObjectObservation> train_;  // observed by the untrained detector
    static std::vector<Box3D> train_boxes_;
    static std::vector<ObjectObservation> test_;
    static std::vector<Box3D> test_boxes_;
    static std::vector<Proposal2D> test_proposals_;
    static std::vector<Points> test_clouds_;
};

struct ObjectScene {
    Points points;
    Box3D box;
};

/// Ground at z = -1.8 and one box of the given size range whose sensor-facing faces carry points
/// every `spacing` metres.
ObjectScene MakeObjectFrame(std::mt19937_64* rng, const ClassSize& size, double spacing);

/// Per-class models of car and pedestrian.
DetectorConfig PerClassConfig(int min_class_objects);

struct Observed {
    std::vector<TrainingSample> samples;
    std::vector<ObjectObservation> observations;
    std::vector<Box3D> boxes;
};

/// `n` objects of `detection_class` observed by `detector` (and sampled for training).
void Observe(const Detector& detector, const std::string& detection_class, int n, uint64_t seed,
             Observed* out);

}  // namespace frustum3d::testing
