// The composed pipeline on synthetic frames whose answer is known: ground + cars seen by one
// camera. Steps 1-3 must isolate the car; a trained detector must recover boxes of held-out cars;
// a model file must reproduce the detector exactly and reject damaged files.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "frustum3d/core/detector/detector.hpp"
#include "frustum3d/core/geometry/object_frame.hpp"
#include "frustum3d/io/errors.hpp"
#include "frustum3d/io/model_file.hpp"
#include "frustum3d/io/observation_store.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

using testing::ForwardCamera;  // 1600x900, f = 1000, at the origin

struct SyntheticFrame {
    Points points;
    Box3D car;
    int car_points_above_ground_band = 0;  ///< car points the ground removal must keep
};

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
SyntheticFrame MakeFrame(std::mt19937_64* rng, double spacing = 0.08, bool clutter = false,
                         double clutter_step = 0.05,
                         std::optional<Eigen::Vector2d> centre_xy = std::nullopt) {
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

// A car on a lot 0.85 m above the road the sensor stands on: the frame's plane is the road, so
// with it the lot's ground stays in the frustum and joins the car's cluster; the local ground
// removes it, and the object frame's heights count from the lot.
TEST(Detector, LocalGroundIsolatesACarOnARaisedLot) {
    std::mt19937_64 rng(3);
    std::normal_distribution<double> noise(0.0, 0.01);
    auto ground = [](double x) {
        return x < 10.0 ? -1.8 : (x > 13.0 ? -0.95 : -1.8 + 0.85 * (x - 10.0) / 3.0);
    };
    Box3D car;
    car.l = 4.5;
    car.w = 1.8;
    car.h = 1.5;
    car.yaw = 0.3;
    car.center = {24.0, 1.0, -0.95 + car.h / 2};
    std::vector<Eigen::Vector3f> points;
    for (double x = -30.0; x < 45.0; x += 0.25) {
        for (double y = -20.0; y < 20.0; y += 0.25) {
            const Eigen::Vector3d p(x, y, ground(x) + noise(rng));
            if (!BoxContains(car, p, 0.05)) points.push_back(p.cast<float>());
        }
    }
    const size_t first_car_point = points.size();
    AddVisibleFaces(car, 0.08, &points);
    int car_above_band = 0;
    for (size_t i = first_car_point; i < points.size(); ++i)
        car_above_band += points[i].z() > -0.95 + 0.1;
    Points cloud(3, Eigen::Index(points.size()));
    for (size_t i = 0; i < points.size(); ++i) cloud.col(Eigen::Index(i)) = points[i];
    const auto box2d = ProjectBoxToImage(car, ForwardCamera());
    ASSERT_TRUE(box2d.has_value());
    DetectorConfig plane_config = FastConfig();
    plane_config.ground.method = GroundConfig::Method::kRansac;
    DetectorConfig local_config = FastConfig();
    local_config.ground.method = GroundConfig::Method::kLocal;
    const ObjectObservation by_plane =
        Detector(plane_config).Observe(cloud, {ForwardCamera()}, {{0, *box2d, 1.0}})[0];
    const ObjectObservation by_map =
        Detector(local_config).Observe(cloud, {ForwardCamera()}, {{0, *box2d, 1.0}})[0];
    // The frame plane leaves thousands of the lot's points in the frustum.
    EXPECT_GT(by_plane.object_points, by_map.object_points + 1000);
    EXPECT_GE(by_map.cluster_points, int(0.85 * car_above_band));
    EXPECT_LE(by_map.cluster_points, int(1.1 * car_above_band) + 5);
    // Heights from the lot: the car's centre is h / 2 above the object frame's z = 0.
    const Eigen::Vector3d centre_in_object = by_map.T_object_lidar * car.center;
    EXPECT_NEAR(centre_in_object.z(), car.h / 2, 0.1);
    const Eigen::Vector3d centre_by_plane = by_plane.T_object_lidar * car.center;
    EXPECT_NEAR(centre_by_plane.z(), car.h / 2 + 0.85, 0.1);
}

TEST(Detector, ObserveIsolatesTheCar) {
    std::mt19937_64 rng(1);
    const PinholeCamera camera = ForwardCamera();
    Detector detector(FastConfig());
    int checked = 0;
    for (int i = 0; i < 10; ++i) {
        const SyntheticFrame frame = MakeFrame(&rng);
        const auto box2d = ProjectBoxToImage(frame.car, camera);
        if (!box2d) continue;
        const int in_box = frame.car_points_above_ground_band;
        StageTimes times;
        const auto observations =
            detector.Observe(frame.points, {camera}, {{0, *box2d, 1.0}}, &times);
        ASSERT_EQ(observations.size(), 1u);
        const ObjectObservation& o = observations[0];
        EXPECT_FALSE(o.empty);
        EXPECT_FALSE(o.fallback);
        // The ground (and the car's lowest 8 cm, within the ground band) is removed and the cluster
        // is the car: nearly all its points, little else.
        EXPECT_GE(o.cluster_points, int(0.9 * in_box));
        EXPECT_LE(o.cluster_points, int(1.1 * in_box) + 5);
        EXPECT_LT((o.centroid - frame.car.center).head<2>().norm(), frame.car.l / 2 + 0.2);
        EXPECT_EQ(o.raw_features.size(), detector.models().front().features().RawSize());
        EXPECT_TRUE(o.raw_features.allFinite());
        EXPECT_EQ(times.frames, 1);
        ++checked;
    }
    EXPECT_GE(checked, 8);
}

// Two cars parked nose to tail 0.8 m apart, seen from behind and to the side: the far one shows in
// the near one's 2D box, DBSCAN's 1.75 m radius joins them, and the cluster split parts them
// again, so the frustum's candidates are the two cars.
TEST(Detector, ClusterSplitPartsCarsParkedNoseToTail) {
    std::vector<Eigen::Vector3f> points;
    for (double x = 2.0; x < 40.0; x += 0.25)
        for (double y = -15.0; y < 15.0; y += 0.25) points.emplace_back(x, y, -1.8);
    Box3D near_car{{12.0, 2.0, -1.05}, 1.9, 4.5, 1.5, 0.0};
    Box3D far_car = near_car;
    far_car.center.x() += near_car.l + 0.8;
    far_car.h = 1.7;  // taller, so its roof shows above the near car
    far_car.center.z() = -1.8 + far_car.h / 2;
    const int near_points = AddVisibleFaces(near_car, 0.08, &points);
    AddVisibleFaces(far_car, 0.08, &points);
    Points cloud(3, Eigen::Index(points.size()));
    for (size_t i = 0; i < points.size(); ++i) cloud.col(Eigen::Index(i)) = points[i];
    const auto box2d = ProjectBoxToImage(near_car, ForwardCamera());
    ASSERT_TRUE(box2d);

    auto candidates_of = [&](double eps_ratio) {
        DetectorConfig config = FastConfig();
        config.split.eps_ratio = eps_ratio;
        // The frustum holds only the far car's back, so the joined cluster is 5.3 m long.
        config.split.max_growth = 1.1;
        const auto observations =
            Detector(config).Observe(cloud, {ForwardCamera()}, {{0, *box2d, 1.0}});
        return observations.at(0).candidates;
    };
    const std::vector<ClusterCandidate> merged = candidates_of(0.0);
    ASSERT_EQ(merged.size(), 1u);
    const std::vector<ClusterCandidate> parted = candidates_of(0.4);
    ASSERT_EQ(parted.size(), 2u);
    std::vector<double> centres;
    for (const ClusterCandidate& c : parted) centres.push_back(c.centroid.x());
    std::sort(centres.begin(), centres.end());
    // Each part is one car's visible faces; the joined cluster's centroid lies between them.
    const double near_back = near_car.center.x() - near_car.l / 2;
    const double far_back = far_car.center.x() - far_car.l / 2;
    EXPECT_GE(centres[0], near_back);
    EXPECT_LE(centres[0], near_car.center.x() + near_car.l / 2);
    EXPECT_NEAR(centres[1], far_back, 0.1);
    EXPECT_GT(merged[0].centroid.x(), centres[0] + 0.2);
    EXPECT_LT(merged[0].centroid.x(), centres[1] - 0.2);
    EXPECT_GT(near_points, 100);
}

// The front check's scan growth: a car the image's border cuts gets the points beyond the
// frustum in its outline, for the setbacks; a whole car, or growth off, gets none.
TEST(Detector, TheCutCarsOutlineGrowsThroughTheScan) {
    std::mt19937_64 rng(4);
    const PinholeCamera camera = ForwardCamera();
    for (int i = 0; i < 3; ++i) {
        const SyntheticFrame frame = MakeFrame(&rng, 0.08, false, 0.05, Eigen::Vector2d(7.0, 6.5));
        const auto box2d = ProjectBoxToImage(frame.car, camera);
        ASSERT_TRUE(box2d.has_value());
        ASSERT_LE(box2d->x1, kImageBorderMargin);
        DetectorConfig config = FastConfig();
        ASSERT_TRUE(config.front_choice.scan_growth.enabled());  // on by default
        const ObjectObservation cut =
            Detector(config).Observe(frame.points, {camera}, {{0, *box2d, 1.0}}, nullptr)[0];
        const OutlinePoints& grown = cut.anchor.outline.grown;
        ASSERT_GT(grown.cols(), 20);
        // Every grown point is the car's, and lies beyond the frustum: left of the image.
        const Transform T_lidar_object = cut.T_object_lidar.inverse(Eigen::Isometry);
        int beyond = 0;
        for (Eigen::Index k = 0; k < grown.cols(); ++k) {
            const Eigen::Vector3d p = T_lidar_object * grown.col(k).cast<double>();
            EXPECT_TRUE(BoxContains(frame.car, p, 0.05)) << p.transpose();
            const Eigen::Vector3d p_cam = camera.T_cam_lidar * p;
            beyond += p_cam.z() <= 0.0 || ProjectCameraPoint(camera.K, p_cam).x() < 0.0;
        }
        // (A few may be the frustum's own: points DBSCAN left out of the cluster.)
        EXPECT_GE(beyond, 0.9 * double(grown.cols()));
        EXPECT_EQ(cut.anchor.outline.cluster_points, cut.cluster_points);
        // Training describes the right candidate even when another was chosen: its outline
        // keeps the grown points (Candidate() describes it again from the candidate).
        ASSERT_GE(cut.chosen_candidate, 0);
        ObjectObservation other_chosen = cut;
        other_chosen.chosen_candidate = -1;
        const TrainingSample sample = Detector(config).Sample(other_chosen, frame.car);
        ASSERT_EQ(sample.described, std::vector<int>{cut.chosen_candidate});
        ASSERT_EQ(sample.outlines.size(), 1u);
        EXPECT_EQ(sample.outlines[0].grown.cols(), grown.cols());

        config.front_choice.scan_growth.reach = 0.0;
        const ObjectObservation off =
            Detector(config).Observe(frame.points, {camera}, {{0, *box2d, 1.0}}, nullptr)[0];
        EXPECT_EQ(off.anchor.outline.grown.cols(), 0);
        EXPECT_TRUE(off.anchor.outline.points == cut.anchor.outline.points);
    }
    // A car the image holds whole: no growth (truncated_only).
    const SyntheticFrame whole = MakeFrame(&rng, 0.08, false, 0.05, Eigen::Vector2d(14.0, 1.0));
    const auto box2d = ProjectBoxToImage(whole.car, camera);
    ASSERT_TRUE(box2d.has_value());
    ASSERT_GT(box2d->x1, kImageBorderMargin);
    const ObjectObservation o =
        Detector(FastConfig()).Observe(whole.points, {camera}, {{0, *box2d, 1.0}}, nullptr)[0];
    EXPECT_GT(o.cluster_points, 100);
    EXPECT_EQ(o.anchor.outline.grown.cols(), 0);
}

// A car 90 m ahead seen by a sparse LiDAR (0.8 m between points): no point has 20 neighbours
// within eps, so a fixed min_samples finds no cluster; the range-adapted one finds the car.
// The front check reads heights above the ground and headings against the frustum's ray: only
// the object frame has them, so any other frame is refused by name; off, the LiDAR frame is fine.
TEST(Detector, RefusesABadTypicalSizeOrClusterSplit) {
    for (const double size : {0.0, -2.0, std::numeric_limits<double>::quiet_NaN()}) {
        DetectorConfig config;
        config.anchor_width = size;
        EXPECT_THROW(Detector{config}, std::invalid_argument) << size;
    }
    DetectorConfig config;
    config.split.eps_ratio = 1.0;
    EXPECT_THROW(Detector{config}, std::invalid_argument);
    config.split.eps_ratio = 0.4;
    config.split.max_growth = 0.0;
    EXPECT_THROW(Detector{config}, std::invalid_argument);
}

// The checks are on by default, but only the object frame has their cues: in the LiDAR frame
// (the paper's) a configuration with them is refused, naming them, and InLidarFrame turns them off.
TEST(Detector, TheChecksNeedTheObjectFrame) {
    DetectorConfig config;
    EXPECT_GT(config.front_choice.min_points, 0);
    EXPECT_GT(Detector(config).config().front_choice.min_points, 0);
    EXPECT_GT(Detector(config).config().axis_choice.min_points, 0);
    config.frame = ObjectFrame::kLidar;
    try {
        Detector{config};
        ADD_FAILURE() << "the LiDAR frame with the checks on was accepted";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("front_choice/min_points"), std::string::npos)
            << e.what();
    }
    EXPECT_THROW(ClassModel{config}, std::invalid_argument);
    const DetectorConfig lidar = DetectorConfig().InLidarFrame();
    EXPECT_EQ(lidar.frame, ObjectFrame::kLidar);
    EXPECT_EQ(Detector(lidar).config().front_choice.min_points, 0);
    EXPECT_EQ(Detector(lidar).config().axis_choice.min_points, 0);
    DetectorConfig lidar_classes = lidar;
    lidar_classes.classes = {"car", "truck"};
    EXPECT_EQ(Detector(lidar_classes).models().size(), 2u);
    // Per class, in the object frame: vehicles are checked, walkers and cycles are not.
    config.frame = ObjectFrame::kObject;
    config.classes = {"car", "truck", "pedestrian", "bicycle"};
    const Detector per_class(config);
    const std::vector<int> expected = {10, 10, 0, 0};
    for (size_t k = 0; k < expected.size(); ++k) {
        EXPECT_EQ(per_class.models()[k].config().front_choice.min_points, expected[k])
            << config.classes[k];
        EXPECT_EQ(per_class.models()[k].config().axis_choice.min_points > 0, expected[k] > 0)
            << config.classes[k];
    }
    EXPECT_EQ(Detector(DetectorConfig::Paper()).config().axis_choice.min_points, 0);
    // A repeated class is refused.
    config.classes = {"car", "car"};
    EXPECT_THROW(Detector{config}, std::invalid_argument);
}

