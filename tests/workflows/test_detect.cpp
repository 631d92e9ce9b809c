// Detection over a dataset: duplicate merging (hand-built cases) and DetectDataset on the
// embedded fixture (every frame answered, one box per object even when several cameras see it),
// tracking, and the velocity from past scans (PastClouds) on PandaSet.
//
// Labels beside unit (tests/CMakeLists.txt; gtest patterns, ':' between):
// ctest-label real-data: NuScenesPandaset.*

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numbers>
#include <set>
#include <string>

#include "frustum3d/core/geometry/transform.hpp"
#include "frustum3d/core/tracking/scan_motion.hpp"
#include "frustum3d/datasets/fixture.hpp"
#include "frustum3d/datasets/nuscenes.hpp"
#include "frustum3d/workflows/detect.hpp"
#include "frustum3d/workflows/workflows.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

DetectedObject Object(const std::string& cls, double x, double y, double score, int camera = 0) {
    DetectedObject o;
    o.detection_class = cls;
    o.camera_index = camera;
    o.detection.box.center = {x, y, 0.0};
    o.detection.box.w = 1.8;
    o.detection.box.l = 4.5;
    o.detection.box.h = 1.6;
    o.detection.score = score;
    return o;
}

TEST(MergeDuplicates, KeepsTheBestScoredBoxOfEachObject) {
    std::vector<DetectedObject> objects = {
        Object("car", 10.0, 0.0, 0.5, 0),      // seen by camera 0 ...
        Object("car", 10.6, 0.3, 0.9, 1),      // ... and better by camera 1: 0.67 m apart
        Object("car", 10.0, 5.0, 0.7, 0),      // another car 5 m to the side
        Object("pedestrian", 10.2, 0.1, 0.4),  // another class at the same place: kept
        Object("car", 12.5, 0.0, 0.3, 2),      // 2.5 m behind the first, but BEV IoU 0.29: merged
    };
    DuplicateConfig config;
    EXPECT_EQ(MergeDuplicates(config, &objects), 2);
    ASSERT_EQ(objects.size(), 3u);
    // Kept in their original order.
    EXPECT_DOUBLE_EQ(objects[0].detection.score, 0.9);
    EXPECT_DOUBLE_EQ(objects[1].detection.score, 0.7);
    EXPECT_EQ(objects[2].detection_class, "pedestrian");
}

TEST(MergeDuplicates, DisabledOrTrivialInputIsUntouched) {
    std::vector<DetectedObject> objects = {Object("car", 0, 0, 0.5, 0),
                                           Object("car", 0, 0, 0.6, 1)};
    DuplicateConfig config;
    config.enabled = false;
    EXPECT_EQ(MergeDuplicates(config, &objects), 0);
    EXPECT_EQ(objects.size(), 2u);
    std::vector<DetectedObject> none;
    EXPECT_EQ(MergeDuplicates(DuplicateConfig{}, &none), 0);
    // Far apart with no overlap: both stay.
    config.enabled = true;
    objects = {Object("car", 0, 0, 0.5, 0), Object("car", 20, 0, 0.6, 1)};
    EXPECT_EQ(MergeDuplicates(config, &objects), 0);
}

TEST(MergeDuplicates, OverlappingBoxesFromOneCameraAreBothKept) {
    // Two cars one behind the other in one image: their boxes overlap in BEV, but one camera's
    // proposals are distinct objects.
    std::vector<DetectedObject> objects = {Object("car", 10.0, 0.0, 0.5, 0),
                                           Object("car", 10.5, 0.2, 0.9, 0)};
    EXPECT_EQ(MergeDuplicates(DuplicateConfig{}, &objects), 0);
    EXPECT_EQ(objects.size(), 2u);
    // The same pair from two cameras is one object.
    objects[1].camera_index = 1;
    EXPECT_EQ(MergeDuplicates(DuplicateConfig{}, &objects), 1);
}

