// Workflows on the simulator's datasets, written by `frustum3d synth` (the simulator is a layer
// of its own, beside this one): the sweeps' motion measured as detect measures it, and a
// detector trained and tested on simulated scenes. The simulator itself:
// tests/synth/test_synth.cpp.
//
// Labels beside unit (tests/CMakeLists.txt; gtest patterns, ':' between):
// ctest-label slow: SynthTraining.*

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "frustum3d/core/tracking/scan_motion.hpp"
#include "frustum3d/datasets/nuscenes.hpp"
#include "frustum3d/workflows/detect.hpp"
#include "frustum3d/workflows/workflows.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

namespace fs = std::filesystem;

// `frustum3d synth --out DIR ARGS --no-images --threads 2`.
void WriteSynth(const fs::path& dir, const std::string& args) {
    const testing::CliRun result =
        testing::RunCli("synth --out " + dir.string() + " " + args + " --no-images --threads 2");
    ASSERT_EQ(result.exit_code, 0) << result.output;
}

TEST(SynthSweeps, TheirMotionIsTheAnnotationsVelocity) {
    const fs::path root = testing::ScratchDir("synth_sweeps_motion");
    WriteSynth(root, "--scenes 1 --samples-per-scene 3 --sweeps 4");
    DatasetOptions open;
    open.version = "v1.0-synth";
    open.past_scans.max_scans = 9;
    const NuScenesDataset dataset(root.string(), open);
    const Frame frame = dataset.LoadFrame(2);
    // The sweeps show each annotated car's motion: its points against them give the
    // annotations' velocity (moving) or none (parked), so poses, times and objects agree.
    const IndexedCloud now(frame.points);
    const std::vector<IndexedCloud> past = PastClouds(frame);
    const Eigen::Matrix2d R_lidar_global =
        frame.T_global_lidar.linear().transpose().topLeftCorner<2, 2>();
    int moving = 0, still = 0;
    for (const Annotation& a : frame.annotations) {
        if (a.detection_class != "car" || a.num_lidar_pts < 100 || !a.velocity_global.allFinite())
            continue;
        const ScanMotion m = EstimateScanMotion(now, a.box, past, 30.0);
        ASSERT_TRUE(m.known) << a.token;
        const Eigen::Vector2d truth = R_lidar_global * a.velocity_global;
        EXPECT_LT((m.velocity - truth).norm(), 0.5) << a.token << ": " << truth.transpose();
        (truth.norm() > 1.0 ? moving : still) += 1;
    }
    EXPECT_GT(moving, 0);
    EXPECT_GT(still, 0);
    // The same through the workflow's ScanVelocitiesOf; a frame without past scans measures
    // nothing, and the boxes need one class each.
    const auto dense =
        std::find_if(frame.annotations.begin(), frame.annotations.end(), [](const Annotation& a) {
            return a.detection_class == "car" && a.num_lidar_pts >= 100 &&
                   a.velocity_global.allFinite();
        });
    ASSERT_NE(dense, frame.annotations.end());
    const Box3D car = dense->box;
    const std::vector<ScanVelocity> global = ScanVelocitiesOf(frame, {car}, {"car"});
    ASSERT_EQ(global.size(), 1u);
    EXPECT_LT((global[0].velocity_global - dense->velocity_global).norm(), 0.5);
    Frame alone = frame;
    alone.past_scans.clear();
    EXPECT_FALSE(ScanVelocitiesOf(alone, {car}, {"car"})[0].velocity_global.allFinite());
    EXPECT_THROW(ScanVelocitiesOf(frame, {car}, {}), std::invalid_argument);
}

// Train on 14 simulated scenes, test on 6 others (cars, the paper's instance filters: visibility
// 4 and >= 100 points). Many scenes of few samples: the samples of one scene show the same cars,
// so scene diversity is what generalises (6 scenes x 10 samples reach only ~0.45; see the report
// in the branch's history). The statistics features generalise better than ESF here. On these
// straight simulated roads seen by one fixed sensor, absolute LiDAR coordinates are a strong prior:
// the LiDAR frame reaches 0.6, the object frame (the default, which carries over to other sensors
// and bearings) 0.57.
TEST(SynthTraining, HeldOutScenesReachMeanIou06) {
    const fs::path dir = testing::ScratchDir("synth_training");
    WriteSynth(dir, "--seed 4 --scenes 20 --samples-per-scene 5");
    DatasetOptions dataset_options;
    dataset_options.version = "v1.0-synth";
    dataset_options.filter.classes = {"car"};
    const NuScenesDataset dataset(dir.string(), dataset_options);
    std::vector<std::string> train, test;
    std::vector<std::string> scenes = dataset.SceneNames();  // synth-0000, ...
    std::sort(scenes.begin(), scenes.end());
    ASSERT_EQ(scenes.size(), 20u);
    for (size_t s = 0; s < scenes.size(); ++s) (s < 14 ? train : test).push_back(scenes[s]);
    for (const ObjectFrame frame : {ObjectFrame::kLidar, ObjectFrame::kObject}) {
        DetectorConfig config =
            frame == ObjectFrame::kLidar ? DetectorConfig().InLidarFrame() : DetectorConfig();
        config.features.blocks = {"statistics", "ray"};
        config.regression.threads = 2;
        Detector detector(config);
        InstanceFilter filter;
        filter.paper = true;
        const CollectResult collected =
            CollectObjects(dataset, detector, GtProposalConfig{}, filter, 2);
        const ObjectSplit split = SplitByScene(collected.objects, train, test);
        ASSERT_GT(split.test.size(), 100u);
        TrainDetector(split.train, &detector);
        const EvalResult result = EvaluateDetector(detector, split.test, collected.times);
        const bool lidar = frame == ObjectFrame::kLidar;
        RecordProperty(lidar ? "lidar_frame_iou3d_mean" : "object_frame_iou3d_mean",
                       std::to_string(result.metrics.iou3d_mean));
        EXPECT_GE(result.metrics.iou3d_mean, lidar ? 0.6 : 0.55) << (lidar ? "lidar" : "object");
    }
}

}  // namespace
}  // namespace frustum3d
