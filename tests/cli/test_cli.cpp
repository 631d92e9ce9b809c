// The frustum3d command line, end to end: fixture -> info (text and JSON), train -> eval (model
// file and metrics JSON), experiment on real KITTI, --help, bad input.
//
// Labels beside unit (tests/CMakeLists.txt; gtest patterns, ':' between):
// ctest-label real-data: Cli.*Real*:Cli.DetectWritesKittiResultsForEveryFrame

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include "cli_support.hpp"
#include "frustum3d/datasets/nuscenes.hpp"
#include "frustum3d/datasets/nuscenes_ground_truth.hpp"
#include "frustum3d/io/model_file.hpp"
#include "frustum3d/io/nuscenes_submission.hpp"
#include "frustum3d/io/observation_store.hpp"
#include "frustum3d/io/staged_output.hpp"
#include "testing_support.hpp"

namespace {

namespace fs = std::filesystem;

using Result = frustum3d::testing::CliRun;
using frustum3d::testing::RunCli;

nlohmann::json ReadJson(const fs::path& path) {
    std::ifstream in(path);
    return nlohmann::json::parse(in);
}

TEST(Cli, HelpOnEveryCommand) {
    for (const char* command : {"", "info ", "fixture ", "observe ", "train ", "eval ", "view ",
                                "experiment ", "detect ", "evaluate ", "report "}) {
        const Result result = RunCli(std::string(command) + "--help");
        EXPECT_EQ(result.exit_code, 0) << command << result.output;
        EXPECT_NE(result.output.find("Usage"), std::string::npos) << result.output;
    }
}

TEST(Cli, InfoOnTheEmbeddedFixture) {
    const fs::path dir = frustum3d::testing::ScratchDir("cli_info");
    ASSERT_EQ(RunCli("fixture --out " + (dir / "data").string()).exit_code, 0);
    const fs::path json_path = dir / "info.json";
    const Result result = RunCli("info --dataset nuscenes --dataroot " + (dir / "data").string() +
                                 " --version v1.0-tiny --json " + json_path.string());
    ASSERT_EQ(result.exit_code, 0) << result.output;
    EXPECT_NE(result.output.find("CAM_FRONT"), std::string::npos);
    const nlohmann::json json = ReadJson(json_path);
    EXPECT_EQ(json["scenes"].get<int>(), 2);
    EXPECT_EQ(json["samples"].get<int>(), 6);
    EXPECT_GT(json["annotations"]["car"].get<int>(), 0);
    EXPECT_TRUE(json["proposals"].contains("CAM_FRONT"));
    EXPECT_GT(json["frustum_points"]["max"].get<int>(), 0);
    EXPECT_LE(json["frustum_points"]["min"].get<double>(),
              json["frustum_points"]["median"].get<double>());
    // Restricting to one scene halves the samples.
    const std::string scene = json["scene_names"][0];
    const Result one =
        RunCli("info --dataset nuscenes --dataroot " + (dir / "data").string() +
               " --version v1.0-tiny --scenes " + scene + " --json " + json_path.string());
    ASSERT_EQ(one.exit_code, 0) << one.output;
    EXPECT_EQ(ReadJson(json_path)["samples"].get<int>(), 3);
}

TEST(Cli, BadInputIsAClearError) {
    const fs::path dir = frustum3d::testing::ScratchDir("cli_errors");
    Result result =
        RunCli("info --dataset nuscenes --dataroot " + dir.string() + " --version v1.0-nope");
    EXPECT_NE(result.exit_code, 0);
    EXPECT_NE(result.output.find("v1.0-nope"), std::string::npos) << result.output;
    result = RunCli("info --dataset kitti --dataroot /nonexistent/folder");
    EXPECT_NE(result.exit_code, 0);
    EXPECT_NE(result.output.find("/nonexistent/folder"), std::string::npos) << result.output;
    result = RunCli("info --dataset waymo --dataroot " + dir.string());
    EXPECT_NE(result.exit_code, 0);
}

TEST(Cli, InfoOnRealKitti) {
    FRUSTUM3D_REQUIRE_SHARED("data/kitti");
    const fs::path dir = frustum3d::testing::ScratchDir("cli_kitti");
    const fs::path json_path = dir / "info.json";
    const Result result = RunCli("info --dataset kitti --dataroot " +
                                 (frustum3d::testing::SharedDir() / "data/kitti").string() +
                                 " --json " + json_path.string());
    ASSERT_EQ(result.exit_code, 0) << result.output;
    const nlohmann::json json = ReadJson(json_path);
    EXPECT_EQ(json["samples"].get<int>(), 12);
    EXPECT_EQ(json["annotations"]["car"].get<int>(), 38);
    EXPECT_GT(json["proposals"]["image_2"].get<int>(), 30);
}

TEST(Cli, TimeProtocolFrameAndLearnerOptions) {
    const fs::path dir = frustum3d::testing::ScratchDir("cli_time_protocol");
    ASSERT_EQ(RunCli("fixture --out " + (dir / "data").string()).exit_code, 0);
    const std::string data =
        "--dataset nuscenes --dataroot " + (dir / "data").string() + " --version v1.0-tiny ";
    const fs::path metrics = dir / "metrics.json";
    Result result = RunCli("experiment " + data +
                           "--protocol time --train-fraction 0.5 --gap 1 --frame lidar "
                           "--learner mean --out " +
                           metrics.string());
    ASSERT_EQ(result.exit_code, 0) << result.output;
    EXPECT_NE(result.output.find("protocol: time"), std::string::npos) << result.output;
    EXPECT_NE(result.output.find("within 50 m"), std::string::npos) << result.output;
    const nlohmann::json json = ReadJson(metrics);
    EXPECT_EQ(json["config"]["frame"], "lidar");
    EXPECT_EQ(json["learners"][0]["learner"], "mean");
    EXPECT_TRUE(json.contains("by_distance_m"));
    // A gap that leaves nothing to test is a clear error.
    result = RunCli("experiment " + data + "--protocol time --gap 100");
    EXPECT_NE(result.exit_code, 0);
    EXPECT_NE(result.output.find("no test objects"), std::string::npos) << result.output;
    // --validation splits the training part again; it needs the time protocol.
    result = RunCli("experiment " + data +
                    "--protocol time --train-fraction 0.7 --gap 0 --validation --learner mean "
                    "--range-adaptive 30 --min-samples-far 3 "
                    "--features esf,statistics,ray,shape,proposal --centre absolute "
                    "--fit-cluster chosen --out " +
                    metrics.string());
    ASSERT_EQ(result.exit_code, 0) << result.output;
    EXPECT_NE(result.output.find("time, validation"), std::string::npos) << result.output;
    EXPECT_EQ(ReadJson(metrics)["config"]["dbscan"]["reference_depth"], 30.0);
    EXPECT_EQ(ReadJson(metrics)["config"]["dbscan"]["min_samples_far"], 3);
    EXPECT_EQ(ReadJson(metrics)["config"]["regression"]["centre"], "absolute");
    EXPECT_EQ(ReadJson(metrics)["config"]["scorer"]["fit_on_right_cluster"], false);
    EXPECT_EQ(ReadJson(metrics)["config"]["features"]["blocks"].size(), 5u);
    EXPECT_TRUE(ReadJson(metrics)["cluster_choice"].contains("right_share"));
    result = RunCli("experiment " + data + "--validation");
    EXPECT_NE(result.exit_code, 0);
    EXPECT_NE(result.output.find("--validation needs --protocol time"), std::string::npos)
        << result.output;
    result = RunCli("train " + data + "--learner forest --out " + (dir / "m.json").string());
    EXPECT_NE(result.exit_code, 0);
}

// Training on several datasets at once: a store of another dataset joins the training part, the
// metrics carry the heading against the constant axis, the objects where their heading came from.
TEST(Cli, ExperimentAlsoTrainsOnAnotherDatasetsStore) {
    const fs::path dir = frustum3d::testing::ScratchDir("cli_also_train");
    ASSERT_EQ(RunCli("fixture --out " + (dir / "a").string()).exit_code, 0);
    ASSERT_EQ(RunCli("fixture --seed 5 --out " + (dir / "b").string()).exit_code, 0);
    const std::string a =
        "--dataset nuscenes --dataroot " + (dir / "a").string() + " --version v1.0-tiny ";
    const std::string b =
        "--dataset nuscenes --dataroot " + (dir / "b").string() + " --version v1.0-tiny ";
    ASSERT_EQ(RunCli("observe " + b + "--out " + (dir / "store").string()).exit_code, 0);
    const fs::path metrics = dir / "metrics.json";
    const std::string experiment =
        "experiment " + a + "--protocol time --train-fraction 0.5 --gap 1 --learner mean ";
    Result result = RunCli(experiment + "--out " + metrics.string());
    ASSERT_EQ(result.exit_code, 0) << result.output;
    const int alone = ReadJson(metrics)["instances"].get<int>();
    result = RunCli(experiment + "--also-train " + (dir / "store").string() + " --out " +
                    metrics.string());
    ASSERT_EQ(result.exit_code, 0) << result.output;
    EXPECT_NE(result.output.find("also training on"), std::string::npos) << result.output;
    EXPECT_NE(result.output.find("against the best constant axis"), std::string::npos)
        << result.output;
    const nlohmann::json json = ReadJson(metrics);
    EXPECT_EQ(json["instances"].get<int>(), alone);  // the test part is this dataset's alone
    for (const char* field : {"share_right", "constant_share", "constant_axis_rad"}) {
        EXPECT_TRUE(json["heading_axis"].contains(field)) << field;
    }
    EXPECT_GE(json["heading_axis"]["constant_share"].get<double>(), 0.0);
    EXPECT_EQ(json["dense"]["min_cluster_points"].get<int>(), 30);
    const nlohmann::json objects = ReadJson(fs::path(dir / "metrics.objects.json"));
    ASSERT_FALSE(objects["objects"].empty());
    for (const auto& object : objects["objects"]) {
        const std::string source = object["heading_source"];
        EXPECT_TRUE(source == "learned" || source == "shape-long" || source == "shape-short" ||
                    source == "prior")
            << source;
    }
    // A store observed with other steps 1-3 settings is refused, naming it.
    ASSERT_EQ(RunCli("observe " + b + "--eps 0.9 --out " + (dir / "other").string()).exit_code, 0);
    result = RunCli(experiment + "--also-train " + (dir / "other").string());
    EXPECT_NE(result.exit_code, 0);
    EXPECT_NE(result.output.find((dir / "other").string()), std::string::npos) << result.output;
    EXPECT_NE(result.output.find("other steps 1-3 settings"), std::string::npos) << result.output;
    // The axis check's options; --frame lidar has no check.
    result = RunCli(experiment +
                    "--axis-check-points 8 --axis-check-criterion variance "
                    "--projection-fit-points 10 --out " +
                    metrics.string());
    ASSERT_EQ(result.exit_code, 0) << result.output;
    EXPECT_EQ(ReadJson(metrics)["config"]["projection_fit"]["max_points"], 10);
    EXPECT_EQ(ReadJson(metrics)["config"]["dbscan"]["reference_scan_points"], 100000);
    EXPECT_EQ(ReadJson(metrics)["config"]["axis_choice"]["min_points"], 8);
    EXPECT_EQ(ReadJson(metrics)["config"]["axis_choice"]["lshape"]["criterion"], "variance");
    // The local ground reaches the model's settings, with its cells' settings.
    result = RunCli(experiment + "--ground local --out " + metrics.string());
    ASSERT_EQ(result.exit_code, 0) << result.output;
    EXPECT_EQ(ReadJson(metrics)["config"]["ground"]["method"], "local");
    EXPECT_EQ(ReadJson(metrics)["config"]["ground"]["local"]["cell_size"], 5.0);
    // Any setting by its path; a misspelt one is refused, naming it.
    result = RunCli(experiment + "--ground local --set ground/local/min_points=30 --set " +
                    "regression/learner/svr/C=2 --out " + metrics.string());
    ASSERT_EQ(result.exit_code, 0) << result.output;
    EXPECT_EQ(ReadJson(metrics)["config"]["ground"]["local"]["min_points"], 30);
    EXPECT_EQ(ReadJson(metrics)["config"]["regression"]["learner"]["svr"]["C"], 2.0);
    result = RunCli(experiment + "--set ground/local/min_pionts=30");
    EXPECT_NE(result.exit_code, 0);
    EXPECT_NE(result.output.find("no setting ground/local/min_pionts"), std::string::npos)
        << result.output;
    // Training on a store may change step 4 only.
    result = RunCli("train --observations " + (dir / "store").string() +
                    " --set dbscan/eps=0.5 --out " + (dir / "m.model").string());
    EXPECT_NE(result.exit_code, 0);
    EXPECT_NE(result.output.find("fixed by the observation store"), std::string::npos)
        << result.output;
    result = RunCli(experiment + "--reference-scan-points 0 --out " + metrics.string());
    ASSERT_EQ(result.exit_code, 0) << result.output;
    EXPECT_EQ(ReadJson(metrics)["config"]["dbscan"]["reference_scan_points"], 0);
    result = RunCli(experiment + "--frame lidar --axis-check-points 8");
    EXPECT_NE(result.exit_code, 0);
    EXPECT_NE(result.output.find("need the object frame"), std::string::npos) << result.output;
}

// The documented scale-out: N = 3 shards observed by three concurrent processes merge into what
// one unsharded observe writes, and train --observations on the shards writes the same model.
TEST(Cli, ShardedObservationStoresMergeIntoTheUnshardedOne) {
    const fs::path dir = frustum3d::testing::ScratchDir("cli_shards");
    const std::string root = (dir / "data").string();
    ASSERT_EQ(
        RunCli("synth --out " + root + " --scenes 6 --samples-per-scene 2 --no-images --seed 5")
            .exit_code,
        0);
    const std::string data = "--dataset nuscenes --dataroot " + root + " --version v1.0-synth ";
    const std::string self = std::string(FRUSTUM3D_BINARY_DIR) + "/frustum3d ";
    std::string shards = "(";
    for (int k = 0; k < 3; ++k) {
        shards += self + "observe " + data + "--threads 1 --shard " + std::to_string(k) +
                  "/3 --out " + (dir / ("shard" + std::to_string(k))).string() + " & ";
    }
    ASSERT_EQ(std::system((shards + "wait) >/dev/null 2>&1").c_str()), 0);
    Result result = RunCli("observe " + data + "--out " + (dir / "all").string());
    ASSERT_EQ(result.exit_code, 0) << result.output;
    EXPECT_NE(result.output.find("shard 0/1"), std::string::npos) << result.output;

    std::vector<frustum3d::ObservationStore> parts;
    size_t sharded_objects = 0;
    for (int k = 0; k < 3; ++k) {
        parts.push_back(
            frustum3d::ReadObservationStore((dir / ("shard" + std::to_string(k))).string()));
        EXPECT_EQ(parts.back().shard, k);
        EXPECT_GT(parts.back().objects.size(), 0u);  // 6 scenes: 2 per shard
        sharded_objects += parts.back().objects.size();
    }
    const frustum3d::ObservationStore merged = frustum3d::MergeObservationStores(parts);
    const frustum3d::ObservationStore all = frustum3d::ReadObservationStore((dir / "all").string());
    ASSERT_EQ(merged.objects.size(), all.objects.size());
    EXPECT_EQ(sharded_objects, all.objects.size());
    for (size_t i = 0; i < all.objects.size(); ++i) {
        EXPECT_EQ(merged.objects[i].annotation_token, all.objects[i].annotation_token);
        EXPECT_EQ(merged.objects[i].camera, all.objects[i].camera);
        EXPECT_TRUE(merged.samples[i].raw_features == all.samples[i].raw_features) << i;
        EXPECT_TRUE(merged.samples[i].cues == all.samples[i].cues) << i;
    }

    const fs::path a = dir / "from_shards.json", b = dir / "from_all.json";
    result = RunCli("train --observations " + (dir / "shard0").string() + " " +
                    (dir / "shard1").string() + " " + (dir / "shard2").string() + " --out " +
                    a.string());
    ASSERT_EQ(result.exit_code, 0) << result.output;
    ASSERT_EQ(
        RunCli("train --observations " + (dir / "all").string() + " --out " + b.string()).exit_code,
        0);
    nlohmann::json from_shards = ReadJson(a), from_all = ReadJson(b);
    from_shards.erase("training");
    from_all.erase("training");
    EXPECT_EQ(from_shards, from_all);
    // The learner may change; steps 1-3 may not.
    result = RunCli("train --observations " + (dir / "all").string() +
                    " --learner gbdt --gbdt-rounds 20 --out " + (dir / "gbdt.json").string());
    EXPECT_EQ(result.exit_code, 0) << result.output;
    EXPECT_EQ(ReadJson(dir / "gbdt.json")["class_models"][0]["regressors"][0]["learner"], "gbdt");
    EXPECT_EQ(ReadJson(dir / "gbdt.json")["class_models"][0]["cluster_scorer"]["learner"],
              "gbdt");  // the store's
    result = RunCli("train --observations " + (dir / "all").string() +
                    " --scorer-learner svr --out " + (dir / "svr_scorer.json").string());
    EXPECT_EQ(result.exit_code, 0) << result.output;
    EXPECT_EQ(ReadJson(dir / "svr_scorer.json")["class_models"][0]["cluster_scorer"]["learner"],
              "svr");
    EXPECT_EQ(ReadJson(dir / "svr_scorer.json")["class_models"][0]["regressors"][0]["learner"],
              "svr");
    result = RunCli("train --observations " + (dir / "all").string() +
                    " --scorer-learner forest --out " + (dir / "x.json").string());
    EXPECT_NE(result.exit_code, 0);
    EXPECT_FALSE(fs::exists(dir / "x.json"));
    result = RunCli("train --observations " + (dir / "all").string() + " --eps 3 --out " +
                    (dir / "x.json").string());
    EXPECT_NE(result.exit_code, 0);
    EXPECT_NE(result.output.find("fixed by the observation store"), std::string::npos);
    result = RunCli("observe " + data + "--shard 3/3 --out " + (dir / "x").string());
    EXPECT_NE(result.exit_code, 0);
    EXPECT_NE(result.output.find("0 <= K < N"), std::string::npos) << result.output;
}

// The tracked speed numbers: bench_pipeline --json writes every documented field.
TEST(Cli, BenchPipelineWritesTheTrackedNumbers) {
    const fs::path bench = fs::path(FRUSTUM3D_BINARY_DIR) / "bench" / "bench_pipeline";
    if (!fs::exists(bench)) GTEST_SKIP() << bench << " is not built (FRUSTUM3D_BUILD_BENCH off)";
    const fs::path dir = frustum3d::testing::ScratchDir("cli_bench_pipeline");
    ASSERT_EQ(RunCli("fixture --out " + (dir / "data").string()).exit_code, 0);
    const fs::path json_path = dir / "bench.json";
    const std::string command = bench.string() + " " + (dir / "data").string() +
                                " v1.0-tiny --json " + json_path.string() + " >/dev/null 2>&1";
    ASSERT_EQ(std::system(command.c_str()), 0);
    const nlohmann::json json = ReadJson(json_path);
    for (const char* key : {"median", "p90", "mean"}) {
        EXPECT_GT(json["inference_ms_per_object"][key].get<double>(), 0.0) << key;
    }
    EXPECT_GT(json["per_frame_ms"]["total"].get<double>(), 0.0);
    EXPECT_GT(json["train_1000_s"].get<double>(), 0.0);
    for (const char* key : {"frustum", "ground", "dbscan_choice", "features", "box_learners"}) {
        EXPECT_TRUE(json["stages_ms"].contains(key)) << key;
    }
    EXPECT_GT(json["objects"]["held_out"].get<int>(), 0);
    for (const char* key : {"threads_1", "threads_2"}) {
        EXPECT_GT(json["detect_ms_per_frame"][key].get<double>(), 0.0) << key;
    }
    EXPECT_EQ(json["detect_ms_per_frame"]["past_scans"], 5);
    EXPECT_TRUE(json.contains("dnn_frames_per_s"));  // null: measured with the default data only
    EXPECT_NE(std::system((bench.string() + " --bogus >/dev/null 2>&1").c_str()), 0);
}

TEST(Cli, TrainThenEvaluateAnotherScene) {
    const fs::path dir = frustum3d::testing::ScratchDir("cli_train_eval");
    ASSERT_EQ(RunCli("fixture --out " + (dir / "data").string()).exit_code, 0);
    const std::string data =
        "--dataset nuscenes --dataroot " + (dir / "data").string() + " --version v1.0-tiny ";
    const fs::path model = dir / "model.json", metrics = dir / "metrics.json";
    Result result = RunCli("train " + data + "--scenes scene-tiny-01 --out " + model.string());
    ASSERT_EQ(result.exit_code, 0) << result.output;
    const nlohmann::json model_json = ReadJson(model);
    EXPECT_EQ(model_json["format_version"].get<int>(), frustum3d::kModelFormatVersion);
    // One model per class (here: car), with the learner of every target and the settings its
    // fit used.
    ASSERT_EQ(model_json["class_models"].size(), 1u);
    const nlohmann::json& car = model_json["class_models"][0];
    EXPECT_EQ(car["class"], "car");
    EXPECT_TRUE(car["trained"].get<bool>());
    ASSERT_EQ(car["regressors"].size(), 10u);  // dx..h, yaw sin/cos, axis sin/cos
    EXPECT_EQ(car["regressors"][0]["learner"], "svr");
    EXPECT_GT(car["regressors"][0]["settings"]["gamma"].get<double>(), 0.0);
    // A class with too few training objects (9 pedestrians) is skipped and said so;
    // --shared-model keeps one model for both.
    const fs::path two = dir / "two_classes.json", shared = dir / "shared.json";
    result =
        RunCli("train " + data +
               "--scenes scene-tiny-01 --classes car,pedestrian --min-class-objects 10 --out " +
               two.string());
    ASSERT_EQ(result.exit_code, 0) << result.output;
    EXPECT_NE(result.output.find("skipped class pedestrian: 9 training objects"), std::string::npos)
        << result.output;
    const nlohmann::json two_json = ReadJson(two);
    ASSERT_EQ(two_json["class_models"].size(), 2u);
    EXPECT_FALSE(two_json["class_models"][1]["trained"].get<bool>());
    EXPECT_EQ(two_json["class_models"][1]["objects"].get<int>(), 9);
    EXPECT_LT(two_json["class_models"][1]["config"]["dbscan"]["eps"].get<double>(), 1.0);
    result = RunCli("train " + data + "--scenes scene-tiny-01 --classes car,pedestrian " +
                    "--shared-model --out " + shared.string());
    ASSERT_EQ(result.exit_code, 0) << result.output;
    EXPECT_FALSE(ReadJson(shared).contains("class_models"));
    EXPECT_EQ(ReadJson(shared)["regressors"].size(), 10u);
    result = RunCli("eval " + data + "--scenes scene-tiny-02 --model " + model.string() +
                    " --out " + metrics.string());
    ASSERT_EQ(result.exit_code, 0) << result.output;
    EXPECT_NE(result.output.find("Table 1"), std::string::npos) << result.output;
    const nlohmann::json json = ReadJson(metrics);
    EXPECT_EQ(json["instances"].get<int>(), 12);  // the cars of the second scene
    EXPECT_EQ(json["classes"].get<std::string>(), "car");
    EXPECT_GT(json["iou3d_mean"].get<double>(), 0.3);  // well-separated synthetic cars
    for (const char* key : {"r2", "mae", "timing_ms", "config", "filters"})
        EXPECT_TRUE(json.contains(key)) << key;

    // Bad input: a missing model, an unknown scene, a damaged model file.
    result = RunCli("eval " + data + "--model " + (dir / "nope.json").string());
    EXPECT_NE(result.exit_code, 0);
    EXPECT_NE(result.output.find("nope.json"), std::string::npos) << result.output;
    result = RunCli("experiment " + data +
                    "--protocol scene --train-scenes scene-x --test-scenes scene-tiny-02");
    EXPECT_NE(result.exit_code, 0);
    EXPECT_NE(result.output.find("scene-x"), std::string::npos) << result.output;
    const fs::path damaged = dir / "damaged.json";
    std::ofstream(damaged) << "{\"format_version\": 1, \"config\": {";
    result = RunCli("eval " + data + "--model " + damaged.string());
    EXPECT_NE(result.exit_code, 0);
    EXPECT_NE(result.output.find("damaged.json"), std::string::npos) << result.output;
}

// The boxes of a nuScenes submission written as moving vehicles.
size_t MovingBoxes(const nlohmann::json& written) {
    size_t moving = 0;
    for (const auto& [token, boxes] : written["results"].items()) {
        for (const auto& box : boxes) {
            moving += box["attribute_name"].get<std::string>() == "vehicle.moving";
        }
    }
    return moving;
}

TEST(Cli, EsfOptionsAndTimePartReachTheModelAndTheResults) {
    const fs::path dir = frustum3d::testing::ScratchDir("cli_esf_time_part");
    ASSERT_EQ(RunCli("fixture --out " + (dir / "data").string()).exit_code, 0);
    const std::string data =
        "--dataset nuscenes --dataroot " + (dir / "data").string() + " --version v1.0-tiny ";
    const fs::path model = dir / "model.json", results = dir / "results.json";
    Result result = RunCli("train " + data +
                           "--time-part train --esf-samples 300 --esf-grid 32 --esf-bins 16 "
                           "--grid-cells 6 --grid-cell-size 1.25 --front-check-points 25 "
                           "--front-check-reach 5 --front-check-link 0.3 "
                           "--front-check-grow-height 0.25 --front-check-grow-all "
                           "--split-eps-ratio 0.3 --split-growth 1.5 --out " +
                           model.string());
    ASSERT_EQ(result.exit_code, 0) << result.output;
    const nlohmann::json esf = ReadJson(model)["config"]["features"]["esf"];
    EXPECT_EQ(esf["samples"].get<int>(), 300);
    EXPECT_EQ(esf["grid"].get<int>(), 32);
    EXPECT_EQ(esf["bins"].get<int>(), 16);
    const nlohmann::json grid = ReadJson(model)["config"]["features"]["grid"];
    EXPECT_EQ(grid["cells"].get<int>(), 6);
    EXPECT_EQ(grid["cell_size"].get<double>(), 1.25);
    EXPECT_EQ(ReadJson(model)["config"]["front_choice"]["min_points"].get<int>(), 25);
    const nlohmann::json growth = ReadJson(model)["config"]["front_choice"]["scan_growth"];
    EXPECT_EQ(growth["reach"].get<double>(), 5.0);
    EXPECT_EQ(growth["link"].get<double>(), 0.3);
    EXPECT_EQ(growth["min_height"].get<double>(), 0.25);
    EXPECT_FALSE(growth["truncated_only"].get<bool>());
    // The check reads the object frame: asked for in the LiDAR frame, it is refused.
    const Result lidar_check = RunCli("train " + data +
                                      "--time-part train --frame lidar --front-check-points 10 "
                                      "--out " +
                                      (dir / "lidar.json").string());
    EXPECT_NE(lidar_check.exit_code, 0);
    EXPECT_NE(lidar_check.output.find("need the object frame"), std::string::npos)
        << lidar_check.output;
    EXPECT_FALSE(fs::exists(dir / "lidar.json"));
    const Result lidar_growth =
        RunCli("train " + data + "--time-part train --frame lidar " +
               "--front-check-reach 5 --out " + (dir / "lidar.json").string());
    EXPECT_NE(lidar_growth.exit_code, 0);
    EXPECT_NE(lidar_growth.output.find("--front-check-reach needs --frame object"),
              std::string::npos)
        << lidar_growth.output;
    EXPECT_FALSE(fs::exists(dir / "lidar.json"));
    EXPECT_EQ(ReadJson(model)["config"]["split"]["eps_ratio"].get<double>(), 0.3);
    EXPECT_EQ(ReadJson(model)["config"]["split"]["max_growth"].get<double>(), 1.5);
    // Two scenes of three samples: the train part holds the first two of each (4 of 6).
    EXPECT_NE(result.output.find("4 frames"), std::string::npos) << result.output;
    result = RunCli("detect " + data + "--time-part train --model " + model.string() + " --out " +
                    results.string() + " --heading-votes");
    ASSERT_EQ(result.exit_code, 0) << result.output;
    EXPECT_EQ(ReadJson(results)["results"].size(), 4u);  // the part only
    // The fixture's few objects train no front check: the votes say they count boxes alone.
    EXPECT_NE(result.output.find("no front check"), std::string::npos) << result.output;
    // The train part starts with its scenes: there is no earlier sample to run as history.
    EXPECT_EQ(result.output.find("earlier samples"), std::string::npos) << result.output;
    // A scene of 30 samples: train 24, 5 dropped, test 1, whose tracks start 29 samples earlier.
    const fs::path synth = dir / "synth";
    ASSERT_EQ(RunCli("synth --scenes 1 --samples-per-scene 30 --sweeps 2 --no-images --out " +
                     synth.string())
                  .exit_code,
              0);
    const std::string synth_data =
        "--dataset nuscenes --dataroot " + synth.string() + " --version v1.0-synth ";
    const fs::path synth_model = dir / "synth_model.json";
    result = RunCli("train " + synth_data + "--time-part train --esf-samples 300 --out " +
                    synth_model.string());
    ASSERT_EQ(result.exit_code, 0) << result.output;
    for (const bool history : {true, false}) {
        // Without past scans (the sweeps before the test sample already give velocities).
        result = RunCli("detect " + synth_data + "--time-part test --model " +
                        synth_model.string() + " --out " + results.string() + " --past-scans 0" +
                        (history ? "" : " --no-history"));
        ASSERT_EQ(result.exit_code, 0) << result.output;
        const nlohmann::json written = ReadJson(results);
        EXPECT_EQ(written["results"].size(), 1u);
        EXPECT_EQ(result.output.find("29 earlier samples") != std::string::npos, history)
            << result.output;
        // With history the test sample's moving cars have velocities; alone, none can.
        EXPECT_EQ(MovingBoxes(written) > 0, history) << result.output;
    }
    // With past scans (the default) the test sample alone has moving cars: its two sweeps 0.05
    // and 0.1 s before show them move, as a robot's previous scans would.
    result = RunCli("detect " + synth_data + "--time-part test --model " + synth_model.string() +
                    " --out " + results.string() + " --no-history");
    ASSERT_EQ(result.exit_code, 0) << result.output;
    EXPECT_GT(MovingBoxes(ReadJson(results)), 0u) << result.output;
    // --still-significance reaches the tracker: without the still test more boxes of the test
    // sample carry a (jitter) velocity.
    std::map<std::string, size_t> with_velocity;
    for (const std::string still : {"2.5", "0"}) {
        result =
            RunCli("detect " + synth_data + "--time-part test --model " + synth_model.string() +
                   " --out " + results.string() + " --past-scans 0 --still-significance " + still);
        ASSERT_EQ(result.exit_code, 0) << result.output;
        const nlohmann::json written = ReadJson(results);  // outlives the loop over its items
        for (const auto& [token, boxes] : written["results"].items()) {
            for (const auto& box : boxes) {
                with_velocity[still] += box["velocity"][0].get<double>() != 0.0 ||
                                        box["velocity"][1].get<double>() != 0.0;
            }
        }
    }
    EXPECT_GT(with_velocity["0"], with_velocity["2.5"]);

    // Bad values are refused before anything runs, and nothing is written.
    for (const std::string bad :
         {"--esf-grid 1", "--esf-bins 0", "--time-part later", "--grid-cells 0", "--grid-cells 65",
          "--grid-cell-size 0", "--front-check-points -1", "--split-eps-ratio 1",
          "--split-eps-ratio -0.1", "--split-growth 0"}) {
        const fs::path none = dir / "none.json";
        result = RunCli("train " + data + bad + " --out " + none.string());
        EXPECT_NE(result.exit_code, 0) << bad;
        EXPECT_NE(result.output.find(bad.substr(0, bad.find(' '))), std::string::npos)
            << bad << ": " << result.output;
        EXPECT_FALSE(fs::exists(none)) << bad;
    }
    for (const auto& [bad, message] :
         {std::pair<std::string, std::string>{"--heading-votes --no-track",
                                              "--heading-votes needs tracking"},
          {"--pedestrian-heading-from-motion -1", "--pedestrian-heading-from-motion"},
          {"--still-significance -1", "--still-significance"},
          {"--still-significance nan", "--still-significance"},
          {"--past-scans -1", "--past-scans"},
          {"--past-scan-age 0", "--past-scan-age"},
          {"--past-scan-age nan", "--past-scan-age"}}) {
        const fs::path none = dir / "none.json";
        result = RunCli("detect " + data + "--model " + model.string() + " " + bad + " --out " +
                        none.string());
        EXPECT_NE(result.exit_code, 0) << bad;
        EXPECT_NE(result.output.find(message), std::string::npos) << bad << ": " << result.output;
        EXPECT_FALSE(fs::exists(none)) << bad;
    }
}

TEST(Cli, ExperimentOnRealKitti) {
    FRUSTUM3D_REQUIRE_SHARED("data/kitti");
    const fs::path dir = frustum3d::testing::ScratchDir("cli_kitti_experiment");
    const fs::path metrics = dir / "metrics.json";
    const Result result = RunCli("experiment --dataset kitti --dataroot " +
                                 (frustum3d::testing::SharedDir() / "data/kitti").string() +
                                 " --protocol paper --seed 1 --out " + metrics.string());
    ASSERT_EQ(result.exit_code, 0) << result.output;
    EXPECT_NE(result.output.find("Table 2"), std::string::npos) << result.output;
    const nlohmann::json json = ReadJson(metrics);
    EXPECT_GE(json["instances"].get<int>(), 5);
    EXPECT_GT(json["iou3d_mean"].get<double>(), 0.0);
}

TEST(Cli, DetectWritesKittiResultsForEveryFrame) {
    FRUSTUM3D_REQUIRE_SHARED("data/kitti");
    const fs::path dir = frustum3d::testing::ScratchDir("cli_kitti_detect");
    const std::string data =
        "--dataset kitti --dataroot " + (frustum3d::testing::SharedDir() / "data/kitti").string();
    const fs::path model = dir / "model.json", results = dir / "results";
    Result result = RunCli("train " + data + " --out " + model.string());
    ASSERT_EQ(result.exit_code, 0) << result.output;
    result = RunCli("detect " + data + " --model " + model.string() + " --out " + results.string());
    ASSERT_EQ(result.exit_code, 0) << result.output;
    int files = 0, cars = 0;
    EXPECT_TRUE(fs::exists(results / frustum3d::StagedFolder::kOutputMarker));
    for (const auto& entry : fs::directory_iterator(results)) {
        if (entry.path().filename() == frustum3d::StagedFolder::kOutputMarker) continue;
        ++files;
        std::ifstream in(entry.path());
        std::string type;
        double values[15];
        while (in >> type) {
            for (double& v : values) ASSERT_TRUE(in >> v) << entry.path();
            EXPECT_EQ(type, "Car");
            EXPECT_GT(values[14], 0.0);  // score
            EXPECT_GT(values[12], 0.0);  // z: in front of the camera
            ++cars;
        }
    }
    EXPECT_EQ(files, 12);
    EXPECT_EQ(cars, 38);  // every labelled car gets a box
    // The official KITTI evaluation scores them (on the training frames: a path check, not a
    // result): valid Car AP in [0, 100] for every difficulty, R11 and R40.
    const fs::path summary = dir / "kitti_summary.json";
    result = RunCli("evaluate " + data + " --results " + results.string() + " --out " +
                    summary.string());
    ASSERT_EQ(result.exit_code, 0) << result.output;
    EXPECT_NE(result.output.find("Car AP_R40@0.70"), std::string::npos) << result.output;
    const nlohmann::json json = ReadJson(summary);
    for (const char* interpolation : {"R11", "R40"}) {
        ASSERT_TRUE(json.contains(interpolation)) << json.dump();
        for (const char* difficulty : {"easy", "moderate", "hard"}) {
            const double ap = json[interpolation]["Car"]["3d"][difficulty].get<double>();
            EXPECT_GE(ap, 0.0);
            EXPECT_LE(ap, 100.0);
        }
    }
    // A results folder that is missing is an error naming it.
    result = RunCli("evaluate " + data + " --format kitti --results " + (dir / "none").string());
    EXPECT_NE(result.exit_code, 0);
    EXPECT_NE(result.output.find("none"), std::string::npos) << result.output;
    // A results format that the dataset cannot hold is refused.
    result = RunCli("detect " + data + " --model " + model.string() + " --format nuscenes --out " +
                    (dir / "x.json").string());
    EXPECT_NE(result.exit_code, 0);
}

TEST(Cli, DetectWritesANuScenesSubmissionThatEvaluates) {
    const fs::path dir = frustum3d::testing::ScratchDir("cli_detect_nuscenes");
    ASSERT_EQ(RunCli("fixture --out " + (dir / "data").string()).exit_code, 0);
    const std::string data =
        "--dataset nuscenes --dataroot " + (dir / "data").string() + " --version v1.0-tiny ";
    const fs::path model = dir / "model.json", results = dir / "results.json";
    Result result = RunCli("train " + data + "--out " + model.string());
    ASSERT_EQ(result.exit_code, 0) << result.output;
    const fs::path tracks = dir / "tracks.json";
    result = RunCli("detect " + data + "--model " + model.string() + " --out " + results.string() +
                    " --tracks " + tracks.string() + " --report " + (dir / "report").string());
    ASSERT_EQ(result.exit_code, 0) << result.output;
    EXPECT_NE(result.output.find("tracks: "), std::string::npos) << result.output;
    const nlohmann::json submission = ReadJson(results);
    EXPECT_EQ(submission["results"].size(), 6u);  // every sample, boxes or not
    size_t with_velocity = 0;
    for (const auto& [token, boxes] : submission["results"].items()) {
        for (const auto& box : boxes) {
            EXPECT_EQ(box["sample_token"].get<std::string>(), token);
            EXPECT_EQ(box["detection_name"].get<std::string>(), "car");
            // The attribute follows the tracked speed (zero until a track spans 0.3 s).
            const double speed =
                std::hypot(box["velocity"][0].get<double>(), box["velocity"][1].get<double>());
            with_velocity += speed > 0.0;
            EXPECT_EQ(box["attribute_name"].get<std::string>(),
                      speed > 1.0 ? "vehicle.moving" : "vehicle.parked");
            EXPECT_EQ(box["rotation"].size(), 4u);
        }
    }
    EXPECT_GT(with_velocity, 0u);
    // The tracking submission: the same samples, each box with a track id of its scene.
    const nlohmann::json tracking = ReadJson(tracks);
    EXPECT_EQ(tracking["results"].size(), 6u);
    std::set<std::string> ids;
    for (const auto& [token, boxes] : tracking["results"].items()) {
        for (const auto& box : boxes) {
            EXPECT_EQ(box["sample_token"].get<std::string>(), token);
            EXPECT_EQ(box["tracking_name"].get<std::string>(), "car");
            EXPECT_GE(box["tracking_score"].get<double>(), 0.0);
            EXPECT_EQ(box["translation"].size(), 3u);
            ids.insert(box["tracking_id"].get<std::string>());
        }
    }
    EXPECT_FALSE(ids.empty());
    EXPECT_NE(RunCli("detect " + data + "--model " + model.string() + " --out " + results.string() +
                     " --tracks " + tracks.string() + " --no-track")
                  .exit_code,
              0);
    // The report evaluated it: the well-separated fixture cars are found (trained on them).
    const nlohmann::json summary = ReadJson(dir / "report/nuscenes_summary.json");
    EXPECT_GT(summary["label_aps"]["car"]["2.0"].get<double>(), 0.5);
    EXPECT_TRUE(fs::exists(dir / "report/index.html"));
    result = RunCli("evaluate " + data + "--results " + results.string());
    ASSERT_EQ(result.exit_code, 0) << result.output;
    EXPECT_NE(result.output.find("NDS"), std::string::npos);
    // Detector proposals without their inputs are a clear error.
    result = RunCli("detect " + data + "--model " + model.string() + " --proposals dnn --out " +
                    (dir / "x.json").string());
    EXPECT_NE(result.exit_code, 0);
    EXPECT_NE(result.output.find("--detector"), std::string::npos) << result.output;
    result = RunCli("train " + data + "--proposals file --out " + (dir / "m.json").string());
    EXPECT_NE(result.exit_code, 0);
    EXPECT_NE(result.output.find("--detections"), std::string::npos) << result.output;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// evaluate: the fixture's ground truth written as a nuScenes submission and scored by the CLI.

TEST(Cli, EvaluateNuScenesSubmissionOnTheFixture) {
    const fs::path dir = frustum3d::testing::ScratchDir("cli_evaluate");
    const fs::path data = dir / "data";
    ASSERT_EQ(RunCli("fixture --out " + data.string()).exit_code, 0);
    frustum3d::DatasetOptions options;
    options.version = "v1.0-tiny";
    const frustum3d::NuScenesDataset dataset(data.string(), options);
    frustum3d::NuScenesSubmission submission;
    for (const auto& sample : frustum3d::NuScenesEvalSamples(dataset)) {
        frustum3d::NuScenesSampleBoxes boxes{sample.sample_token, sample.gt};
        for (auto& box : boxes.boxes) box.detection_score = 0.9;
        submission.results.push_back(std::move(boxes));
    }
    const fs::path results = dir / "results.json";
    frustum3d::WriteNuScenesSubmission(results.string(), submission);

    const std::string base = "evaluate --dataset nuscenes --dataroot " + data.string() +
                             " --version v1.0-tiny --results " + results.string();
    const fs::path summary = dir / "summary.json";
    Result result = RunCli(base + " --format nuscenes --out " + summary.string());
    ASSERT_EQ(result.exit_code, 0) << result.output;
    EXPECT_NE(result.output.find("mAP: 0.3000\n"), std::string::npos) << result.output;
    EXPECT_NE(result.output.find("Per-class results:"), std::string::npos) << result.output;
    const nlohmann::json json = ReadJson(summary);
    EXPECT_NEAR(json["mean_ap"].get<double>(), 0.3, 1e-12);
    EXPECT_NEAR(json["label_aps"]["car"]["0.5"].get<double>(), 1.0, 1e-14);

    // One scene only: the submission has samples the split does not.
    result = RunCli(base + " --split tiny_train");
    EXPECT_EQ(result.exit_code, 1);
    EXPECT_NE(result.output.find("not in the evaluated split"), std::string::npos) << result.output;
    result = RunCli(base + " --format kitti");
    EXPECT_EQ(result.exit_code, 1);
    EXPECT_NE(result.output.find("needs --dataset kitti"), std::string::npos) << result.output;
    result = RunCli("evaluate --help");
    EXPECT_EQ(result.exit_code, 0);
    EXPECT_NE(result.output.find("--results"), std::string::npos) << result.output;
}