TEST(Detector, RangeAdaptedSegmentationFindsASparseFarCar) {
    Box3D car;
    car.center = {90.0, 1.0, -1.8 + 0.8};
    car.l = 4.5;
    car.w = 1.8;
    car.h = 1.6;
    std::vector<Eigen::Vector3f> cloud;
    for (double x = 2.0; x < 110.0; x += 1.0)  // sparse ground, plane-fitted within 30 m
        for (double y = -6.0; y < 6.0; y += 1.0) cloud.push_back(Eigen::Vector3f(x, y, -1.8f));
    for (double y = -0.9; y <= 0.9; y += 0.8)  // the rear face and one long side
        for (double z = -1.7; z <= -0.2; z += 0.8) {
            cloud.push_back(Eigen::Vector3f(87.75f, float(1.0 + y), float(z)));
        }
    for (double x = -2.25; x <= 2.25; x += 0.8)
        for (double z = -1.7; z <= -0.2; z += 0.8) {
            cloud.push_back(Eigen::Vector3f(float(90.0 + x), 0.1f, float(z)));
        }
    Points points(3, Eigen::Index(cloud.size()));
    for (size_t i = 0; i < cloud.size(); ++i) points.col(Eigen::Index(i)) = cloud[i];
    const PinholeCamera camera = ForwardCamera();
    const auto box2d = ProjectBoxToImage(car, camera);
    ASSERT_TRUE(box2d.has_value());

    DetectorConfig config = FastConfig();
    config.dbscan.reference_depth = 0.0;
    config.dbscan.reference_scan_points = 0;  // the range alone (this cloud is a small scan)
    const auto fixed = Detector(config).Observe(points, {camera}, {{0, *box2d, 1.0}});
    EXPECT_TRUE(fixed[0].fallback);
    // The scan's own sparseness (1700-odd points) lowers min_samples too.
    config.dbscan.reference_scan_points = 100000;
    EXPECT_FALSE(Detector(config).Observe(points, {camera}, {{0, *box2d, 1.0}})[0].fallback);
    config.dbscan.reference_scan_points = 0;
    config.dbscan.reference_depth = 20.0;
    const auto adapted = Detector(config).Observe(points, {camera}, {{0, *box2d, 1.0}});
    EXPECT_FALSE(adapted[0].fallback);
    EXPECT_EQ(adapted[0].clusters, 1);
    EXPECT_GE(adapted[0].cluster_points, 15);
    EXPECT_LT((adapted[0].centroid - car.center).head<2>().norm(), 1.5);
}

