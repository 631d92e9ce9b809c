// Dataset-level workflows: splits, observing a dataset, train + evaluate end to end (the embedded
// fixture everywhere; the real PandaSet and nuScenes data when ../shared is there).
//
// Labels beside unit (tests/CMakeLists.txt; gtest patterns, ':' between):
// ctest-label real-data: Workflows.PaperProtocolOnPandaSet

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "frustum3d/datasets/fixture.hpp"
#include "frustum3d/workflows/metrics_report.hpp"
#include "frustum3d/workflows/workflows.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

std::vector<ObjectRecord> FakeObjects(int n) {
    std::vector<ObjectRecord> objects(n);
    for (int i = 0; i < n; ++i) {
        objects[i].scene = i % 3 == 0 ? "scene-a" : (i % 3 == 1 ? "scene-b" : "scene-c");
        objects[i].annotation_token = std::to_string(i);
    }
    return objects;
}

TEST(Workflows, RandomSplitIsSeededAndDisjoint) {
    const auto objects = FakeObjects(101);
    const ObjectSplit a = SplitRandomly(objects, 0.8, 7);
    const ObjectSplit b = SplitRandomly(objects, 0.8, 7);
    const ObjectSplit c = SplitRandomly(objects, 0.8, 8);
    EXPECT_EQ(a.train.size(), 81u);
    EXPECT_EQ(a.test.size(), 20u);
    EXPECT_EQ(a.train, b.train);
    EXPECT_NE(a.train, c.train);
    std::set<const ObjectRecord*> seen(a.train.begin(), a.train.end());
    for (const ObjectRecord* o : a.test) EXPECT_FALSE(seen.count(o));
    seen.insert(a.test.begin(), a.test.end());
    EXPECT_EQ(seen.size(), 101u);
}

TEST(Workflows, TimeSplitKeepsEachScenesLaterSamplesForTest) {
    // Two scenes of 10 samples, two objects per sample, frames listed out of time order.
    std::vector<ObjectRecord> objects;
    for (int scene = 0; scene < 2; ++scene) {
        for (int k = 9; k >= 0; --k) {
            for (int copy = 0; copy < 2; ++copy) {
                ObjectRecord o;
                o.scene = scene == 0 ? std::string("scene-a") : std::string("scene-b");
                o.frame_index = size_t(scene * 10 + k);
                o.timestamp = 1000 * k;
                objects.push_back(o);
            }
        }
    }
    const ObjectSplit split = SplitByTime(objects, 0.6, 2);
    EXPECT_EQ(split.train.size(), 2u * 6u * 2u);  // samples 0-5 of each scene
    EXPECT_EQ(split.test.size(), 2u * 2u * 2u);   // samples 8-9; 6 and 7 dropped
    for (const ObjectRecord* o : split.train) EXPECT_LT(o->timestamp, 6000);
    for (const ObjectRecord* o : split.test) EXPECT_GE(o->timestamp, 8000);
    EXPECT_EQ(SplitByTime(objects, 0.6, 0).test.size(), 2u * 4u * 2u);
    EXPECT_THROW(SplitByTime(objects, 0.6, 4), std::invalid_argument);  // nothing left to test
    EXPECT_THROW(SplitByTime(objects, 1.0, 0), std::invalid_argument);
    EXPECT_THROW(SplitByTime(objects, 0.5, -1), std::invalid_argument);

    // The validation split (experiment --validation) splits the training side again: samples
    // 0-2 train, 3 is dropped, 4-5 validate; nothing of the test side is read.
    const ObjectSplit validation = SplitByTime(split.train, 0.5, 1);
    EXPECT_EQ(validation.train.size(), 2u * 3u * 2u);
    EXPECT_EQ(validation.test.size(), 2u * 2u * 2u);
    for (const ObjectRecord* o : validation.train) EXPECT_LT(o->timestamp, 3000);
    for (const ObjectRecord* o : validation.test) {
        EXPECT_GE(o->timestamp, 4000);
        EXPECT_LT(o->timestamp, 6000);
    }
}

