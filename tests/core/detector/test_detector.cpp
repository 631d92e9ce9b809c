// The composed pipeline on synthetic frames whose answer is known: ground + cars seen by one
// camera. Steps 1-3 must isolate the car; a trained detector must recover boxes of held-out cars;
// (the model file and the observation store reproducing it: tests/io/test_detector_files.cpp).

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "detector_scenes.hpp"
#include "frustum3d/core/detector/detector.hpp"
#include "frustum3d/core/geometry/object_frame.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

using testing::FastConfig;
using testing::ForwardCamera;  // 1600x900, f = 1000, at the origin
using testing::MakeFrame;
using testing::SyntheticFrame;
using testing::TrainedDetector;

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
    testing::AddVisibleFaces(car, 0.08, &points);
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
    const int near_points = testing::AddVisibleFaces(near_car, 0.08, &points);
    testing::AddVisibleFaces(far_car, 0.08, &points);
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