TEST(DetectDataset, AnswersEveryFrameWithOneBoxPerObject) {
    const auto dir = testing::ScratchDir("detect_fixture");
    WriteTinyNuScenesFixture(dir.string());
    DatasetOptions options;
    options.version = "v1.0-tiny";
    options.filter.classes = {"car"};
    const auto dataset = OpenDataset("nuscenes", dir.string(), options);
    DetectorConfig config;
    config.features.esf.samples = 500;
    Detector detector(config);
    const CollectResult collected =
        CollectObjects(*dataset, detector, GtProposalConfig{}, InstanceFilter{}, 2);
    TrainDetector(AllObjects(collected.objects), &detector);

    GtProposalConfig best_camera, every_camera;
    best_camera.crop_frustums = every_camera.crop_frustums = false;
    every_camera.all_cameras = true;
    DetectRunConfig run_config;
    run_config.threads = 2;
    const DetectRunResult best = DetectDataset(
        *dataset, detector, [&](const Frame& f) { return GenerateGtProposals(f, best_camera); },
        run_config);
    const DetectRunResult every = DetectDataset(
        *dataset, detector, [&](const Frame& f) { return GenerateGtProposals(f, every_camera); },
        run_config);
    ASSERT_EQ(best.frames.size(), dataset->NumFrames());
    ASSERT_EQ(every.frames.size(), dataset->NumFrames());
    EXPECT_GT(every.proposals, best.proposals);  // some cars are seen by two cameras
    for (size_t f = 0; f < best.frames.size(); ++f) {
        const FrameDetections& a = best.frames[f];
        const FrameDetections& b = every.frames[f];
        EXPECT_EQ(a.token, b.token);
        EXPECT_EQ(a.merged, 0);
        // Every object answered once in either case: the same annotations, each once.
        std::map<int, int> seen_best, seen_every;
        for (const DetectedObject& o : a.objects) ++seen_best[o.annotation_index];
        for (const DetectedObject& o : b.objects) ++seen_every[o.annotation_index];
        EXPECT_EQ(seen_best, seen_every) << "frame " << a.token;
        for (const auto& [annotation, count] : seen_every) EXPECT_EQ(count, 1);
        for (const DetectedObject& o : a.objects) {
            EXPECT_EQ(o.detection_class, "car");
            EXPECT_GT(o.detection.score, 0.0);
            EXPECT_LE(o.detection.score, 1.0);
        }
    }
    EXPECT_EQ(every.detections, best.detections);
    EXPECT_EQ(every.merged, every.proposals - best.proposals);
}

}  // namespace
}  // namespace frustum3d