TEST(Workflows, SceneSplitKeepsScenesApart) {
    const auto objects = FakeObjects(30);
    const ObjectSplit split = SplitByScene(objects, {"scene-a", "scene-b"}, {"scene-c"});
    EXPECT_EQ(split.train.size(), 20u);
    EXPECT_EQ(split.test.size(), 10u);
    for (const ObjectRecord* o : split.test) EXPECT_EQ(o->scene, "scene-c");
    EXPECT_THROW(SplitByScene(objects, {"scene-a"}, {"scene-a"}), std::invalid_argument);
    EXPECT_THROW(SplitByScene(objects, {"scene-a"}, {"scene-z"}), std::invalid_argument);
}

DetectorConfig FastConfig() {
    DetectorConfig config;
    config.features.esf.samples = 500;
    return config;
}

// The prior box on the frustum axis: what a detector answers without looking at the points.
double PriorBoxIou(const Detector& detector, const std::vector<const ObjectRecord*>& objects) {
    double sum = 0.0;
    for (const ObjectRecord* o : objects) {
        const FrustumAxis& axis = o->observation.axis;
        Box3D prior;
        prior.center = axis.origin + detector.models().front().prior().depth * axis.direction;
        prior.w = detector.models().front().prior().w;
        prior.l = detector.models().front().prior().l;
        prior.h = detector.models().front().prior().h;
        prior.yaw = std::atan2(axis.direction.y(), axis.direction.x());
        sum += Iou3D(prior, o->gt_box);
    }
    return sum / double(objects.size());
}