// Training under the learned rule fits the box learners on each object's right cluster. With a
// scorer that cannot tell candidates apart (the "mean" learner: every candidate scores the same,
// so the largest, the dense clutter, wins), fitting on the chosen cluster learns boxes 6 m in
// front of the clutter; fitting on the right one learns the car.
TEST(Detector, LearnedRuleFitsTheBoxLearnersOnTheRightCluster) {
    std::mt19937_64 rng(11);
    const PinholeCamera camera = ForwardCamera();
    DetectorConfig config = FastConfig();
    config.scorer.learner.kind = "mean";
    Detector probe(config);
    std::vector<ObjectObservation> train, test;
    std::vector<Box3D> train_boxes, test_boxes;
    while (train.size() < 60 || test.size() < 20) {
        const bool for_training = train.size() < 60;
        const SyntheticFrame frame = MakeFrame(&rng, 0.08, for_training, 0.025);
        const auto box2d = ProjectBoxToImage(frame.car, camera);
        if (!box2d) continue;
        ObjectObservation o = probe.Observe(frame.points, {camera}, {{0, *box2d, 1.0}})[0];
        if (for_training) {
            // The clutter is the largest candidate, so the scorer's pick is the wrong one.
            if (o.candidates.size() < 2 || RightCandidate(o.candidates, frame.car) != 1) continue;
            train.push_back(std::move(o));
            train_boxes.push_back(frame.car);
        } else {
            test.push_back(std::move(o));  // no clutter: one candidate, the car
            test_boxes.push_back(frame.car);
        }
    }
    std::vector<const ObjectObservation*> pointers;
    for (const auto& o : train) pointers.push_back(&o);
    auto mean_centre_error = [&](bool fit_on_right) {
        DetectorConfig c = config;
        c.scorer.fit_on_right_cluster = fit_on_right;
        Detector detector(c);
        detector.Fit(pointers, train_boxes);
        double error = 0.0;
        for (size_t i = 0; i < test.size(); ++i) {
            error += (detector.Regress(test[i], 1.0).box.center - test_boxes[i].center).norm();
        }
        return error / double(test.size());
    };
    EXPECT_LT(mean_centre_error(true), 1.0);
    EXPECT_GT(mean_centre_error(false), 3.0);
}

