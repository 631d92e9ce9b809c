// Detection over a dataset: duplicate merging (hand-built cases) and DetectDataset on the
// embedded fixture (every frame answered, one box per object even when several cameras see it).

#include <gtest/gtest.h>

#include <map>

#include "frustum3d/datasets/fixture.hpp"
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
