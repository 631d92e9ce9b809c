#include "detector_scenes.hpp"

#include <cmath>

#include "frustum3d/core/geometry/frustum.hpp"
#include "testing_support.hpp"

namespace frustum3d::testing {

// Samples the box's surface every `spacing` metres and keeps the points of the faces that look at
// the sensor (no occlusion); returns how many lie above the ground band (z > -1.7).
int AddVisibleFaces(const Box3D& car, double spacing, std::vector<Eigen::Vector3f>* points) {
    int above = 0;
    const double c = std::cos(car.yaw), s = std::sin(car.yaw);
    for (double u = -0.5; u <= 0.5; u += spacing / car.l) {
        for (double v = -0.5; v <= 0.5; v += spacing / car.h) {
            for (double side : {-1.0, 1.0}) {
                // Long sides (local y = +-w/2) and short sides (local x = +-l/2).
                const Eigen::Vector2d long_side(u * car.l, side * car.w / 2);
                const Eigen::Vector2d short_side(side * car.l / 2, u * car.w);
                for (const auto& local : {long_side, short_side}) {
                    const Eigen::Vector3d p(car.center.x() + c * local.x() - s * local.y(),
                                            car.center.y() + s * local.x() + c * local.y(),
                                            car.center.z() + v * car.h);
                    const Eigen::Vector2d outward = local == long_side
                                                        ? Eigen::Vector2d(-s * side, c * side)
                                                        : Eigen::Vector2d(c * side, s * side);
                    if (outward.dot(p.head<2>()) < 0.0) {
                        points->push_back(p.cast<float>());
                        above += p.z() > -1.8 + 0.1;
                    }
                }
            }
        }
    }
    return above;
}

// Ground at z = -1.8 (LiDAR 1.8 m up) and one car whose faces towards the sensor carry points.
// With `clutter`, a dense 0.5 m block 6 m behind the car, centred on the frustum axis of the
// car's 2D box: nearer the axis than the car's visible faces, so the nearest-to-axis rule picks it.
// `centre_xy` places the car instead of drawing its position.
SyntheticFrame MakeFrame(std::mt19937_64* rng, double spacing, bool clutter, double clutter_step,
                         std::optional<Eigen::Vector2d> centre_xy) {
    std::uniform_real_distribution<double> dist(8.0, 25.0), lateral(-4.0, 4.0), yaw(-3.0, 3.0),
        length(3.8, 5.0), width(1.6, 2.0), height(1.4, 1.8);
    std::normal_distribution<double> noise(0.0, 0.01);
    SyntheticFrame frame;
    Box3D& car = frame.car;
    car.l = length(*rng);
    car.w = width(*rng);
    car.h = height(*rng);
    car.center = {dist(*rng), lateral(*rng), -1.8 + car.h / 2};
    car.yaw = yaw(*rng);
    if (centre_xy) car.center.head<2>() = *centre_xy;
    std::vector<Eigen::Vector3f> points;
    for (double x = 2.0; x < 40.0; x += 0.25) {
        for (double y = -15.0; y < 15.0; y += 0.25) {
            const Eigen::Vector3d p(x, y, -1.8 + noise(*rng));
            if (!BoxContains(car, p, 0.05)) points.push_back(p.cast<float>());
        }
    }
    frame.car_points_above_ground_band = AddVisibleFaces(car, spacing, &points);
    const auto box2d = ProjectBoxToImage(car, ForwardCamera());
    if (clutter && box2d) {
        const FrustumAxis axis = FrustumAxisOf(ForwardCamera(), *box2d);
        const Eigen::Vector3d centre = axis.origin + (car.center.norm() + 6.0) * axis.direction;
        for (double dx = -0.25; dx <= 0.25; dx += clutter_step)
            for (double dy = -0.25; dy <= 0.25; dy += clutter_step)
                for (double dz = -0.25; dz <= 0.25; dz += clutter_step)
                    points.push_back((centre + Eigen::Vector3d(dx, dy, dz)).cast<float>());
    }
    frame.points.resize(3, Eigen::Index(points.size()));
    for (size_t i = 0; i < points.size(); ++i) frame.points.col(Eigen::Index(i)) = points[i];
    return frame;
}

DetectorConfig FastConfig() {
    DetectorConfig config;
    config.features.esf.samples = 500;
    config.regression.threads = 2;
    // The front check on, and with the fixtures' 150 training objects trained: every path runs.
    config.front_choice.min_points = 10;
    config.front_choice.min_objects = 100;
    config.axis_choice.min_objects = 100;  // and the axis check
    return config;
}

void TrainedDetector::SetUpTestSuite() {
    std::mt19937_64 rng(2);
    const PinholeCamera camera = ForwardCamera();
    detector_ = new Detector(FastConfig());
    auto observe = [&](int n, std::vector<ObjectObservation>* observations,
                       std::vector<Box3D>* boxes, std::vector<Proposal2D>* proposals,
                       std::vector<Points>* clouds) {
        while (int(boxes->size()) < n) {
            // Every other frame has clutter behind the car (the learned choice's case).
            SyntheticFrame frame = MakeFrame(&rng, 0.08, boxes->size() % 2 == 1);
            const auto box2d = ProjectBoxToImage(frame.car, camera);
            if (!box2d) continue;
            const Proposal2D proposal{0, *box2d, 1.0};
            observations->push_back(detector_->Observe(frame.points, {camera}, {proposal})[0]);
            boxes->push_back(frame.car);
            proposals->push_back(proposal);
            clouds->push_back(std::move(frame.points));
        }
    };
    std::vector<Proposal2D> train_proposals;
    std::vector<Points> train_clouds;
    observe(150, &train_, &train_boxes_, &train_proposals, &train_clouds);
    observe(40, &test_, &test_boxes_, &test_proposals_, &test_clouds_);
    std::vector<const ObjectObservation*> pointers;
    for (const auto& o : train_) pointers.push_back(&o);
    detector_->Fit(pointers, train_boxes_);
}

Detector* TrainedDetector::detector_ = nullptr;
std::vector<ObjectObservation> TrainedDetector::train_;
std::vector<Box3D> TrainedDetector::train_boxes_;
std::vector<ObjectObservation> TrainedDetector::test_;
std::vector<Box3D> TrainedDetector::test_boxes_;
std::vector<Proposal2D> TrainedDetector::test_proposals_;
std::vector<Points> TrainedDetector::test_clouds_;

// Ground at z = -1.8 and one box of the given size range whose sensor-facing faces carry points
// every `spacing` metres.
ObjectScene MakeObjectFrame(std::mt19937_64* rng, const ClassSize& size, double spacing) {
    std::uniform_real_distribution<double> depth(8.0, 20.0), lateral(-3.0, 3.0), yaw(-3.0, 3.0),
        scale(0.9, 1.1);
    ObjectScene frame;
    Box3D& box = frame.box;
    box.w = size.w * scale(*rng);
    box.l = size.l * scale(*rng);
    box.h = size.h * scale(*rng);
    box.center = {depth(*rng), lateral(*rng), -1.8 + box.h / 2};
    box.yaw = yaw(*rng);
    std::vector<Eigen::Vector3f> points;
    for (double x = 2.0; x < 30.0; x += 0.25)
        for (double y = -10.0; y < 10.0; y += 0.25) {
            const Eigen::Vector3d p(x, y, -1.8);
            if (!BoxContains(box, p, 0.05)) points.push_back(p.cast<float>());
        }
    const double c = std::cos(box.yaw), s = std::sin(box.yaw);
    for (double u = -0.5; u <= 0.5; u += spacing / std::max(box.l, box.w))
        for (double v = -0.5; v <= 0.5; v += spacing / box.h)
            for (double side : {-1.0, 1.0}) {
                const Eigen::Vector2d faces[2] = {{u * box.l, side * box.w / 2},
                                                  {side * box.l / 2, u * box.w}};
                const Eigen::Vector2d normals[2] = {{-s * side, c * side}, {c * side, s * side}};
                for (int f = 0; f < 2; ++f) {
                    const Eigen::Vector3d p(box.center.x() + c * faces[f].x() - s * faces[f].y(),
                                            box.center.y() + s * faces[f].x() + c * faces[f].y(),
                                            box.center.z() + v * box.h);
                    if (normals[f].dot(p.head<2>()) < 0.0) points.push_back(p.cast<float>());
                }
            }
    frame.points.resize(3, Eigen::Index(points.size()));
    for (size_t i = 0; i < points.size(); ++i) frame.points.col(Eigen::Index(i)) = points[i];
    return frame;
}

DetectorConfig PerClassConfig(int min_class_objects) {
    DetectorConfig config;
    config.features.esf.samples = 500;
    config.regression.threads = 2;
    config.classes = {"car", "pedestrian"};
    config.min_class_objects = min_class_objects;
    return config;
}

// `n` objects of `detection_class` observed by `detector` (and sampled for training).
void Observe(const Detector& detector, const std::string& detection_class, int n, uint64_t seed,
             Observed* out) {
    std::mt19937_64 rng(seed);
    const PinholeCamera camera = ForwardCamera();
    const double spacing = detection_class == "car" ? 0.08 : 0.05;
    for (int made = 0; made < n;) {
        const ObjectScene frame = MakeObjectFrame(&rng, TypicalSize(detection_class), spacing);
        const auto box2d = ProjectBoxToImage(frame.box, camera);
        if (!box2d) continue;
        ObjectObservation o =
            detector.Observe(frame.points, {camera}, {{0, *box2d, 1.0, detection_class}})[0];
        out->samples.push_back(detector.Sample(o, frame.box));
        out->observations.push_back(std::move(o));
        out->boxes.push_back(frame.box);
        ++made;
    }
}

}  // namespace frustum3d::testing