// The learned detection confidence: frustums whose car left no point (only clutter behind it)
// must score far below those holding their car, on held-out frames; the model file keeps it, and
// a file without one ("detection_confidence": null) scores by the point count alone.
void CheckLearnedConfidence(bool per_class) {
    std::mt19937_64 rng(5);
    const PinholeCamera camera = ForwardCamera();
    DetectorConfig config = FastConfig();
    if (per_class) config.classes = {"car"};
    Detector detector(config);
    // A per-class detector keeps the confidence in its class's model.
    auto confidence_of = [&](const Detector& d) -> const ClusterScorer& {
        return d.models().at(0).confidence();
    };
    std::vector<ObjectObservation> observations;
    std::vector<Box3D> boxes;
    std::vector<bool> hidden;
    while (observations.size() < 200) {
        const bool hide = observations.size() % 3 == 2;
        // The hidden cars' clutter is denser than any car: the point count alone would rank
        // those frustums first.
        SyntheticFrame frame = MakeFrame(&rng, 0.08, /*clutter=*/true, hide ? 0.02 : 0.05);
        const auto box2d = ProjectBoxToImage(frame.car, camera);
        if (!box2d) continue;
        if (hide) {  // the car is there (its 2D box) but the LiDAR has none of its points
            std::vector<Eigen::Index> kept;
            for (Eigen::Index i = 0; i < frame.points.cols(); ++i) {
                if (!BoxContains(frame.car, frame.points.col(i).cast<double>(), 0.1))
                    kept.push_back(i);
            }
            frame.points = Points(frame.points(Eigen::all, kept));
        }
        const Proposal2D proposal(0, *box2d, 1.0, per_class ? "car" : "");
        observations.push_back(detector.Observe(frame.points, {camera}, {proposal})[0]);
        boxes.push_back(frame.car);
        hidden.push_back(hide);
    }
    const size_t n_train = 150;
    std::vector<const ObjectObservation*> train(n_train);
    for (size_t i = 0; i < n_train; ++i) train[i] = &observations[i];
    detector.Fit(train, std::vector<Box3D>(boxes.begin(), boxes.begin() + n_train));
    ASSERT_TRUE(confidence_of(detector).fitted());

    const auto dir = testing::ScratchDir(per_class ? "confidence_class_model" : "confidence_model");
    const std::string path = (dir / "model.json").string();
    SaveModel(path, detector, TrainingRecord{});
    const Detector loaded = LoadModel(path);
    std::ifstream in(path);
    nlohmann::json saved = nlohmann::json::parse(in);
    // A model trained with nothing to learn the confidence from stores null.
    nlohmann::json& parts = per_class ? saved.at("class_models").at(0) : saved;
    ASSERT_FALSE(parts.at("detection_confidence").is_null());
    parts["detection_confidence"] = nullptr;
    const std::string old_path = (dir / "without.json").string();
    std::ofstream(old_path) << saved.dump();
    const Detector old = LoadModel(old_path);
    EXPECT_TRUE(confidence_of(loaded).fitted());
    EXPECT_FALSE(confidence_of(old).fitted());

    std::vector<double> shown_scores, hidden_scores;
    for (size_t i = n_train; i < observations.size(); ++i) {
        const Detection d = detector.Regress(observations[i], 1.0);
        EXPECT_EQ(loaded.Regress(observations[i], 1.0).score, d.score);
        // Without the confidence: the same box, scored by its point count alone; the confidence
        // only ever lowers that score, to no less than its floor.
        const Detection by_points = old.Regress(observations[i], 1.0);
        EXPECT_EQ(by_points.box.center, d.box.center);
        EXPECT_GT(by_points.score, 0.5);
        EXPECT_LE(d.score, by_points.score);
        EXPECT_GE(d.score, kMinConfidence * by_points.score - 1e-12);
        (hidden[i] ? hidden_scores : shown_scores).push_back(d.score);
    }
    ASSERT_GE(hidden_scores.size(), 10u);
    int ordered = 0, pairs = 0;
    for (const double h : hidden_scores) {
        for (const double v : shown_scores) {
            ordered += h < v;
            ++pairs;
        }
    }
    EXPECT_GE(ordered, pairs * 9 / 10) << ordered << " of " << pairs << " pairs ordered";
    int by_points_ordered = 0;
    for (size_t i = n_train; i < observations.size(); ++i) {
        for (size_t j = n_train; j < observations.size(); ++j) {
            if (hidden[i] && !hidden[j]) {
                by_points_ordered += old.Regress(observations[i], 1.0).score <
                                     old.Regress(observations[j], 1.0).score;
            }
        }
    }
    EXPECT_LE(by_points_ordered, pairs / 10) << "the point count alone should not tell them apart";
}

TEST(Detector, LearnedConfidenceScoresDownFrustumsWithoutTheirObject) {
    CheckLearnedConfidence(false);
}

TEST(Detector, LearnedConfidenceOfAClassModel) { CheckLearnedConfidence(true); }

TEST(Detector, EmptyFrustumAndUntrainedUse) {
    const PinholeCamera camera = ForwardCamera();
    Detector detector(FastConfig());
    const auto observations =
        detector.Observe(Points(3, 0), {camera}, {{0, {700, 400, 900, 500}, 1}});
    ASSERT_EQ(observations.size(), 1u);
    EXPECT_TRUE(observations[0].empty);
    EXPECT_EQ(observations[0].frustum_points, 0);
    EXPECT_THROW(detector.Regress(observations[0], 1.0), std::logic_error);
    EXPECT_THROW(detector.Observe(Points(3, 0), {camera}, {{3, {0, 0, 1, 1}, 1}}),
                 std::invalid_argument);
}

class TrainedDetector : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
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
    static void TearDownTestSuite() { delete detector_; }

    static Detector* detector_;
    static std::vector<ObjectObservation> train_;  // observed by the untrained detector
    static std::vector<Box3D> train_boxes_;
    static std::vector<ObjectObservation> test_;
    static std::vector<Box3D> test_boxes_;
    static std::vector<Proposal2D> test_proposals_;
    static std::vector<Points> test_clouds_;
};
Detector* TrainedDetector::detector_ = nullptr;
std::vector<ObjectObservation> TrainedDetector::train_;
std::vector<Box3D> TrainedDetector::train_boxes_;
std::vector<ObjectObservation> TrainedDetector::test_;
std::vector<Box3D> TrainedDetector::test_boxes_;
std::vector<Proposal2D> TrainedDetector::test_proposals_;
std::vector<Points> TrainedDetector::test_clouds_;

