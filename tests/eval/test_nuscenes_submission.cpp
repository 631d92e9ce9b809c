// nuScenes submissions (read, validate, write), attributes, LiDAR boxes as global submission
// boxes, and the evaluation's ground truth taken from a dataset (velocity as the devkit's
// box_velocity, ego position, attributes, bicycle racks).
//
// Labels beside unit (tests/CMakeLists.txt; gtest patterns, ':' between):
// ctest-label real-data: NuScenesGroundTruth.RealNuScenesKeyframe

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "frustum3d/core/geometry/transform.hpp"
#include "frustum3d/datasets/fixture.hpp"
#include "frustum3d/datasets/nuscenes.hpp"
#include "frustum3d/datasets/nuscenes_ground_truth.hpp"
#include "frustum3d/eval/nuscenes_detection.hpp"
#include "frustum3d/io/errors.hpp"
#include "frustum3d/io/nuscenes_submission.hpp"
#include "testing_support.hpp"

namespace fs = std::filesystem;
using frustum3d::DatasetError;
using frustum3d::NuScenesBox;
using frustum3d::NuScenesSubmission;
using frustum3d::NuScenesSubmissionCheck;
using nlohmann::json;

namespace {

json BoxJson(const std::string& sample) {
    return {{"sample_token", sample},        {"translation", {1.0, 2.0, 3.0}},
            {"size", {1.5, 4.0, 1.6}},       {"rotation", {1.0, 0.0, 0.0, 0.0}},
            {"velocity", {0.5, -0.5}},       {"detection_name", "car"},
            {"detection_score", 0.75},       {"attribute_name", "vehicle.parked"},
            {"attribute_scores", {0.1, 0.2}}};  // other fields are ignored
}

json SubmissionJson() {
    return {{"meta",
             {{"use_camera", true},
              {"use_lidar", true},
              {"use_radar", false},
              {"use_map", false},
              {"use_external", false}}},
            {"results", {{"sa", {BoxJson("sa"), BoxJson("sa")}}, {"sb", json::array()}}}};
}

NuScenesSubmissionCheck Split() {
    NuScenesSubmissionCheck check;
    check.sample_tokens = {"sa", "sb"};
    return check;
}

/// The DatasetError message of parsing `text` (fails the test when nothing is thrown).
std::string ErrorOf(const std::string& text, const NuScenesSubmissionCheck& check = Split()) {
    try {
        frustum3d::ParseNuScenesSubmission(text, "sub.json", check);
    } catch (const DatasetError& e) {
        EXPECT_EQ(e.path(), "sub.json");
        return e.what();
    }
    ADD_FAILURE() << "expected a DatasetError for " << text.substr(0, 200);
    return "";
}

std::string ErrorOf(const json& j, const NuScenesSubmissionCheck& check = Split()) {
    return ErrorOf(j.dump(), check);
}

json ReadJsonFile(const fs::path& path) {
    std::ifstream in(path);
    return json::parse(in);
}

bool Contains(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Reading and writing.

TEST(NuScenesSubmission, ReadsTheOfficialFormat) {
    const NuScenesSubmission s =
        frustum3d::ParseNuScenesSubmission(SubmissionJson().dump(), "sub.json", Split());
    EXPECT_TRUE(s.meta.use_camera);
    EXPECT_TRUE(s.meta.use_lidar);
    EXPECT_FALSE(s.meta.use_radar);
    ASSERT_EQ(s.results.size(), 2u);
    EXPECT_EQ(s.results[0].sample_token, "sa");
    ASSERT_EQ(s.results[0].boxes.size(), 2u);
    EXPECT_TRUE(s.results[1].boxes.empty());
    const NuScenesBox& box = s.results[0].boxes[0];
    EXPECT_EQ(box.translation, Eigen::Vector3d(1, 2, 3));
    EXPECT_EQ(box.size, Eigen::Vector3d(1.5, 4.0, 1.6));
    EXPECT_EQ(box.velocity, Eigen::Vector2d(0.5, -0.5));
    EXPECT_EQ(box.detection_name, "car");
    EXPECT_EQ(box.detection_score, 0.75);
    EXPECT_EQ(box.attribute_name, "vehicle.parked");
    EXPECT_EQ(box.num_pts, -1);
}

TEST(NuScenesSubmission, WriteThenReadIsExact) {
    NuScenesSubmission s;
    s.meta.use_lidar = true;
    NuScenesBox box;
    box.sample_token = "t1";
    box.translation = {409.98912345678901, 1164.0991234, 1.6234567890123};
    box.size = {2.2345678901234, 7.1, 3.3};
    box.rotation = {0.1234567890123456, 0.0, 0.0, 0.9923541234567891};
    box.velocity = {1.0 / 3.0, -2.0 / 7.0};
    box.detection_name = "truck";
    box.detection_score = 0.123456789012345678;
    box.attribute_name = "vehicle.moving";
    s.results = {{"t1", {box}}, {"t2", {}}};
    const fs::path dir = frustum3d::testing::ScratchDir("nuscenes_submission_write");
    const fs::path path = dir / "out" / "results.json";
    frustum3d::WriteNuScenesSubmission(path.string(), s);
    for (const auto& entry : fs::directory_iterator(path.parent_path())) {
        EXPECT_FALSE(Contains(entry.path().filename().string(), ".tmp")) << entry.path();
    }
    const NuScenesSubmission back = frustum3d::ReadNuScenesSubmission(path.string());
    ASSERT_EQ(back.results.size(), 2u);
    const NuScenesBox& b = back.results[0].boxes.at(0);
    EXPECT_EQ(b.translation, box.translation);
    EXPECT_EQ(b.size, box.size);
    EXPECT_EQ(b.rotation, box.rotation);
    EXPECT_EQ(b.velocity, box.velocity);
    EXPECT_EQ(b.detection_score, box.detection_score);
    EXPECT_EQ(b.attribute_name, box.attribute_name);
    EXPECT_TRUE(back.meta.use_lidar);
    EXPECT_EQ(back.results[1].sample_token, "t2");
    // The official layout: meta and results at the top, fields by name.
    const json j = ReadJsonFile(path);
    EXPECT_EQ(j["results"]["t1"][0]["detection_name"], "truck");
    EXPECT_EQ(j["results"]["t1"][0]["size"].size(), 3u);
    EXPECT_EQ(j["meta"]["use_map"], false);

    box.velocity.x() = std::nan("");
    s.results[0].boxes[0] = box;
    EXPECT_THROW(frustum3d::NuScenesSubmissionToJson(s), std::invalid_argument);
}

TEST(NuScenesSubmission, SampleSetMustBeTheSplit) {
    json j = SubmissionJson();
    j["results"].erase("sb");
    std::string message = ErrorOf(j);
    EXPECT_TRUE(Contains(message, "1 of the 2 samples")) << message;
    EXPECT_TRUE(Contains(message, "'sb'")) << message;
    j = SubmissionJson();
    j["results"]["sc"] = json::array();
    message = ErrorOf(j);
    EXPECT_TRUE(Contains(message, "not in the evaluated split")) << message;
    EXPECT_TRUE(Contains(message, "'sc'")) << message;
    // Without a split every sample is accepted.
    EXPECT_NO_THROW(frustum3d::ParseNuScenesSubmission(j.dump(), "sub.json", {}));
}

TEST(NuScenesSubmission, BoxErrorsNameTheSampleBoxAndField) {
    struct Case {
        const char* field;
        json value;
        const char* expected;
    };
    const std::vector<Case> cases = {
        {"detection_name", "lorry", "unknown detection_name 'lorry'"},
        {"detection_name", 3, "detection_name is not a string"},
        {"detection_score", "high", "detection_score is not a number"},
        {"translation", {1.0, 2.0}, "translation must be a list of 3 numbers"},
        {"size", {1.0, 0.0, 1.0}, "size must be positive"},
        {"rotation", {0.0, 0.0, 0.0, 0.0}, "zero quaternion"},
        {"velocity", {1.0, "x"}, "velocity[1] is not a number"},
        {"attribute_name", "cycle.with_rider", "not valid for car"},
        {"attribute_name", "vehicle.flying", "not valid for car"},
        {"sample_token", "sb", "differs from the sample"},
    };
    for (const auto& c : cases) {
        json j = SubmissionJson();
        j["results"]["sa"][1][c.field] = c.value;
        const std::string message = ErrorOf(j);
        EXPECT_TRUE(Contains(message, "sub.json: results['sa'][1]")) << message;
        EXPECT_TRUE(Contains(message, c.expected)) << c.field << ": " << message;
    }
    json j = SubmissionJson();
    j["results"]["sa"][0].erase("velocity");
    EXPECT_TRUE(Contains(ErrorOf(j), "missing field 'velocity'"));
    // Barriers and cones ignore attributes; an empty attribute is always accepted.
    j = SubmissionJson();
    j["results"]["sa"][0]["detection_name"] = "barrier";
    j["results"]["sa"][1]["attribute_name"] = "";
    EXPECT_NO_THROW(frustum3d::ParseNuScenesSubmission(j.dump(), "sub.json", Split()));
}

TEST(NuScenesSubmission, NonFiniteAndMalformedJson) {
    std::string text = SubmissionJson().dump();
    const size_t at = text.find("0.5");
    ASSERT_NE(at, std::string::npos);
    std::string nan_text = text;
    nan_text.replace(at, 3, "NaN");
    EXPECT_TRUE(Contains(ErrorOf(nan_text), "NaN or Infinity")) << ErrorOf(nan_text);
    // 1e999 overflows to infinity.
    std::string inf_text = text;
    inf_text.replace(at, 3, "1e999");
    const std::string inf_message = ErrorOf(inf_text);
    EXPECT_TRUE(Contains(inf_message, "sub.json")) << inf_message;
    // Truncated in the middle, malformed, not an object, no results, no meta.
    EXPECT_TRUE(Contains(ErrorOf(text.substr(0, text.size() / 2)), "malformed or truncated JSON"));
    EXPECT_TRUE(Contains(ErrorOf(std::string("{\"meta\": {}, \"results\": {,}}")),
                         "malformed or truncated JSON"));
    EXPECT_TRUE(Contains(ErrorOf(std::string("[1, 2]")), "expected an object"));
    EXPECT_TRUE(Contains(ErrorOf(json{{"meta", json::object()}}), "no field \"results\""));
    EXPECT_TRUE(Contains(ErrorOf(json{{"results", json::object()}}), "no field \"meta\""));
    EXPECT_TRUE(Contains(ErrorOf(json{{"meta", {{"use_lidar", 1}}}, {"results", json::object()}}),
                         "meta.use_lidar"));
    EXPECT_TRUE(Contains(ErrorOf(std::string("{\"meta\": {}, \"results\": {\"sa\": [], \"sa\": "
                                             "[]}}")),
                         "appears twice"));
    EXPECT_TRUE(Contains(ErrorOf(json{{"meta", json::object()}, {"results", {{"sa", 3}}}}),
                         "is not a list of boxes"));
}

TEST(NuScenesSubmission, AtMost500BoxesPerSample) {
    json j = SubmissionJson();
    j["results"]["sa"] = json::array();
    for (int i = 0; i < 500; ++i) j["results"]["sa"].push_back(BoxJson("sa"));
    EXPECT_NO_THROW(frustum3d::ParseNuScenesSubmission(j.dump(), "sub.json", Split()));
    j["results"]["sa"].push_back(BoxJson("sa"));
    const std::string message = ErrorOf(j);
    EXPECT_TRUE(Contains(message, "has 501 boxes; at most 500")) << message;
}

TEST(NuScenesSubmission, MissingFileAndTruncatedFile) {
    const fs::path dir = frustum3d::testing::ScratchDir("nuscenes_submission_files");
    try {
        frustum3d::ReadNuScenesSubmission((dir / "absent.json").string());
        ADD_FAILURE() << "expected an error";
    } catch (const DatasetError& e) {
        EXPECT_TRUE(Contains(e.what(), "absent.json: file not found")) << e.what();
    }
    const std::string text = SubmissionJson().dump();
    const fs::path truncated = dir / "truncated.json";
    std::ofstream(truncated) << text.substr(0, text.size() - 7);
    try {
        frustum3d::ReadNuScenesSubmission(truncated.string());
        ADD_FAILURE() << "expected an error";
    } catch (const DatasetError& e) {
        EXPECT_EQ(e.path(), truncated.string());
        EXPECT_TRUE(Contains(e.what(), "truncated")) << e.what();
    }
}

// ---------------------------------------------------------------------------------------------
// Attributes and boxes from the LiDAR frame.

TEST(NuScenesSubmission, AttributesPerClass) {
    const std::map<std::string, std::string> defaults = {{"car", "vehicle.parked"},
                                                         {"truck", "vehicle.parked"},
                                                         {"trailer", "vehicle.parked"},
                                                         {"construction_vehicle", "vehicle.parked"},
                                                         {"bus", "vehicle.moving"},
                                                         {"pedestrian", "pedestrian.moving"},
                                                         {"motorcycle", "cycle.without_rider"},
                                                         {"bicycle", "cycle.without_rider"},
                                                         {"barrier", ""},
                                                         {"traffic_cone", ""}};
    for (const auto& [name, attribute] : defaults) {
        EXPECT_EQ(frustum3d::DefaultAttribute(name), attribute) << name;
        EXPECT_TRUE(frustum3d::IsValidAttributeFor(name, attribute)) << name;
        EXPECT_TRUE(frustum3d::IsValidAttributeFor(name, "")) << name;
    }
    EXPECT_EQ(frustum3d::NuScenesClassAttributes("pedestrian").size(), 3u);
    EXPECT_TRUE(frustum3d::NuScenesClassAttributes("barrier").empty());
    EXPECT_FALSE(frustum3d::IsValidAttributeFor("pedestrian", "vehicle.moving"));
    EXPECT_TRUE(frustum3d::IsValidAttributeFor("traffic_cone", "vehicle.moving"));  // ignored
    EXPECT_FALSE(frustum3d::IsValidAttributeFor("traffic_cone", "unknown"));
    EXPECT_THROW(frustum3d::DefaultAttribute("van"), std::invalid_argument);
}

TEST(NuScenesSubmission, AttributeFromSpeedThresholds) {
    using frustum3d::AttributeFromSpeed;
    EXPECT_EQ(AttributeFromSpeed("car", 8.0, true), "vehicle.moving");
    EXPECT_EQ(AttributeFromSpeed("car", 0.4, true), "vehicle.parked");
    EXPECT_EQ(AttributeFromSpeed("bus", 0.4, true), "vehicle.stopped");
    EXPECT_EQ(AttributeFromSpeed("truck", 1.01, true), "vehicle.moving");
    EXPECT_EQ(AttributeFromSpeed("car", 8.0, false), "vehicle.parked");  // unknown: the default
    EXPECT_EQ(AttributeFromSpeed("pedestrian", 1.2, true), "pedestrian.moving");
    EXPECT_EQ(AttributeFromSpeed("pedestrian", 0.2, true), "pedestrian.standing");
    EXPECT_EQ(AttributeFromSpeed("bicycle", 4.0, true), "cycle.with_rider");
    EXPECT_EQ(AttributeFromSpeed("motorcycle", 0.0, true), "cycle.without_rider");
    EXPECT_EQ(AttributeFromSpeed("traffic_cone", 3.0, true), "");
    EXPECT_EQ(AttributeFromSpeed("car", std::nan(""), true), "vehicle.parked");
    EXPECT_THROW(AttributeFromSpeed("van", 1.0, true), std::invalid_argument);
    for (const char* cls : {"car", "bus", "pedestrian", "bicycle", "barrier"}) {
        for (const double speed : {0.0, 0.7, 5.0}) {
            EXPECT_TRUE(frustum3d::IsValidAttributeFor(cls, AttributeFromSpeed(cls, speed, true)));
        }
    }
}

TEST(NuScenesSubmission, LidarBoxToGlobalThroughATiltedLidar) {
    // A LiDAR yawed by 30 degrees and tilted by 2 degrees about its x axis.
    const Eigen::Quaterniond rotation =
        frustum3d::QuaternionFromYaw(std::numbers::pi / 6.0) *
        Eigen::Quaterniond(
            Eigen::AngleAxisd(2.0 * std::numbers::pi / 180.0, Eigen::Vector3d::UnitX()));
    const frustum3d::Transform T = frustum3d::MakeTransform({100.0, -20.0, 1.8}, rotation);
    frustum3d::Box3D box;
    box.center = {10.0, 5.0, -1.0};
    box.w = 1.9;
    box.l = 4.5;
    box.h = 1.6;
    box.yaw = 0.8;
    const NuScenesBox g = frustum3d::SubmissionBoxFromLidar(box, T, "tok", "car", 0.6, {1.0, 2.0});
    EXPECT_EQ(g.sample_token, "tok");
    EXPECT_TRUE(g.translation.isApprox(T * box.center, 1e-12));
    EXPECT_EQ(g.size, Eigen::Vector3d(1.9, 4.5, 1.6));
    EXPECT_EQ(g.attribute_name, "vehicle.parked");
    EXPECT_EQ(g.detection_score, 0.6);
    EXPECT_EQ(g.velocity, Eigen::Vector2d(1.0, 2.0));
    // Yaw-only about global z, along the horizontal part of the tilted heading.
    EXPECT_EQ(g.rotation[1], 0.0);
    EXPECT_EQ(g.rotation[2], 0.0);
    const Eigen::Vector3d heading =
        rotation * Eigen::Vector3d(std::cos(box.yaw), std::sin(box.yaw), 0.0);
    const double yaw = std::atan2(2.0 * g.rotation[0] * g.rotation[3],
                                  g.rotation[0] * g.rotation[0] - g.rotation[3] * g.rotation[3]);
    EXPECT_NEAR(yaw, std::atan2(heading.y(), heading.x()), 1e-12);
    // The tilt moves the heading off box.yaw + 30 degrees, but only slightly.
    EXPECT_NEAR(yaw, box.yaw + std::numbers::pi / 6.0, 0.01);
    EXPECT_GT(std::abs(yaw - (box.yaw + std::numbers::pi / 6.0)), 1e-6);

    EXPECT_EQ(frustum3d::SubmissionBoxFromLidar(box, T, "tok", "bicycle", 0.6, {0.0, 0.0},
                                                "cycle.with_rider")
                  .attribute_name,
              "cycle.with_rider");
    EXPECT_THROW(frustum3d::SubmissionBoxFromLidar(box, T, "tok", "car", 0.6, {0.0, 0.0},
                                                   "pedestrian.moving"),
                 std::invalid_argument);
    EXPECT_THROW(frustum3d::SubmissionBoxFromLidar(box, T, "tok", "car", std::nan("")),
                 std::invalid_argument);
    box.w = 0.0;
    EXPECT_THROW(frustum3d::SubmissionBoxFromLidar(box, T, "tok", "car", 0.5),
                 std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Ground truth from a dataset (the tiny fixture: 2 scenes x 3 samples 0.5 s apart, moving
// objects, prev/next links).

namespace {

fs::path Fixture(const std::string& name) {
    const fs::path dir = frustum3d::testing::ScratchDir("nuscenes_gt_" + name);
    frustum3d::WriteTinyNuScenesFixture(dir.string());
    return dir;
}

frustum3d::DatasetOptions Tiny() {
    frustum3d::DatasetOptions options;
    options.version = "v1.0-tiny";
    return options;
}

/// The centre of `instance` in frame `index`, and the frame's time [s].
bool CentreOf(const frustum3d::NuScenesDataset& dataset, size_t index, const std::string& instance,
              Eigen::Vector3d* centre, double* time) {
    const frustum3d::Frame frame = dataset.LoadFrame(index, false);
    *time = 1e-6 * double(frame.timestamp);
    for (const auto& a : frame.annotations) {
        if (a.instance_token == instance) {
            *centre = a.box_global.center;
            return true;
        }
    }
    return false;
}

}  // namespace

TEST(NuScenesGroundTruth, VelocityIsTheDevkitsBoxVelocity) {
    const fs::path dir = Fixture("velocity");
    const frustum3d::NuScenesDataset dataset(dir.string(), Tiny());
    ASSERT_EQ(dataset.NumFrames(), 6u);
    int checked = 0, moving = 0;
    for (size_t i = 0; i < dataset.NumFrames(); ++i) {
        const frustum3d::Frame frame = dataset.LoadFrame(i, false);
        const size_t first = i / 3 * 3, last = first + 2;  // the scene's frames
        for (const auto& a : frame.annotations) {
            Eigen::Vector3d before, after;
            double t_before = 0, t_after = 0;
            const size_t b = i > first ? i - 1 : i, n = i < last ? i + 1 : i;
            ASSERT_TRUE(CentreOf(dataset, b, a.instance_token, &before, &t_before));
            ASSERT_TRUE(CentreOf(dataset, n, a.instance_token, &after, &t_after));
            const Eigen::Vector2d expected = (after - before).head<2>() / (t_after - t_before);
            EXPECT_NEAR(a.velocity_global.x(), expected.x(), 1e-9) << a.token;
            EXPECT_NEAR(a.velocity_global.y(), expected.y(), 1e-9) << a.token;
            ++checked;
            moving += a.velocity_global.norm() > 0.5 ? 1 : 0;
        }
        // The ego pose is the LIDAR_TOP keyframe's; the LiDAR sits on it.
        EXPECT_LT((frame.T_global_ego.translation() - frame.T_global_lidar.translation())
                      .head<2>()
                      .norm(),
                  2.0);
        EXPECT_FALSE(frame.T_global_ego.isApprox(frame.T_global_lidar));
    }
    EXPECT_EQ(checked, 48);
    EXPECT_GT(moving, 0);
}

TEST(NuScenesGroundTruth, VelocityRespectsTheTimeLimit) {
    // Samples at 0, 1.6 and 2.9 s: the forward difference over 1.6 s is refused (> 1.5 s), the
    // centred one over 2.9 s is kept (<= 3 s), the backward one over 1.3 s is kept.
    const fs::path dir = Fixture("velocity_limit");
    const fs::path sample_path = dir / "v1.0-tiny" / "sample.json";
    json samples = ReadJsonFile(sample_path);
    std::map<std::string, std::vector<size_t>> by_scene;
    for (size_t i = 0; i < samples.size(); ++i) {
        by_scene[samples[i]["scene_token"].get<std::string>()].push_back(i);
    }
    const int64_t offsets[] = {0, 1600000, 2900000};
    for (auto& [scene, indices] : by_scene) {
        std::sort(indices.begin(), indices.end(), [&](size_t a, size_t b) {
            return samples[a]["timestamp"].get<int64_t>() < samples[b]["timestamp"].get<int64_t>();
        });
        const int64_t t0 = samples[indices[0]]["timestamp"].get<int64_t>();
        for (size_t k = 0; k < indices.size(); ++k)
            samples[indices[k]]["timestamp"] = t0 + offsets[k];
    }
    std::ofstream(sample_path) << samples.dump();
    const frustum3d::NuScenesDataset dataset(dir.string(), Tiny());
    for (size_t i = 0; i < dataset.NumFrames(); ++i) {
        for (const auto& a : dataset.LoadFrame(i, false).annotations) {
            if (i % 3 == 0) {
                EXPECT_TRUE(std::isnan(a.velocity_global.x())) << i;
                EXPECT_TRUE(std::isnan(a.velocity_global.y())) << i;
            } else {
                EXPECT_TRUE(a.velocity_global.allFinite()) << i;
            }
        }
    }
}

TEST(NuScenesGroundTruth, EvalSamplesAndGroundTruthSubmission) {
    const fs::path dir = Fixture("eval");
    const frustum3d::NuScenesDataset dataset(dir.string(), Tiny());
    const auto samples = frustum3d::NuScenesEvalSamples(dataset);
    ASSERT_EQ(samples.size(), 6u);
    NuScenesSubmission submission;
    for (size_t i = 0; i < samples.size(); ++i) {
        const auto& s = samples[i];
        const frustum3d::Frame frame = dataset.LoadFrame(i, false);
        EXPECT_EQ(s.sample_token, frame.token);
        EXPECT_EQ(s.ego_translation, frame.T_global_ego.translation());
        ASSERT_EQ(s.gt.size(), frame.annotations.size());
        frustum3d::NuScenesSampleBoxes boxes{s.sample_token, {}};
        for (size_t k = 0; k < s.gt.size(); ++k) {
            const auto& g = s.gt[k];
            const auto& a = frame.annotations[k];
            EXPECT_EQ(g.translation, a.box_global.center);
            EXPECT_EQ(g.size, Eigen::Vector3d(a.box_global.w, a.box_global.l, a.box_global.h));
            EXPECT_EQ(g.attribute_name, a.attributes.at(0));
            EXPECT_EQ(g.num_pts, a.num_lidar_pts + std::max(a.num_radar_pts, 0));
            EXPECT_EQ(g.detection_score, -1.0);
            NuScenesBox p = g;
            p.detection_score = 0.5 + 0.01 * double(k);
            boxes.boxes.push_back(p);
        }
        submission.results.push_back(std::move(boxes));
    }
    const auto result = frustum3d::EvaluateNuScenesDetection(samples, submission);
    for (const char* name : {"car", "truck", "pedestrian"}) {
        for (const auto& c : result.classes) {
            if (c.name != name) continue;
            EXPECT_NEAR(c.mean_ap, 1.0, 1e-14) << name;
            for (double e : c.tp_errors) EXPECT_NEAR(e, 0.0, 1e-12) << name;
        }
    }
    EXPECT_NEAR(result.mean_ap, 0.3, 1e-12);

    frustum3d::DatasetOptions filtered = Tiny();
    filtered.filter.classes = {"car"};
    const frustum3d::NuScenesDataset cars(dir.string(), filtered);
    EXPECT_THROW(frustum3d::NuScenesEvalSamples(cars), std::invalid_argument);
}

TEST(NuScenesGroundTruth, DanglingPrevIsAnError) {
    const fs::path dir = Fixture("dangling");
    const fs::path path = dir / "v1.0-tiny" / "sample_annotation.json";
    json annotations = ReadJsonFile(path);
    for (auto& a : annotations) {
        if (!a["prev"].get<std::string>().empty()) {
            a["prev"] = "0123456789abcdef0123456789abcdef";
            break;
        }
    }
    std::ofstream(path) << annotations.dump();
    try {
        const frustum3d::NuScenesDataset dataset(dir.string(), Tiny());
        ADD_FAILURE() << "expected a DatasetError";
    } catch (const DatasetError& e) {
        EXPECT_TRUE(Contains(e.what(), "sample_annotation.json")) << e.what();
        EXPECT_TRUE(Contains(e.what(), "prev '0123456789abcdef0123456789abcdef'")) << e.what();
    }
}

TEST(NuScenesGroundTruth, RealNuScenesKeyframe) {
    FRUSTUM3D_REQUIRE_SHARED("data/nuscenes-sample");
    frustum3d::DatasetOptions options;
    options.version = "v1.0-sample";
    const frustum3d::NuScenesDataset dataset(
        (frustum3d::testing::SharedDir() / "data/nuscenes-sample").string(), options);
    const auto samples = frustum3d::NuScenesEvalSamples(dataset);
    ASSERT_EQ(samples.size(), 1u);
    // 68 boxes, all of detection classes; no neighbours, so no velocity.
    EXPECT_EQ(samples[0].gt.size(), 68u);
    EXPECT_TRUE(samples[0].bike_racks.empty());
    int with_attribute = 0;
    for (const auto& g : samples[0].gt) {
        EXPECT_TRUE(std::isnan(g.velocity.x()));
        EXPECT_GE(g.num_pts, 0);
        with_attribute += g.attribute_name.empty() ? 0 : 1;
    }
    EXPECT_EQ(with_attribute, 43);  // the README's attribute counts
}