TEST(Workflows, TrainAndEvaluateOnTheFixture) {
    const auto dir = testing::ScratchDir("workflows_fixture");
    TinyFixtureOptions options;
    options.samples_per_scene = 6;
    WriteTinyNuScenesFixture(dir.string(), options);
    DatasetOptions dataset_options;
    dataset_options.version = "v1.0-tiny";
    const auto dataset = OpenDataset("nuscenes", dir.string(), dataset_options);
    Detector detector(FastConfig());
    const CollectResult collected =
        CollectObjects(*dataset, detector, GtProposalConfig{}, InstanceFilter{}, 2);
    ASSERT_GT(collected.objects.size(), 10u);
    EXPECT_EQ(collected.frames, 12);
    for (const ObjectRecord& o : collected.objects) EXPECT_GE(o.num_lidar_pts, 1);

    // Held out by scene: the test cars are not the training cars.
    const SceneLists scenes = ResolveSceneSplit(*dataset, {"scene-tiny-01"}, {"scene-tiny-02"});
    const ObjectSplit split = SplitByScene(collected.objects, scenes.train, scenes.test);
    const TrainTimes times = TrainDetector(split.train, &detector);
    EXPECT_GT(times.total_s, 0.0);
    const EvalResult eval = EvaluateDetector(detector, split.test, collected.times);
    EXPECT_EQ(eval.metrics.instances, int(split.test.size()));
    EXPECT_EQ(eval.detections.size(), split.test.size());
    EXPECT_GT(eval.total.mean, 0.0);

    // It beats what needs no features: the prior box on the frustum axis, and the same targets
    // learned as their training means.
    const double prior_iou = PriorBoxIou(detector, split.test);
    RecordProperty("test_iou3d_mean", std::to_string(eval.metrics.iou3d_mean));
    RecordProperty("prior_box_iou3d_mean", std::to_string(prior_iou));
    EXPECT_GT(eval.metrics.iou3d_mean, prior_iou + 0.2);
    DetectorConfig mean_config = FastConfig();
    mean_config.regression.learner.kind = "mean";
    Detector mean_detector(mean_config);
    TrainDetector(split.train, &mean_detector);
    const EvalResult mean_eval = EvaluateDetector(mean_detector, split.test, collected.times);
    RecordProperty("mean_learner_iou3d_mean", std::to_string(mean_eval.metrics.iou3d_mean));
    EXPECT_GT(eval.metrics.iou3d_mean, mean_eval.metrics.iou3d_mean + 0.05);
    EXPECT_LT(eval.metrics.ate, mean_eval.metrics.ate);

    // The metrics JSON has the documented keys.
    RunInfo info;
    info.dataset = "nuscenes";
    const auto json = nlohmann::json::parse(MetricsJson(info, eval, detector));
    for (const char* key :
         {"instances", "r2", "mae", "iou3d_mean", "iou_bev_mean", "iou3d_ge_0.5", "iou3d_ge_0.7",
          "ate", "ase", "aoe", "timing_ms", "filters", "config", "learners"}) {
        EXPECT_TRUE(json.contains(key)) << key;
    }
    for (const char* key : {"frustum", "ground", "segmentation", "features", "regression",
                            "total_per_object", "total_per_frame"}) {
        EXPECT_TRUE(json["timing_ms"].contains(key)) << key;
    }
    EXPECT_EQ(json["r2"].size(), 8u);  // seven targets and the mean
    // Breakdowns: the distance bands and the cameras each partition the objects.
    ASSERT_EQ(eval.by_distance.size(), 6u);
    EXPECT_EQ(eval.by_distance.front().name, "0-10");
    EXPECT_EQ(eval.by_distance.back().name, "80+");
    int in_bands = 0, in_cameras = 0, near = 0;
    for (const MetricsGroup& g : eval.by_distance) in_bands += g.metrics.instances;
    for (const MetricsGroup& g : eval.by_camera) in_cameras += g.metrics.instances;
    for (const ObjectRecord* o : split.test) near += o->gt_box.center.head<2>().norm() < 50.0;
    EXPECT_EQ(in_bands, eval.metrics.instances);
    EXPECT_EQ(in_cameras, eval.metrics.instances);
    EXPECT_EQ(eval.within_50m.metrics.instances, near);
    EXPECT_EQ(json["by_distance_m"].size(), 6u);
    EXPECT_EQ(json["within_50m"]["instances"], near);
    EXPECT_LE(eval.metrics.ate_median, eval.metrics.ate * 2.0);
    EXPECT_TRUE(json.contains("ate_median"));
    EXPECT_NE(BreakdownTable(eval).find("within 50 m"), std::string::npos);
    ASSERT_EQ(json["learners"].size(), 10u);
    EXPECT_EQ(json["learners"][0]["target"], "dx");
    EXPECT_EQ(json["learners"][0]["learner"], "svr");
    EXPECT_EQ(json["config"]["regression"]["learner"]["kind"], "svr");
    EXPECT_NE(Table1({{"test", &eval}}).find("IoU3D"), std::string::npos);
    EXPECT_NE(Table2(split.train, times, eval).find("svr"), std::string::npos);
    EXPECT_NE(LearnerTable(detector).find("yaw_cos  svr C=10"), std::string::npos)
        << LearnerTable(detector);
}

TEST(Workflows, SceneSplitResolution) {
    const auto dir = testing::ScratchDir("workflows_scenes");
    WriteTinyNuScenesFixture(dir.string());
    DatasetOptions options;
    options.version = "v1.0-tiny";
    const auto dataset = OpenDataset("nuscenes", dir.string(), options);
    const SceneLists given = ResolveSceneSplit(*dataset, {"scene-tiny-02"}, {"scene-tiny-01"});
    EXPECT_EQ(given.train, std::vector<std::string>{"scene-tiny-02"});
    EXPECT_EQ(given.test, std::vector<std::string>{"scene-tiny-01"});
    // A scene the dataset does not hold, or no lists on a dataset without the official mini
    // scenes: errors that name the scenes there are.
    for (const auto& [train, test] :
         std::vector<std::pair<std::vector<std::string>, std::vector<std::string>>>{
             {{"scene-0061"}, {"scene-tiny-01"}}, {{}, {}}}) {
        try {
            ResolveSceneSplit(*dataset, train, test);
            ADD_FAILURE() << "no exception";
        } catch (const std::invalid_argument& e) {
            EXPECT_NE(std::string(e.what()).find("scene-tiny-01, scene-tiny-02"), std::string::npos)
                << e.what();
        }
    }
}