TEST_F(TrainedDetector, RecoversHeldOutCars) {
    ASSERT_TRUE(detector_->fitted());
    double iou = 0.0, centre_error = 0.0;
    for (size_t i = 0; i < test_.size(); ++i) {
        const Detection d = detector_->Regress(test_[i], 1.0);
        iou += BevIou(d.box, test_boxes_[i]);
        centre_error += (d.box.center - test_boxes_[i].center).head<2>().norm();
        EXPECT_GT(d.score, 0.0);
        EXPECT_TRUE(IsValidBox(d.box));
    }
    EXPECT_GT(iou / test_.size(), 0.5);
    EXPECT_LT(centre_error / test_.size(), 0.6);
    // A trained detector's observations keep a bounded sample of each candidate's points.
    for (size_t i = 0; i < 10; ++i) {
        const auto observed =
            detector_->Observe(test_clouds_[i], {ForwardCamera()}, {test_proposals_[i]});
        EXPECT_FALSE(observed[0].choice_deferred);
        for (const ClusterCandidate& c : observed[0].candidates) EXPECT_LE(c.points.cols(), 512);
    }
    // Detect = Observe + Regress.
    const auto detections =
        detector_->Detect(test_clouds_[0], {ForwardCamera()}, {test_proposals_[0]});
    ASSERT_EQ(detections.size(), 1u);
    EXPECT_NEAR((detections[0].box.center - detector_->Regress(test_[0], 1.0).box.center).norm(),
                0.0, 1e-9);
}

// The front check trains on each object's in-sample box and on jittered copies of it (seeded):
// the copies change what it learns, and the same seed learns the same.
std::vector<double> PredictionsOn(const Learner& learner, const Eigen::MatrixXd& rows) {
    std::vector<double> out;
    for (Eigen::Index r = 0; r < rows.rows(); ++r) {
        out.push_back(learner.Predict(rows.row(r).transpose()));
    }
    return out;
}

TEST_F(TrainedDetector, TheFrontCheckTrainsOnSeededJitteredCopies) {
    // Two learners that predict alike on 200 random cue rows are taken for the same.
    std::srand(3);
    const Eigen::MatrixXd probe = Eigen::MatrixXd::Random(200, kNumFrontCues) * 3.0;
    std::vector<const ObjectObservation*> pointers;
    for (const auto& o : train_) pointers.push_back(&o);
    const auto trained = [&](int copies, uint64_t seed) {
        DetectorConfig config = FastConfig();
        config.front_choice.jitter_copies = copies;
        config.front_choice.jitter_seed = seed;
        Detector detector(config);
        detector.Fit(pointers, train_boxes_);
        EXPECT_TRUE(detector.models().front().front_chooser().fitted());
        return PredictionsOn(*detector.models().front().front_chooser().learner(), probe);
    };
    const std::vector<double> with_copies = trained(2, 1);
    // The fixture's detector, trained alike (the default copies and seed): the same learner.
    EXPECT_EQ(with_copies,
              PredictionsOn(*detector_->models().front().front_chooser().learner(), probe));
    EXPECT_NE(trained(2, 2), with_copies);
    EXPECT_NE(trained(0, 1), with_copies);
    DetectorConfig bad = FastConfig();
    bad.front_choice.jitter_copies = -1;
    EXPECT_THROW(Detector{bad}, std::invalid_argument);
    bad.front_choice.jitter_copies = kMaxJitterCopies + 1;
    EXPECT_THROW(Detector{bad}, std::invalid_argument);
    bad = FastConfig();
    bad.front_choice.jitter_along = std::nan("");
    EXPECT_THROW(Detector{bad}, std::invalid_argument);
    bad = FastConfig();
    bad.front_choice.jitter_yaw = -0.1;
    EXPECT_THROW(Detector{bad}, std::invalid_argument);
    bad = FastConfig();
    bad.front_choice.scan_growth.link = 0.0;
    EXPECT_THROW(Detector{bad}, std::invalid_argument);
}

// Step 4's box fit on a whole detector: each box either equals the box of the same detector
// without the fit, or lies on that box's viewing ray and holds >= 90 % of its cluster (BEV).
TEST_F(TrainedDetector, BoxFitMovesBoxesAlongTheirRayOntoTheirCluster) {
    DetectorConfig off_config = FastConfig();
    off_config.box_fit.min_share = 0.0;
    Detector off(off_config);
    std::vector<const ObjectObservation*> pointers;
    for (const auto& o : train_) pointers.push_back(&o);
    off.Fit(pointers, train_boxes_);
    int moved = 0;
    for (size_t i = 0; i < test_clouds_.size(); ++i) {
        std::vector<ObjectTrace> traces;
        const auto observed = detector_->Observe(test_clouds_[i], {ForwardCamera()},
                                                 {test_proposals_[i]}, nullptr, &traces);
        const Box3D with_fit = detector_->Regress(observed[0], 1.0).box;
        const Box3D without = off.Regress(observed[0], 1.0).box;
        // The axis stays; the front check, which reads the fitted box's ends, may turn it round.
        EXPECT_NEAR(std::abs(std::sin(with_fit.yaw - without.yaw)), 0.0, 1e-12);
        EXPECT_EQ(with_fit.l, without.l);
        EXPECT_EQ(with_fit.center.z(), without.center.z());
        if (with_fit.center == without.center) continue;
        ++moved;
        const Eigen::Vector2d ray = without.center.head<2>().normalized();
        const Eigen::Vector2d shift = (with_fit.center - without.center).head<2>();
        EXPECT_NEAR(shift.x() * ray.y() - shift.y() * ray.x(), 0.0, 1e-6) << "object " << i;
        // The fit's promise is on the footprint, the cluster's even subsample.
        Points chosen(3, Eigen::Index(traces[0].chosen.size()));
        for (size_t k = 0; k < traces[0].chosen.size(); ++k)
            chosen.col(Eigen::Index(k)) = test_clouds_[i].col(traces[0].chosen[k]);
        BevFootprint footprint;
        FootprintOf(chosen, &footprint);
        Box3D tall = with_fit;  // BEV only
        tall.h = 1e6;
        int inside = 0;
        for (Eigen::Index k = 0; k < footprint.cols(); ++k) {
            const Eigen::Vector2d p = footprint.col(k).cast<double>();
            inside += BoxContains(tall, Eigen::Vector3d(p.x(), p.y(), tall.center.z()), 1e-4);
        }
        EXPECT_GE(inside, 0.9 * double(footprint.cols()) - 1e-9) << "object " << i;
    }
    EXPECT_GT(moved, 0);  // 28 of the 40 when written: the case is exercised
}

