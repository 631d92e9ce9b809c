// Results in the official formats and their evaluation: the real KITTI labels written back as
// results (alpha included) reach the devkit's ceiling with AOS = AP, a fixture submission of the
// ground truth scores mAP 1, formats that do not fit the dataset are refused, and the run summary
// line.
//
// Labels beside unit (tests/CMakeLists.txt; gtest patterns, ':' between):
// ctest-label real-data: Results.Kitti*

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "frustum3d/datasets/fixture.hpp"
#include "frustum3d/datasets/nuscenes.hpp"
#include "frustum3d/eval/kitti_eval.hpp"
#include "frustum3d/io/files.hpp"
#include "frustum3d/workflows/results.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

// A detection run that answers every annotation of the chosen classes with its true box.
DetectRunResult GroundTruthRun(const Dataset& dataset, const std::vector<std::string>& classes) {
    DetectRunResult run;
    for (size_t i = 0; i < dataset.NumFrames(); ++i) {
        const Frame frame = dataset.LoadFrame(i, /*with_points=*/false);
        FrameDetections out;
        out.frame_index = i;
        out.token = frame.token;
        out.T_global_lidar = frame.T_global_lidar;
        for (const Annotation& a : frame.annotations) {
            if (std::find(classes.begin(), classes.end(), a.detection_class) == classes.end()) {
                continue;
            }
            DetectedObject object;
            object.detection_class = a.detection_class;
            object.box2d = a.bbox2d;
            object.detection.box = a.box;
            object.detection.score = 0.9;
            out.objects.push_back(object);
            ++run.proposals;
        }
        run.frames.push_back(out);
    }
    return run;
}

TEST(Results, KittiGroundTruthWrittenAsResultsScoresTheCeiling) {
    FRUSTUM3D_REQUIRE_SHARED("data/kitti");
    DatasetOptions options;
    const KittiDataset dataset((testing::SharedDir() / "data/kitti").string(), options);
    const DetectRunResult run = GroundTruthRun(dataset, {"car"});
    const auto dir = testing::ScratchDir("results_kitti");
    WriteKittiResults(dataset, run, (dir / "results").string());
    // Every frame has a file; the written alpha is the labelled one (KITTI's labels measure it
    // from the LiDAR: 0.0104 rad at most on these frames, 0.029 from the camera origin).
    int cars = 0;
    for (const std::string& id : dataset.FrameIds()) {
        const auto written = ReadKittiLabels((dir / "results" / (id + ".txt")).string());
        const auto labelled = ReadKittiLabels(dataset.LabelDir() + "/" + id + ".txt");
        size_t next = 0;
        for (const KittiLabel& label : labelled) {
            if (label.type != "Car") continue;
            ASSERT_LT(next, written.size()) << id;
            const KittiLabel& w = written[next++];
            EXPECT_EQ(w.type, "Car");
            EXPECT_NEAR(w.location.x(), label.location.x(), 1e-6) << id;
            EXPECT_NEAR(w.rotation_y, label.rotation_y, 1e-6) << id;
            EXPECT_NEAR(std::remainder(w.alpha - label.alpha, 2 * M_PI), 0.0, 0.012) << id;
            EXPECT_EQ(w.truncation, -1.0);
            ASSERT_TRUE(w.score.has_value());
            ++cars;
        }
        EXPECT_EQ(next, written.size()) << id;
    }
    EXPECT_GT(cars, 30);
    const ResultsEvaluation evaluation =
        EvaluateResultsFile(dataset, (dir / "results").string(), "kitti");
    EXPECT_NE(evaluation.table.find("Car"), std::string::npos);
    // Perfect boxes reach the devkit's ceiling for so few objects (R40 moderate: 21 cars, 50 %),
    // and with the right alpha AOS equals AP.
    const auto summary = nlohmann::json::parse(evaluation.summary_json);
    const auto& car = summary["R40"]["Car"];
    EXPECT_NEAR(car["3d"]["moderate"].get<double>(), 50.0, 1e-9);
    EXPECT_EQ(car["3d"]["moderate"], car["bbox"]["moderate"]);
    EXPECT_NEAR(car["aos"]["moderate"].get<double>(), car["3d"]["moderate"].get<double>(), 1e-3);
    EXPECT_THROW(EvaluateResultsFile(dataset, (dir / "results").string(), "nuscenes"),
                 std::invalid_argument);
    EXPECT_THROW(EvaluateResultsFile(dataset, (dir / "results").string(), "coco"),
                 std::invalid_argument);
}

TEST(Results, NuScenesGroundTruthSubmissionScoresFullMap) {
    const auto dir = testing::ScratchDir("results_nuscenes");
    WriteTinyNuScenesFixture((dir / "data").string());
    DatasetOptions options;
    options.version = "v1.0-tiny";
    const NuScenesDataset dataset((dir / "data").string(), options);
    const DetectRunResult run = GroundTruthRun(dataset, {"car"});
    const std::string path = (dir / "results.json").string();
    WriteNuScenesResults(run, path);
    const auto submission = nlohmann::json::parse(ReadFile(path));
    EXPECT_EQ(submission["results"].size(), dataset.NumFrames());
    const ResultsEvaluation evaluation = EvaluateResultsFile(dataset, path, "nuscenes");
    const auto summary = nlohmann::json::parse(evaluation.summary_json);
    EXPECT_NEAR(summary["mean_dist_aps"]["car"].get<double>(), 1.0, 1e-9);
    EXPECT_FALSE(evaluation.details_json.empty());
    EXPECT_NE(evaluation.filter_note.find("samples"), std::string::npos);
    EXPECT_THROW(EvaluateResultsFile(dataset, path, "kitti"), std::invalid_argument);
}

TEST(Results, RunSummaryHasNoTimePerObjectWithoutProposals) {
    DetectRunResult run;
    run.frames.resize(3);
    run.seconds = 0.3;
    const std::string none = DescribeDetectRun(run, "gt");
    EXPECT_NE(none.find("3 frames, 0 proposals (gt)"), std::string::npos) << none;
    EXPECT_NE(none.find("100.0 ms per frame"), std::string::npos) << none;
    EXPECT_EQ(none.find("per object"), std::string::npos) << none;
    run.proposals = 2;
    run.times.features_ms = 1.0;
    const std::string two = DescribeDetectRun(run, "gt");
    EXPECT_NE(two.find("per object 0.500 ms"), std::string::npos) << two;
}

}  // namespace
}  // namespace frustum3d