namespace frustum3d {
namespace {

// A scene of `frames` samples at 10 Hz with one car driving 8 m/s along global x, seen from a
// LiDAR that is itself moved 5 m along y (so the global frame matters), and a parked car.
DetectRunResult DrivingScene(const std::string& scene, int frames, int64_t t0_us) {
    DetectRunResult run;
    for (int k = 0; k < frames; ++k) {
        FrameDetections frame;
        frame.token = scene + "-" + std::to_string(k);
        frame.scene = scene;
        frame.timestamp = t0_us + 100000 * k;
        frame.T_global_lidar = Transform::Identity();
        frame.T_global_lidar.translation() = Eigen::Vector3d(0.0, 5.0, 0.0);
        frame.objects = {Object("car", 0.8 * k, 0.0, 0.9), Object("car", 20.0, -6.0, 0.8)};
        run.frames.push_back(frame);
    }
    return run;
}

TEST(TrackObjects, VelocitiesAndIdsThroughEachScene) {
    DetectRunResult run = DrivingScene("a", 6, 1000000);
    const DetectRunResult other = DrivingScene("b", 6, 5000000);
    run.frames.insert(run.frames.begin(), other.frames.rbegin(), other.frames.rend());  // shuffled
    EXPECT_EQ(TrackObjects(TrackerConfig{}, &run), 2);
    std::set<int> ids;
    for (const FrameDetections& frame : run.frames) {
        const int k = std::stoi(frame.token.substr(2));
        const DetectedObject& moving = frame.objects[0];
        const DetectedObject& parked = frame.objects[1];
        ids.insert(moving.track_id);
        ids.insert(parked.track_id);
        // A velocity once the track spans min_velocity_span (0.4 s): from the fifth sample.
        EXPECT_EQ(moving.velocity_known, k >= 4) << frame.token;
        if (k >= 4) {
            EXPECT_NEAR(moving.velocity_global.x(), 8.0, 1e-6);
            EXPECT_NEAR(moving.velocity_global.y(), 0.0, 1e-6);
            EXPECT_NEAR(parked.velocity_global.norm(), 0.0, 1e-6);
        }
    }
    EXPECT_EQ(ids.size(), 4u);  // two tracks per scene, ids unique across scenes
    // The boxes' headings (0: along +x, the motion) are left as they are.
    for (const FrameDetections& frame : run.frames)
        EXPECT_EQ(frame.objects[0].detection.box.yaw, 0.0);

    // KITTI-like frames, all stamped 0: unrelated images, not tracked.
    DetectRunResult flipped = DrivingScene("c", 6, 1000000);
    for (FrameDetections& frame : flipped.frames) {
        // The LiDAR is turned by 90 degrees: the motion along global +x is -y in its frame. The
        // moving car's box points along +y (against the motion), the parked car's too.
        frame.T_global_lidar.linear() =
            Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        for (DetectedObject& o : frame.objects) {
            o.detection.box.center = frame.T_global_lidar.inverse(Eigen::Isometry) *
                                     (o.detection.box.center + Eigen::Vector3d(0.0, 5.0, 0.0));
            o.detection.box.yaw = std::numbers::pi / 2;
        }
    }
    DetectRunResult unchanged = flipped;
    TrackObjects(TrackerConfig{}, &unchanged);  // heading_min_speed 0: off
    TrackObjects(TrackerConfig{}, &flipped, {2.0});
    for (size_t k = 0; k < flipped.frames.size(); ++k) {
        const auto& moving = flipped.frames[k].objects[0].detection.box;
        const auto& parked = flipped.frames[k].objects[1].detection.box;
        EXPECT_NEAR(moving.yaw, k >= 4 ? -std::numbers::pi / 2 : std::numbers::pi / 2, 1e-12) << k;
        EXPECT_EQ(parked.yaw, std::numbers::pi / 2) << k;
        EXPECT_NEAR(flipped.frames[k].objects[0].velocity_global.x(), k >= 4 ? 8.0 : 0.0, 1e-6);
        EXPECT_EQ(unchanged.frames[k].objects[0].detection.box.yaw, std::numbers::pi / 2) << k;
        EXPECT_EQ(moving.center, unchanged.frames[k].objects[0].detection.box.center) << k;
    }

    DetectRunResult kitti = DrivingScene("training", 3, 0);
    for (FrameDetections& frame : kitti.frames) frame.timestamp = 0;
    EXPECT_EQ(TrackObjects(TrackerConfig{}, &kitti), 0);
    EXPECT_EQ(kitti.frames[2].objects[0].track_id, -1);
    EXPECT_FALSE(kitti.frames[2].objects[0].velocity_known);
}

// Sample k of a scene: its token, scene and time (`step_us` apart, from 1 s).
FrameDetections SceneSample(const std::string& scene, int k, int64_t step_us) {
    FrameDetections frame;
    frame.token = scene + "-" + std::to_string(k);
    frame.scene = scene;
    frame.timestamp = 1000000 + step_us * int64_t(k);
    return frame;
}

// A pedestrian and a car both walking pace (1.4 m/s along +x), both boxes pointing back (-x):
// the pedestrian's threshold turns the pedestrian once its velocity is known; the car, under the
// vehicles' threshold, keeps its heading.
TEST(TrackObjects, PedestriansTurnWithTheirOwnThreshold) {
    DetectRunResult run;
    for (int k = 0; k < 8; ++k) {
        FrameDetections frame = SceneSample("walk", k, 100000);
        frame.objects = {Object("pedestrian", 0.14 * k, 3.0, 0.9),
                         Object("car", 0.14 * k, -6.0, 0.9)};
        for (DetectedObject& o : frame.objects) o.detection.box.yaw = std::numbers::pi;
        run.frames.push_back(frame);
    }
    DetectRunResult off = run;
    TrackerConfig exact;  // exact centres: no jitter to test the velocity against
    exact.still_significance = 0.0;
    TrackObjects(exact, &run, {2.0, 1.0});
    TrackObjects(exact, &off, {2.0, 0.0});
    for (size_t k = 0; k < run.frames.size(); ++k) {
        const DetectedObject& pedestrian = run.frames[k].objects[0];
        ASSERT_EQ(pedestrian.velocity_known, k >= 4) << k;
        if (k >= 4) {
            EXPECT_NEAR(pedestrian.velocity_global.x(), 1.4, 1e-6);
        }
        EXPECT_NEAR(std::abs(pedestrian.detection.box.yaw), k >= 4 ? 0.0 : std::numbers::pi, 1e-12)
            << k;
        EXPECT_EQ(run.frames[k].objects[1].detection.box.yaw, std::numbers::pi) << k;
        EXPECT_EQ(off.frames[k].objects[0].detection.box.yaw, std::numbers::pi) << k;
    }
}

// The motion gives the axis too, not only the end: a car driving along (8, 6) / 10 whose box is
// 0.3 rad off and a walker going along -y whose box is turned across; a parked car and a barrier
// keep their own.
TEST(TrackObjects, AMovingBoxTakesItsMotionsDirection) {
    const Eigen::Vector2d car_velocity(8.0, 6.0), walker_velocity(0.0, -1.2);
    const double car_heading = std::atan2(6.0, 8.0);  // global
    // The LiDAR turned by 90 degrees against the global frame, and not: the headings are set in
    // the LiDAR frame from a global velocity.
    for (const double lidar_yaw : {0.0, std::numbers::pi / 2}) {
        const Eigen::Matrix3d R =
            Eigen::AngleAxisd(lidar_yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        DetectRunResult run;
        for (int k = 0; k < 8; ++k) {
            FrameDetections frame = SceneSample("turned", k, 100000);
            frame.T_global_lidar.linear() = R;
            const double t = 0.1 * k;
            frame.objects = {Object("car", car_velocity.x() * t, car_velocity.y() * t, 0.9),
                             Object("pedestrian", 5.0, 10.0 + walker_velocity.y() * t, 0.9),
                             Object("car", -10.0, 4.0, 0.8), Object("barrier", 3.0 * t, -8.0, 0.8)};
            const std::vector<double> global_yaws = {car_heading + 0.3, 0.0, 1.0, 1.0};
            for (size_t i = 0; i < frame.objects.size(); ++i) {
                Box3D& box = frame.objects[i].detection.box;
                box.center = R.transpose() * box.center;  // given globally, kept in the LiDAR's
                box.yaw = WrapAngle(global_yaws[i] - lidar_yaw);
            }
            run.frames.push_back(frame);
        }
        TrackerConfig exact;
        exact.still_significance = 0.0;
        TrackObjects(exact, &run, {2.0, 0.5});
        for (size_t k = 0; k < run.frames.size(); ++k) {
            const auto& objects = run.frames[k].objects;
            const auto global_yaw = [&](size_t i) {
                return WrapAngle(objects[i].detection.box.yaw + lidar_yaw);
            };
            ASSERT_EQ(objects[0].velocity_known, k >= 4) << k;
            EXPECT_NEAR(global_yaw(0), k >= 4 ? car_heading : car_heading + 0.3, 1e-9) << k;
            EXPECT_NEAR(global_yaw(1), k >= 4 ? -std::numbers::pi / 2 : 0.0, 1e-9) << k;
            EXPECT_NEAR(global_yaw(2), 1.0, 1e-12) << k;
            // Where the heading came from: the motion once it turned the box, else as it was.
            const HeadingSource turned = k >= 4 ? HeadingSource::kMotion : HeadingSource::kLearned;
            EXPECT_EQ(objects[0].detection.heading_source, turned) << k;
            EXPECT_EQ(objects[2].detection.heading_source, HeadingSource::kLearned) << k;
            EXPECT_EQ(objects[3].detection.heading_source, HeadingSource::kLearned) << k;
            // A static class's drift (3 m/s here) is its boxes' jitter: it keeps its heading.
            ASSERT_EQ(objects[3].velocity_known, k >= 4) << k;
            if (k >= 4) {
                EXPECT_NEAR(objects[3].velocity_global.x(), 3.0, 1e-9) << k;
            }
            EXPECT_NEAR(global_yaw(3), 1.0, 1e-12) << k;
        }
    }
}

// Heading votes: a parked car seen in five samples, its box's heading flipping between +x and
// -x; the front check was sure only once (margin 1.0, pointing -x), unsure otherwise (0.1). From
// that sample on the track's front is -x and every later box takes it, while earlier ones keep
// theirs (online). A box whose axis is 90 degrees off neither votes nor turns; a pedestrian's
// box is left alone; without votes nothing turns.
TEST(TrackObjects, HeadingVotesFollowTheSurestBoxes) {
    constexpr double kPi = std::numbers::pi;
    const std::vector<double> yaws = {0.0, kPi, 0.0, kPi / 2, 0.0};
    const std::vector<double> margins = {0.1, 1.0, 0.1, 5.0, 0.3};
    DetectRunResult run;
    for (size_t k = 0; k < yaws.size(); ++k) {
        FrameDetections frame = SceneSample("parked", int(k), 500000);
        frame.objects = {Object("car", 0.0, 5.0, 0.9), Object("pedestrian", 0.0, -5.0, 0.9)};
        frame.objects[0].detection.box.yaw = yaws[k];
        frame.objects[0].detection.front_margin = margins[k];
        frame.objects[1].detection.box.yaw = k % 2 == 0 ? 0.0 : kPi;
        frame.objects[1].detection.front_margin = 1.0;
        run.frames.push_back(frame);
    }
    DetectRunResult off = run;
    TrackObjects(TrackerConfig{}, &run, {0.0, 0.0, true});
    TrackObjects(TrackerConfig{}, &off, {0.0, 0.0, false});
    const std::vector<double> expected = {0.0, kPi, kPi, kPi / 2, kPi};
    for (size_t k = 0; k < yaws.size(); ++k) {
        const double yaw = run.frames[k].objects[0].detection.box.yaw;
        EXPECT_NEAR(std::abs(WrapAngle(yaw - expected[k])), 0.0, 1e-12) << k;
        EXPECT_EQ(run.frames[k].objects[1].detection.box.yaw, k % 2 == 0 ? 0.0 : kPi) << k;
        EXPECT_EQ(off.frames[k].objects[0].detection.box.yaw, yaws[k]) << k;
    }
}

// Many sure votes for -x while parked, then the car drives off along +x: the motion turns the
// box to +x, and the votes never turn it back.
TEST(TrackObjects, MotionOutranksEveryHeadingVote) {
    DetectRunResult run;
    for (int k = 0; k < 20; ++k) {
        FrameDetections frame = SceneSample("leave", k, 100000);
        // Parked for 10 samples, then 8 m/s along +x.
        frame.objects = {Object("car", k < 10 ? 0.0 : 0.8 * (k - 9), 5.0, 0.9)};
        frame.objects[0].detection.box.yaw = std::numbers::pi;  // every box points along -x
        frame.objects[0].detection.front_margin = 3.0;
        run.frames.push_back(frame);
    }
    TrackObjects(TrackerConfig{}, &run, {2.0, 1.0, true});
    for (size_t k = 0; k < run.frames.size(); ++k) {
        const DetectedObject& o = run.frames[k].objects[0];
        const bool moving = o.velocity_known && o.velocity_global.norm() > 2.0;
        if (k >= 16) {
            EXPECT_TRUE(moving) << k;
        }
        EXPECT_NEAR(std::abs(o.detection.box.yaw), moving ? 0.0 : std::numbers::pi, 1e-12) << k;
    }
}

TEST(KeepFrames, KeepsTheTokensAndRecounts) {
    DetectRunResult run = DrivingScene("a", 5, 0);
    for (FrameDetections& frame : run.frames) {
        frame.proposals = 3;
        frame.times.objects = 3;
    }
    EXPECT_EQ(KeepFrames({"a-3", "a-4", "a-9"}, &run), 3);
    ASSERT_EQ(run.frames.size(), 2u);
    EXPECT_EQ(run.frames[0].token, "a-3");
    EXPECT_EQ(run.proposals, 6);
    EXPECT_EQ(run.detections, 4);
    EXPECT_EQ(run.times.objects, 6);  // the kept frames' times only
}

// ---------------------------------------------------------------------------------------------
// Velocity from past scans on real data: PandaSet sequence 002 at 10 Hz, whose earlier
// keyframes are its past scans.

TEST(NuScenesPandaset, ScanVelocityAgreesWithTheAnnotations) {
    FRUSTUM3D_REQUIRE_SHARED("data/nuscenes-pandaset");
    const std::filesystem::path root = testing::SharedDir() / "data/nuscenes-pandaset";
    DatasetOptions options;
    options.version = "v1.0-pandaset";
    options.past_scans.max_scans = 5;
    const NuScenesDataset dataset(root.string(), options);
    // Every fourth sample, ground-truth boxes of cars with >= 50 points and a velocity (the
    // devkit's, from the annotations before and after): moving above 1 m/s, still below 0.2.
    std::vector<double> moving_errors, still_speeds;
    for (size_t f = 5; f < dataset.NumFrames(); f += 4) {
        const Frame frame = dataset.LoadFrame(f);
        ASSERT_EQ(frame.past_scans.size(), 5u);
        const IndexedCloud now(frame.points);
        const std::vector<IndexedCloud> past = PastClouds(frame);
        const Eigen::Matrix2d R_lidar_global =
            frame.T_global_lidar.linear().transpose().topLeftCorner<2, 2>();
        for (const Annotation& a : frame.annotations) {
            if (a.detection_class != "car" || a.num_lidar_pts < 50) continue;
            if (!a.velocity_global.allFinite()) continue;
            const ScanMotion m = EstimateScanMotion(now, a.box, past, 30.0);
            if (!m.known) continue;
            const Eigen::Vector2d truth = R_lidar_global * a.velocity_global;
            if (truth.norm() > 1.0) moving_errors.push_back((m.velocity - truth).norm());
            if (truth.norm() < 0.2) still_speeds.push_back(m.velocity.norm());
        }
    }
    const auto median = [](std::vector<double> v) {
        std::sort(v.begin(), v.end());
        return v.empty() ? std::nan("") : v[v.size() / 2];
    };
    const auto share = [](const std::vector<double>& v, double x) {
        return double(std::count_if(v.begin(), v.end(), [&](double e) { return e > x; })) /
               double(std::max<size_t>(1, v.size()));
    };
    std::printf(
        "pandaset cars: %zu moving, median velocity error %.3f m/s (%.1f %% over 1 m/s); %zu "
        "still, median speed %.3f m/s (%.1f %% over 0.5 m/s)\n",
        moving_errors.size(), median(moving_errors), 100.0 * share(moving_errors, 1.0),
        still_speeds.size(), median(still_speeds), 100.0 * share(still_speeds, 0.5));
    ASSERT_GE(moving_errors.size(), 100u);
    ASSERT_GE(still_speeds.size(), 250u);
    EXPECT_LT(median(moving_errors), 0.3);
    EXPECT_LT(share(moving_errors, 1.0), 0.1);
    EXPECT_LT(median(still_speeds), 0.05);
    EXPECT_LT(share(still_speeds, 0.5), 0.05);
}

}  // namespace
}  // namespace frustum3d