// The frame's points as a strided view (the x, y, z rows of a 4 x N block, numpy's (N, 4)
// layout) give exactly the boxes of the packed points: no stage assumes the packed layout.
TEST_F(TrainedDetector, StridedPointsGiveThePackedBoxes) {
    for (size_t i = 0; i < 10; ++i) {
        const Points& packed = test_clouds_[i];
        Eigen::Matrix4Xf wide = Eigen::Matrix4Xf::Constant(4, packed.cols(), 1e6f);
        wide.topRows<3>() = packed;
        const Eigen::Map<const Points, Eigen::Unaligned, Eigen::OuterStride<>> view(
            wide.data(), 3, wide.cols(), Eigen::OuterStride<>(4));
        const auto expected = detector_->Detect(packed, {ForwardCamera()}, {test_proposals_[i]});
        const auto actual = detector_->Detect(view, {ForwardCamera()}, {test_proposals_[i]});
        ASSERT_EQ(actual.size(), 1u);
        EXPECT_EQ(actual[0].box.center, expected[0].box.center) << "frame " << i;
        EXPECT_EQ(actual[0].box.yaw, expected[0].box.yaw) << "frame " << i;
        EXPECT_EQ(actual[0].box.l, expected[0].box.l) << "frame " << i;
        EXPECT_EQ(actual[0].score, expected[0].score) << "frame " << i;
    }
}

// Where clutter sits behind the car on the axis, the nearest-to-axis rule takes the clutter; the
// learned choice (trained on the training frames' right clusters) takes the car.
TEST_F(TrainedDetector, LearnedChoiceTakesTheCarWhereTheAxisRuleTakesTheClutter) {
    ASSERT_TRUE(detector_->models().front().scorer().fitted());
    int with_choice = 0, rule_right = 0, learned_right = 0;
    for (size_t i = 0; i < test_.size(); ++i) {
        const ObjectObservation& o = test_[i];
        if (o.candidates.size() < 2) continue;
        EXPECT_TRUE(o.choice_deferred);  // observed before training
        const int right = RightCandidate(o.candidates, test_boxes_[i]);
        ASSERT_GE(right, 0);
        ++with_choice;
        rule_right += o.chosen_candidate == right;  // the provisional nearest-to-axis pick
        const Detection d = detector_->Regress(o, 1.0);
        EXPECT_EQ(d.candidate, detector_->ChosenCandidate(o));
        learned_right += d.candidate == right;
    }
    EXPECT_GE(with_choice, 15);  // the frames with clutter
    EXPECT_LE(rule_right, with_choice / 2);
    EXPECT_GE(learned_right, with_choice * 9 / 10);
}

// Training from an observation store: the samples of the training observations, written and read
// back, fit a detector that predicts exactly what the one fitted on the observations does; also
// with the box learners fit on the chosen cluster (every candidate described, chosen at Fit).
TEST_F(TrainedDetector, FitFromAStoreReadBackIsTheSameDetector) {
    const std::filesystem::path dir = testing::ScratchDir("detector_store");
    for (const bool on_right : {true, false}) {
        DetectorConfig config = FastConfig();
        config.scorer.fit_on_right_cluster = on_right;
        Detector direct(config);
        std::vector<const ObjectObservation*> pointers;
        for (const auto& o : train_) pointers.push_back(&o);
        direct.Fit(pointers, train_boxes_);

        const Detector untrained(config);
        ObservationStore store;
        store.config = config;
        for (size_t i = 0; i < train_.size(); ++i) {
            store.objects.push_back(
                {"scene", "sample", std::to_string(i), "CAM", "car", int64_t(i), 0});
            store.samples.push_back(untrained.Sample(train_[i], train_boxes_[i]));
            if (!on_right && !train_[i].candidates.empty()) {
                EXPECT_EQ(store.samples.back().described.size(), train_[i].candidates.size());
            }
        }
        const std::string path = (dir / (on_right ? "right" : "chosen")).string();
        WriteObservationStore(path, store);
        const ObservationStore read = ReadObservationStore(path);
        Detector from_store(read.config);
        from_store.Fit(read.samples);
        // The outlines made the trip: the front check trains from the store too.
        EXPECT_TRUE(direct.models().front().front_chooser().fitted());
        EXPECT_TRUE(from_store.models().front().front_chooser().fitted());
        for (size_t i = 0; i < test_.size(); ++i) {
            const Box3D a = direct.Regress(test_[i], 1.0).box;
            const Box3D b = from_store.Regress(test_[i], 1.0).box;
            EXPECT_EQ(a.center, b.center) << i;
            EXPECT_EQ(a.yaw, b.yaw) << i;
            EXPECT_EQ(a.l, b.l) << i;
        }
    }
}

TEST_F(TrainedDetector, EmptyFrustumGetsThePriorBox) {
    ObjectObservation empty;
    empty.empty = true;
    empty.axis.origin = Eigen::Vector3d::Zero();
    empty.axis.direction = Eigen::Vector3d::UnitX();
    const Detection d = detector_->Regress(empty, 1.0);
    EXPECT_TRUE(d.empty);
    EXPECT_NEAR(d.box.center.x(), detector_->models().front().prior().depth, 1e-12);
    EXPECT_GT(detector_->models().front().prior().depth, 8.0);
    EXPECT_LT(detector_->models().front().prior().depth, 25.0);
    EXPECT_LT(d.score, 0.05);
}

// The axis check takes the rectangle's edge where the learned axis is off, and says so.
TEST_F(TrainedDetector, TheAxisCheckRecordsWhereTheHeadingCameFrom) {
    int from_shape = 0;
    double learned_error = 0.0, checked_error = 0.0;
    DetectorConfig off = detector_->config();
    off.axis_choice.min_points = 0;
    for (size_t i = 0; i < test_.size(); ++i) {
        const Detection d = detector_->Regress(test_[i], 1.0);
        from_shape += d.heading_source == HeadingSource::kShapeLong ||
                      d.heading_source == HeadingSource::kShapeShort;
        checked_error += HeadingDifferenceModPi(d.box.yaw, test_boxes_[i].yaw);
    }
    // The same parts without the check: the learned axis throughout.
    const ClassModel& m = detector_->models().front();
    const ClassModel unchecked(off, {m.features(), m.regressor(), m.prior(), m.scorer(),
                                     m.confidence(), m.front_chooser(), m.axis_chooser()});
    for (size_t i = 0; i < test_.size(); ++i) {
        const Detection d = unchecked.Regress(test_[i], 1.0);
        EXPECT_EQ(d.heading_source, HeadingSource::kLearned);
        learned_error += HeadingDifferenceModPi(d.box.yaw, test_boxes_[i].yaw);
    }
    EXPECT_GT(from_shape, 0);
    // On the fixture's clean cars the check does not make the axis worse.
    EXPECT_LE(checked_error, learned_error + 0.05 * double(test_.size()));
}