TEST(Workflows, PaperProtocolOnPandaSet) {
    FRUSTUM3D_REQUIRE_SHARED("data/nuscenes-pandaset");
    DatasetOptions options;
    options.version = "v1.0-pandaset";
    options.filter.classes = {"car"};
    const auto dataset = OpenDataset(
        "nuscenes", (testing::SharedDir() / "data/nuscenes-pandaset").string(), options);
    DetectorConfig config = FastConfig();
    config.features.blocks = {"statistics"};
    Detector detector(config);
    const CollectResult collected =
        CollectObjects(*dataset, detector, GtProposalConfig{}, InstanceFilter{}, 2);
    // Every one of the 3645 car boxes is seen by a camera; those with a LiDAR point are instances.
    EXPECT_EQ(collected.objects.size() + collected.dropped_no_points, 3645u);
    const ObjectSplit split = SplitRandomly(collected.objects, 0.8, 0);
    TrainDetector(split.train, &detector);
    const EvalResult test = EvaluateDetector(detector, split.test, collected.times);
    RecordProperty("test_iou3d_mean", std::to_string(test.metrics.iou3d_mean));
    EXPECT_GT(test.metrics.iou3d_mean, 0.25);
    EXPECT_GT(test.metrics.r2_mean, 0.5);

    // The PandaSet model evaluates on the real nuScenes keyframe.
    FRUSTUM3D_REQUIRE_SHARED("data/nuscenes-sample");
    DatasetOptions sample_options;
    sample_options.version = "v1.0-sample";
    sample_options.filter.classes = {"car"};
    const auto sample = OpenDataset(
        "nuscenes", (testing::SharedDir() / "data/nuscenes-sample").string(), sample_options);
    const CollectResult real = CollectObjects(*sample, detector, GtProposalConfig{}, {}, 2);
    ASSERT_GT(real.objects.size(), 0u);
    const EvalResult cross = EvaluateDetector(detector, AllObjects(real.objects), real.times);
    EXPECT_EQ(cross.metrics.instances, int(real.objects.size()));
    EXPECT_TRUE(std::isfinite(cross.metrics.iou3d_mean));
}

TEST(Workflows, DetectorProposalsTrainOnTheirMatchedObjectsOnly) {
    const auto dir = testing::ScratchDir("workflows_matched");
    WriteTinyNuScenesFixture(dir.string());
    DatasetOptions options;
    options.version = "v1.0-tiny";
    const auto dataset = OpenDataset("nuscenes", dir.string(), options);
    Detector detector(FastConfig());
    const CollectResult all =
        CollectObjects(*dataset, detector, GtProposalConfig{}, InstanceFilter{}, 2);
    // A "detector" that finds every object but whose first box per frame matches nothing.
    const ProposalFunction propose = [](const Frame& frame) {
        GtProposalConfig config;
        config.crop_frustums = false;
        std::vector<Proposal> proposals = GenerateGtProposals(frame, config);
        if (!proposals.empty()) proposals.front().annotation_index = -1;
        return proposals;
    };
    const CollectResult matched =
        CollectObjects(*dataset, detector, GtProposalConfig{}, InstanceFilter{}, 2, {}, propose);
    EXPECT_EQ(matched.dropped_unmatched, matched.frames);
    EXPECT_EQ(matched.proposals, all.proposals);
    EXPECT_EQ(matched.objects.size() + size_t(matched.dropped_unmatched), all.objects.size());
    for (const ObjectRecord& o : matched.objects) EXPECT_FALSE(o.annotation_token.empty());
}

}  // namespace
}  // namespace frustum3d