TEST_F(TrainedDetector, ModelFileReproducesTheDetector) {
    const auto dir = testing::ScratchDir("model_file");
    const std::string path = (dir / "model.json").string();
    TrainingRecord record;
    record.dataset = "synthetic";
    record.instances = 150;
    SaveModel(path, *detector_, record);
    TrainingRecord loaded_record;
    const Detector loaded = LoadModel(path, &loaded_record);
    EXPECT_EQ(loaded_record.dataset, "synthetic");
    EXPECT_EQ(loaded_record.instances, 150);
    ASSERT_TRUE(
        loaded.models().front().scorer().fitted());  // the learned cluster choice is in the file
    ASSERT_TRUE(detector_->models().front().front_chooser().fitted());
    ASSERT_TRUE(loaded.models().front().front_chooser().fitted());  // and the front check
    ASSERT_TRUE(detector_->models().front().axis_chooser().fitted());
    ASSERT_TRUE(loaded.models().front().axis_chooser().fitted());  // and the axis check
    int with_margin = 0;
    for (size_t i = 0; i < test_.size(); ++i) {
        const Detection d = detector_->Regress(test_[i], 1.0);
        EXPECT_EQ(loaded.Regress(test_[i], 1.0).heading_source, d.heading_source);
        EXPECT_NE(d.heading_source, HeadingSource::kPrior);  // every test car has points
        with_margin += d.front_margin > 0.0;
        EXPECT_EQ(loaded.Regress(test_[i], 1.0).front_margin, d.front_margin);
        const Box3D a = d.box;
        const Box3D b = loaded.Regress(test_[i], 1.0).box;
        EXPECT_NEAR((a.center - b.center).norm(), 0.0, 1e-9);
        EXPECT_NEAR(a.yaw, b.yaw, 1e-9);
        EXPECT_NEAR(a.l, b.l, 1e-9);
    }
    EXPECT_GT(with_margin, 0);  // the check ran on the held-out objects
    // The check's training copies are in the file; a file from before them reads none (they
    // only shape training) and detects alike.
    EXPECT_EQ(loaded.config().front_choice.jitter_copies, 2);
    EXPECT_EQ(loaded.config().front_choice.jitter_along, 0.5);
    EXPECT_EQ(loaded.config().front_choice.jitter_yaw, 0.15);
    {
        std::ifstream saved_in(path);
        nlohmann::json saved = nlohmann::json::parse(saved_in);
        for (const char* field :
             {"jitter_copies", "jitter_along", "jitter_yaw", "jitter_seed", "scan_growth"}) {
            ASSERT_EQ(saved.at("config").at("front_choice").erase(field), 1u) << field;
        }
        const std::string older = (dir / "older.json").string();
        std::ofstream(older) << saved.dump();
        const Detector old = LoadModel(older);
        EXPECT_EQ(old.config().front_choice.jitter_copies, 0);
        EXPECT_EQ(old.config().front_choice.jitter_along, 0.0);
        // Before the scan growth: none (its check trained on the frustum's clusters alone).
        EXPECT_FALSE(old.config().front_choice.scan_growth.enabled());
        EXPECT_EQ(loaded.config().front_choice.scan_growth.reach, ScanGrowthConfig{}.reach);
        EXPECT_EQ(loaded.config().front_choice.scan_growth.min_height,
                  ScanGrowthConfig{}.min_height);
        for (size_t i = 0; i < test_.size(); ++i) {
            EXPECT_EQ(old.Regress(test_[i], 1.0).box.yaw, loaded.Regress(test_[i], 1.0).box.yaw);
        }
        // Before the axis check (2026-12-25): none, so every axis is the learned one.
        ASSERT_EQ(saved.erase("axis_chooser"), 1u);
        ASSERT_EQ(saved.at("config").erase("axis_choice"), 1u);
        const std::string before_axis = (dir / "before_axis.json").string();
        std::ofstream(before_axis) << saved.dump();
        const Detector no_axis = LoadModel(before_axis);
        EXPECT_EQ(no_axis.config().axis_choice.min_points, 0);
        EXPECT_FALSE(no_axis.models().front().axis_chooser().fitted());
        for (size_t i = 0; i < test_.size(); ++i) {
            EXPECT_EQ(no_axis.Regress(test_[i], 1.0).heading_source, HeadingSource::kLearned);
        }
        // Before the local ground (session 21): the cells' settings take their defaults.
        ASSERT_EQ(saved.at("config").at("ground").erase("local"), 1u);
        const std::string before_local = (dir / "before_local.json").string();
        std::ofstream(before_local) << saved.dump();
        const GroundConfig ground = LoadModel(before_local).config().ground;
        EXPECT_EQ(ground.method, GroundConfig::Method::kRansac);
        EXPECT_EQ(ground.local.cell_size, GroundConfig::Local{}.cell_size);
        EXPECT_EQ(ground.local.max_cell_points, GroundConfig::Local{}.max_cell_points);
    }

    // Damaged files are clear errors naming the file.
    std::ifstream in(path);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    auto expect_error = [&](const std::string& content, const std::string& fragment) {
        const std::string bad = (dir / "bad.json").string();
        std::ofstream(bad) << content;
        try {
            LoadModel(bad);
            ADD_FAILURE() << "no error for " << fragment;
        } catch (const DatasetError& e) {
            EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
        }
    };
    expect_error(text.substr(0, text.size() / 2), "not valid JSON");
    std::string other_version = text;
    const size_t at =
        other_version.find("\"format_version\":" + std::to_string(kModelFormatVersion));
    ASSERT_NE(at, std::string::npos);
    other_version.replace(at, 18, "\"format_version\":99");
    expect_error(other_version, "version 99");
    // An older file (version 3 had no boosted-trees settings) asks to retrain.
    other_version.replace(at, 19, "\"format_version\":3");
    expect_error(other_version, "retrain with this build");
    std::string no_eps = text;
    no_eps.replace(no_eps.find("\"eps\":"), 6, "\"ep5\":");
    expect_error(no_eps, "config field 'dbscan/eps' is missing");
    std::string unknown_learner = text;
    unknown_learner.replace(unknown_learner.find("\"learner\":\"svr\""), 15, "\"learner\":\"rvs\"");
    expect_error(unknown_learner, "unknown learner 'rvs'");
    expect_error("{\"format\":\"something-else\"}", "not a frustum3d model");
    std::string broken = text;
    broken.replace(broken.find("\"rho\":"), 6, "\"rh0\":");
    expect_error(broken, "damaged");
    // A cluster scorer whose cue scaler lost its values is damaged too.
    std::string bad_scorer = text;
    const size_t scorer_at = bad_scorer.find("\"cluster_scorer\":{");
    ASSERT_NE(scorer_at, std::string::npos);
    bad_scorer.replace(bad_scorer.find("\"mean\":", scorer_at), 7, "\"maen\":");
    expect_error(bad_scorer, "damaged");
    // Local ground cells of no size: refused on loading, not at the first frame.
    std::string no_cells = text;
    const size_t cells_at = no_cells.find("\"cell_size\":5.0");
    ASSERT_NE(cells_at, std::string::npos);
    no_cells.replace(cells_at, std::string("\"cell_size\":5.0").size(), "\"cell_size\":0.0");
    expect_error(no_cells, "cell_size");
    EXPECT_THROW(LoadModel((dir / "missing.json").string()), DatasetError);
}

}  // namespace
}  // namespace frustum3d

namespace frustum3d {
namespace {

TEST(ObjectFrame, TheRayIsPlusXAndHeightsCountFromTheGround) {
    FrustumAxis axis;
    axis.direction = Eigen::Vector3d(0.0, 1.0, 0.0);  // looking along LiDAR +y
    GroundPlane plane;
    plane.valid = true;
    plane.offset = 1.8;  // the road 1.8 m below the sensor
    const Transform T = ObjectFrameOf(axis, plane);
    EXPECT_TRUE((T * Eigen::Vector3d(0.0, 10.0, -1.8)).isApprox(Eigen::Vector3d(10.0, 0.0, 0.0)));
    EXPECT_TRUE((T.linear() * axis.direction).isApprox(Eigen::Vector3d::UnitX()));
    // Without a plane, heights stay the sensor's.
    plane.valid = false;
    EXPECT_NEAR((ObjectFrameOf(axis, plane) * Eigen::Vector3d(0, 10, -1.8)).z(), -1.8, 1e-12);

    // Boxes turn with the frame (the heading relative to the ray) and come back exactly.
    Box3D box;
    box.center = {1.0, 12.0, -1.0};
    box.w = 1.8, box.l = 4.4, box.h = 1.5;
    box.yaw = 2.0;
    const Box3D in_object = TransformBox(T, box);
    EXPECT_NEAR(in_object.yaw, 2.0 - M_PI / 2, 1e-12);
    EXPECT_TRUE(in_object.center.isApprox(Eigen::Vector3d(12.0, -1.0, 0.8)));
    EXPECT_NEAR(Iou3D(TransformBox(T.inverse(Eigen::Isometry), in_object), box), 1.0, 1e-9);
}

TEST(ObjectFrame, RayBlockIsTheBearingFromTheVehiclesForwardAxis) {
    FeatureConfig config;
    config.blocks = {"ray"};
    FeatureExtractor extractor(config);
    FeatureWorkspace workspace;
    FeatureContext context;
    context.ego_bearing = M_PI / 6;
    const Eigen::VectorXd raw = extractor.RawFeatures(Points(3, 0), &workspace, context);
    ASSERT_EQ(raw.size(), 2);
    EXPECT_NEAR(raw[0], 0.5, 1e-12);
    EXPECT_NEAR(raw[1], std::sqrt(3.0) / 2, 1e-12);
    Eigen::MatrixXd train(3, 2);
    train << 0, 1, 1, 0, 0.5, 0.5;
    extractor.Fit(train);
    const FeatureExtractor loaded =
        FeatureExtractor::FromParameters(config, {extractor.block(0).Save()});
    EXPECT_EQ(loaded.Transform(train), extractor.Transform(train));
}

}  // namespace
}  // namespace frustum3d

namespace frustum3d {
namespace {

// The proposal block sees the 2D box as angles and its truncation, as Observe fills them in.
TEST(ObjectFrame, ProposalBlockIsTheBoxInAnglesAndItsTruncation) {
    DetectorConfig config = FastConfig();
    config.features.blocks = {"proposal"};
    const Detector detector(config);
    const PinholeCamera camera = ForwardCamera();  // 1600 x 900, f = 1000, centre (800, 450)
    // A box cut by the image's left border, and one inside the image, each with a block of points
    // 10 m ahead in its frustum (image x = 800 - 1000 y / x, image y = 450 - 1000 z / x).
    const Box2D cut{0.0, 400.0, 300.0, 500.0}, inside{700.0, 350.0, 900.0, 550.0};
    std::vector<Eigen::Vector3f> cloud;
    for (double y = -0.5; y <= 0.5; y += 0.1)
        for (double z = -0.4; z <= 0.4; z += 0.1) {
            cloud.push_back(Eigen::Vector3d(10.0, y, z).cast<float>());
            cloud.push_back(Eigen::Vector3d(10.0, 6.5 + y, 0.5 * z).cast<float>());
        }
    Points points(3, Eigen::Index(cloud.size()));
    for (size_t i = 0; i < cloud.size(); ++i) points.col(Eigen::Index(i)) = cloud[i];
    const auto observations = detector.Observe(points, {camera}, {{0, cut, 1.0}, {0, inside, 1.0}});
    for (const ObjectObservation& o : observations) {
        ASSERT_FALSE(o.empty);
        const bool is_cut = &o == &observations[0];
        const Box2D& box = is_cut ? cut : inside;
        ASSERT_EQ(o.raw_features.size(), 8);
        const double left = std::atan((box.x1 - 800.0) / 1000.0);
        const double right = std::atan((box.x2 - 800.0) / 1000.0);
        EXPECT_NEAR(o.raw_features[0], right - left, 1e-12);
        EXPECT_NEAR(o.raw_features[2], 0.5 * (left + right), 1e-12);
        EXPECT_EQ(o.raw_features[4], is_cut ? 1.0 : 0.0);  // left border
        EXPECT_EQ(o.raw_features[5], 0.0);
        EXPECT_EQ(o.raw_features[7], 0.0);
    }
}

}  // namespace
}  // namespace frustum3d
