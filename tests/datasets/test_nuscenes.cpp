// nuScenes-schema loader: official splits, the embedded fixture, every error path, and the two real
// datasets in ../shared (one nuScenes v1.0-mini keyframe and PandaSet sequence 002 converted);
// the local ground map on the singapore scene's raised parking lot.
//
// Labels beside unit (tests/CMakeLists.txt; gtest patterns, ':' between):
// ctest-label real-data: NuScenesSample.*:NuScenesPandaset.*:GroundMap.Real*

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "frustum3d/core/geometry/box3d.hpp"
#include "frustum3d/core/segmentation/ground_map.hpp"
#include "frustum3d/datasets/dataset.hpp"
#include "frustum3d/datasets/fixture.hpp"
#include "frustum3d/datasets/nuscenes.hpp"
#include "frustum3d/datasets/nuscenes_writer.hpp"
#include "frustum3d/io/errors.hpp"
#include "frustum3d/io/files.hpp"
#include "testing_support.hpp"

namespace fs = std::filesystem;
using frustum3d::Annotation;
using frustum3d::DatasetError;
using frustum3d::DatasetOptions;
using frustum3d::Frame;
using frustum3d::NuScenesDataset;

namespace {

DatasetOptions Version(const std::string& version) {
    DatasetOptions options;
    options.version = version;
    return options;
}

/// Fraction of boxes whose num_lidar_pts equals the count of the frame's cloud inside the box.
///
/// `exact` counts in the global frame, where the annotated boxes are truly yaw-only: the points
/// are moved there (relative to the box centre, to keep float precision). Otherwise the count uses
/// the yaw-only box in the LiDAR frame, which ignores the LiDAR's small tilt (about 1 degree in
/// nuScenes, 2 degrees in the PandaSet conversion) and so differs slightly near box edges.
double PointCountAgreement(const Frame& frame, bool exact, int* agree = nullptr) {
    int same = 0;
    for (const Annotation& a : frame.annotations) {
        int count = 0;
        if (exact) {
            const Eigen::Matrix3Xd relative =
                (frame.T_global_lidar.linear() * frame.points.cast<double>()).colwise() +
                (frame.T_global_lidar.translation() - a.box_global.center);
            frustum3d::Box3D box = a.box_global;
            box.center.setZero();
            count = frustum3d::CountPointsInBox(relative.cast<float>(), box);
        } else {
            count = frustum3d::CountPointsInBox(frame.points, a.box);
        }
        if (count == a.num_lidar_pts) ++same;
    }
    if (agree != nullptr) *agree = same;
    return frame.annotations.empty() ? 1.0 : double(same) / double(frame.annotations.size());
}

/// The message of the DatasetError that `fn` throws (fails the test when it throws nothing).
template <class Fn>
std::string ErrorOf(Fn&& fn) {
    try {
        fn();
    } catch (const DatasetError& e) {
        return e.what();
    }
    ADD_FAILURE() << "expected a DatasetError";
    return "";
}

bool Contains(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

nlohmann::json ReadJson(const fs::path& path) {
    std::ifstream in(path);
    return nlohmann::json::parse(in);
}

void WriteJson(const fs::path& path, const nlohmann::json& json) {
    std::ofstream out(path);
    out << json.dump();
}

uint64_t Fnv1a(const std::vector<std::string>& names) {
    std::string joined;
    for (size_t i = 0; i < names.size(); ++i) joined += (i ? "," : "") + names[i];
    uint64_t h = 0xcbf29ce484222325ull;
    for (const char c : joined) h = (h ^ uint8_t(c)) * 0x100000001b3ull;
    return h;
}

/// A fresh copy of the tiny fixture for tests that damage it.
fs::path FixtureCopy(const std::string& name) {
    const fs::path dir = frustum3d::testing::ScratchDir("nuscenes_" + name);
    frustum3d::WriteTinyNuScenesFixture(dir.string());
    return dir;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Official splits.

TEST(NuScenesSplits, SizesMatchTheDevkit) {
    EXPECT_EQ(frustum3d::NuScenesOfficialSplit("mini_train").size(), 8u);
    EXPECT_EQ(frustum3d::NuScenesOfficialSplit("mini_val").size(), 2u);
    EXPECT_EQ(frustum3d::NuScenesOfficialSplit("mini").size(), 10u);
    EXPECT_EQ(frustum3d::NuScenesOfficialSplit("train").size(), 700u);
    EXPECT_EQ(frustum3d::NuScenesOfficialSplit("val").size(), 150u);
    EXPECT_EQ(frustum3d::NuScenesOfficialSplit("test").size(), 150u);
    EXPECT_TRUE(frustum3d::NuScenesOfficialSplit("nope").empty());
    for (const auto& name : frustum3d::NuScenesSplitNames()) {
        EXPECT_FALSE(frustum3d::NuScenesOfficialSplit(name).empty()) << name;
    }
}

TEST(NuScenesSplits, TrainValTestPartitionTheThousandScenes) {
    const auto train = frustum3d::NuScenesOfficialSplit("train");
    const auto val = frustum3d::NuScenesOfficialSplit("val");
    const auto test = frustum3d::NuScenesOfficialSplit("test");
    std::set<std::string> all(train.begin(), train.end());
    for (const auto& s : val) EXPECT_TRUE(all.insert(s).second) << s << " in train and val";
    for (const auto& s : test) EXPECT_TRUE(all.insert(s).second) << s << " in two splits";
    EXPECT_EQ(all.size(), 1000u);
    EXPECT_EQ(train.front(), "scene-0001");
    EXPECT_EQ(train.back(), "scene-1110");
    // Checksums of the comma-joined lists guard against an edited entry.
    EXPECT_EQ(Fnv1a(train), 0xa3ec214637e644d5ull);
    EXPECT_EQ(Fnv1a(val), 0xa701a733d777fd9bull);
    EXPECT_EQ(Fnv1a(test), 0xf31aeb7da42829dfull);
    EXPECT_EQ(Fnv1a(frustum3d::NuScenesOfficialSplit("mini_train")), 0xe708192b2a70d489ull);
    EXPECT_EQ(Fnv1a(frustum3d::NuScenesOfficialSplit("mini_val")), 0x07126e99eaeb4603ull);
}

// ---------------------------------------------------------------------------------------------
// The embedded fixture.

TEST(NuScenesFixture, LoadsWithFramesCamerasAndBoxes) {
    const fs::path dir = FixtureCopy("fixture_load");
    for (const char* table :
         {"scene", "sample", "sample_data", "ego_pose", "calibrated_sensor", "sensor",
          "sample_annotation", "instance", "category", "attribute", "visibility", "log", "map"}) {
        EXPECT_TRUE(fs::exists(dir / "v1.0-tiny" / (std::string(table) + ".json"))) << table;
    }
    for (const auto& entry : fs::recursive_directory_iterator(dir)) {
        EXPECT_FALSE(Contains(entry.path().filename().string(), ".tmp")) << entry.path();
    }

    NuScenesDataset dataset(dir.string(), Version("v1.0-tiny"));
    EXPECT_EQ(dataset.Name(), "nuscenes");
    EXPECT_EQ(dataset.version(), "v1.0-tiny");
    EXPECT_EQ(dataset.SceneNames(), (std::vector<std::string>{"scene-tiny-01", "scene-tiny-02"}));
    ASSERT_EQ(dataset.NumFrames(), 6u);
    EXPECT_EQ(dataset.Counts().sample_data, 42u);
    EXPECT_EQ(dataset.Counts().category, 32u);

    std::map<std::string, int> classes;
    for (size_t i = 0; i < dataset.NumFrames(); ++i) {
        const Frame frame = dataset.LoadFrame(i);
        EXPECT_EQ(frame.dataset, "nuscenes");
        EXPECT_EQ(frame.scene, i < 3 ? "scene-tiny-01" : "scene-tiny-02");
        EXPECT_EQ(frame.token, dataset.SampleTokens()[i]);
        if (i % 3 != 0) {
            EXPECT_EQ(frame.timestamp, dataset.LoadFrame(i - 1, false).timestamp + 500000);
        }
        ASSERT_EQ(frame.cameras.size(), 6u);
        for (size_t c = 0; c < 6; ++c) {
            EXPECT_EQ(frame.cameras[c].name, frustum3d::kNuScenesCameras[c]);
            EXPECT_EQ(frame.cameras[c].camera.width, 1600);
            EXPECT_EQ(frame.cameras[c].camera.height, 900);
        }
        EXPECT_GT(frame.points.cols(), 5000);
        EXPECT_EQ(frame.intensity.size(), size_t(frame.points.cols()));
        ASSERT_EQ(frame.annotations.size(), 8u);
        int agree = 0;
        // The fixture's LiDAR is level, so the LiDAR-frame boxes are exact.
        EXPECT_EQ(PointCountAgreement(frame, false, &agree), 1.0)
            << agree << " of 8 in frame " << i;
        for (const Annotation& a : frame.annotations) {
            EXPECT_EQ(a.visibility, 4);
            EXPECT_EQ(a.attributes.size(), 1u);
            EXPECT_GT(a.num_lidar_pts, 0) << a.category;
            ++classes[a.detection_class];
            // The LiDAR sits 1.84 m above the ground, so box bottoms are near z = -1.84.
            EXPECT_NEAR(a.box.Bottom(), -1.84, 0.05);
        }
    }
    EXPECT_EQ(classes["car"], 24);
    EXPECT_EQ(classes["truck"], 6);
    EXPECT_EQ(classes["pedestrian"], 18);
}

TEST(NuScenesFixture, IsDeterministicPerSeed) {
    const fs::path a = frustum3d::testing::ScratchDir("nuscenes_seed_a");
    const fs::path b = frustum3d::testing::ScratchDir("nuscenes_seed_b");
    const fs::path c = frustum3d::testing::ScratchDir("nuscenes_seed_c");
    frustum3d::WriteTinyNuScenesFixture(a.string());
    frustum3d::WriteTinyNuScenesFixture(b.string());
    frustum3d::TinyFixtureOptions other;
    other.seed = 2;
    frustum3d::WriteTinyNuScenesFixture(c.string(), other);
    auto read = [](const fs::path& p) {
        std::ifstream in(p, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(in), {});
    };
    for (const char* file : {"v1.0-tiny/sample_annotation.json", "v1.0-tiny/ego_pose.json"}) {
        EXPECT_EQ(read(a / file), read(b / file)) << file;
    }
    EXPECT_NE(read(a / "v1.0-tiny/sample_annotation.json"),
              read(c / "v1.0-tiny/sample_annotation.json"));
}

TEST(NuScenesFixture, OptionsAndRewriting) {
    const fs::path dir = frustum3d::testing::ScratchDir("nuscenes_fixture_options");
    frustum3d::TinyFixtureOptions options;
    options.num_scenes = 0;
    EXPECT_THROW(frustum3d::WriteTinyNuScenesFixture(dir.string(), options), std::invalid_argument);
    options.num_scenes = 3;
    options.samples_per_scene = 2;
    options.version = "v1.0-tiny3";
    frustum3d::WriteTinyNuScenesFixture(dir.string(), options);
    frustum3d::WriteTinyNuScenesFixture(dir.string(), options);  // over the first copy
    NuScenesDataset dataset(dir.string(), Version("v1.0-tiny3"));
    EXPECT_EQ(dataset.SceneNames().size(), 3u);
    EXPECT_EQ(dataset.NumFrames(), 6u);
}

TEST(NuScenesWriter, WritesEveryTableOneRecordPerLineInNuScenesKeyOrder) {
    const fs::path dir = frustum3d::testing::ScratchDir("nuscenes_writer_tables");
    frustum3d::NuScenesTables tables;
    tables.sensor.push_back({"s0", "LIDAR_TOP", "lidar"});
    tables.sensor.push_back({"s1", "CAM_FRONT", "camera"});
    frustum3d::NuScenesCalibratedSensorRecord lidar{"c0", "s0", {0.5, 0.0, 1.5}, {1, 0, 0, 0}, {}};
    frustum3d::NuScenesCalibratedSensorRecord camera = lidar;
    camera.token = "c1";
    camera.sensor_token = "s1";
    camera.camera_intrinsic = Eigen::Matrix3d::Identity() * 2.0;
    tables.calibrated_sensor = {lidar, camera};
    tables.splits = {{"train", {"scene-1"}}, {"val", {}}};
    frustum3d::WriteNuScenesTables(dir.string(), "v1.0-w", tables);

    size_t files = 0;
    for (const auto& entry : fs::directory_iterator(dir / "v1.0-w"))
        files += entry.is_regular_file();
    EXPECT_EQ(files, 14u);  // 13 tables and splits.json
    const fs::path version = dir / "v1.0-w";
    EXPECT_EQ(frustum3d::ReadFile((version / "sensor.json").string()),
              "[\n{\"token\":\"s0\",\"channel\":\"LIDAR_TOP\",\"modality\":\"lidar\"},\n"
              "{\"token\":\"s1\",\"channel\":\"CAM_FRONT\",\"modality\":\"camera\"}\n]\n");
    EXPECT_EQ(frustum3d::ReadFile((version / "calibrated_sensor.json").string()),
              "[\n{\"token\":\"c0\",\"sensor_token\":\"s0\",\"translation\":[0.5,0.0,1.5],"
              "\"rotation\":[1.0,0.0,0.0,0.0],\"camera_intrinsic\":[]},\n"
              "{\"token\":\"c1\",\"sensor_token\":\"s1\",\"translation\":[0.5,0.0,1.5],"
              "\"rotation\":[1.0,0.0,0.0,0.0],"
              "\"camera_intrinsic\":[[2.0,0.0,0.0],[0.0,2.0,0.0],[0.0,0.0,2.0]]}\n]\n");
    EXPECT_EQ(frustum3d::ReadFile((version / "sample.json").string()), "[\n]\n");
    EXPECT_EQ(frustum3d::ReadFile((version / "splits.json").string()),
              "{\"train\":[\"scene-1\"],\"val\":[]}\n");
}

TEST(NuScenesFixture, CamerasSeeTheBoxesInFrontOfThem) {
    const fs::path dir = FixtureCopy("fixture_cameras");
    NuScenesDataset dataset(dir.string(), Version("v1.0-tiny"));
    const Frame frame = dataset.LoadFrame(0, false);
    const auto& front = frame.cameras[0].camera;
    EXPECT_NEAR(front.K(0, 0), 1266.4, 1e-9);
    int in_front_image = 0;
    for (const Annotation& a : frame.annotations) {
        const Eigen::Vector3d p = front.T_cam_lidar * a.box.center;
        if (p.z() < 1.0) continue;
        const Eigen::Vector2d uv = frustum3d::ProjectCameraPoint(front.K, p);
        if (uv.x() >= 0 && uv.x() < 1600 && uv.y() >= 0 && uv.y() < 900) ++in_front_image;
    }
    EXPECT_GE(in_front_image, 3);  // the moving car, the truck and a parked car ahead
}

TEST(NuScenesFixture, SplitsScenesAndLookups) {
    const fs::path dir = FixtureCopy("fixture_splits");
    DatasetOptions options = Version("v1.0-tiny");
    options.split = "tiny_val";
    NuScenesDataset val(dir.string(), options);
    EXPECT_EQ(val.split(), "tiny_val");
    EXPECT_EQ(val.SceneNames(), std::vector<std::string>{"scene-tiny-02"});
    EXPECT_EQ(val.NumFrames(), 3u);
    const auto splits = val.AvailableSplits();
    EXPECT_NE(std::find(splits.begin(), splits.end(), "tiny_train"), splits.end());

    options.split.clear();
    options.scenes = {"scene-tiny-02", "scene-tiny-01", "scene-tiny-02"};
    NuScenesDataset explicit_scenes(dir.string(), options);
    EXPECT_EQ(explicit_scenes.SceneNames(),
              (std::vector<std::string>{"scene-tiny-02", "scene-tiny-01"}));
    EXPECT_EQ(explicit_scenes.NumFrames(), 6u);
    EXPECT_EQ(explicit_scenes.LoadFrame(0, false).scene, "scene-tiny-02");

    // Any sample can be loaded by token, selected or not.
    options.scenes = {"scene-tiny-01"};
    NuScenesDataset first(dir.string(), options);
    const std::string other_token = val.SampleTokens()[1];
    EXPECT_FALSE(first.FrameIndex(other_token).has_value());
    EXPECT_EQ(first.LoadSample(other_token, false).token, other_token);
    EXPECT_EQ(first.FrameIndex(first.SampleTokens()[2]), std::optional<size_t>(2));
    EXPECT_TRUE(Contains(ErrorOf([&] { first.LoadSample("0123456789abcdef0123456789abcdef"); }),
                         "sample.json"));

    // The factory builds the same dataset.
    const auto opened = frustum3d::OpenDataset("nuscenes", dir.string(), Version("v1.0-tiny"));
    EXPECT_EQ(opened->NumFrames(), 6u);
}

TEST(TimePart, RangesFollowTheTimeProtocolsRule) {
    using frustum3d::TimePart;
    using frustum3d::TimePartRange;
    using Range = std::pair<size_t, size_t>;
    EXPECT_EQ(TimePartRange(50, TimePart{}), Range(0, 50));
    EXPECT_EQ(TimePartRange(50, TimePart{"train"}), Range(0, 40));
    EXPECT_EQ(TimePartRange(50, TimePart{"test"}), Range(45, 50));
    EXPECT_EQ(TimePartRange(50, TimePart{"val-train"}), Range(0, 32));
    EXPECT_EQ(TimePartRange(50, TimePart{"val-test"}), Range(37, 40));
    EXPECT_EQ(TimePartRange(3, TimePart{"test"}), Range(3, 3));  // the gap takes the rest
    EXPECT_EQ(TimePartRange(3, TimePart{"test", 0.8, 0}), Range(2, 3));
    EXPECT_EQ(TimePartRange(0, TimePart{"train"}), Range(0, 0));
    EXPECT_EQ(TimePartRange(50, TimePart{"test", 0.8, 5, true}), Range(0, 50));
    EXPECT_EQ(TimePartRange(50, TimePart{"val-test", 0.8, 5, true}), Range(0, 40));
    EXPECT_EQ(TimePartRange(50, TimePart{"train", 0.8, 5, true}), Range(0, 40));
    EXPECT_THROW(TimePartRange(10, TimePart{"later"}), std::invalid_argument);
    EXPECT_THROW(TimePartRange(10, TimePart{"train", 1.0}), std::invalid_argument);
    EXPECT_THROW(TimePartRange(10, TimePart{"train", 0.8, -1}), std::invalid_argument);
}

TEST(NuScenesFixture, TimePartKeepsEachScenesSamplesInTimeOrder) {
    const fs::path dir = FixtureCopy("fixture_time_part");
    DatasetOptions options = Version("v1.0-tiny");
    const NuScenesDataset all(dir.string(), options);
    options.time = {"train", 0.8, 0};
    const NuScenesDataset train(dir.string(), options);
    options.time.part = "test";
    const NuScenesDataset test(dir.string(), options);
    // Two scenes of three samples: two train and one test each, the latest.
    ASSERT_EQ(train.NumFrames(), 4u);
    ASSERT_EQ(test.NumFrames(), 2u);
    for (size_t i = 0; i < test.NumFrames(); ++i) {
        const frustum3d::Frame last = test.LoadFrame(i, false);
        for (size_t j = 0; j < train.NumFrames(); ++j) {
            const frustum3d::Frame earlier = train.LoadFrame(j, false);
            EXPECT_NE(earlier.token, last.token);
            if (earlier.scene == last.scene) {
                EXPECT_LT(earlier.timestamp, last.timestamp);
            }
        }
    }
    EXPECT_EQ(all.NumFrames(), 6u);
    options.time.part = "sometime";
    EXPECT_THROW(NuScenesDataset(dir.string(), options), std::invalid_argument);
    DatasetOptions kitti;
    kitti.time.part = "train";
    EXPECT_THROW(frustum3d::OpenDataset("kitti", dir.string(), kitti), std::invalid_argument);
}

TEST(NuScenesFixture, FilterKeepsOnlyRequestedClasses) {
    const fs::path dir = FixtureCopy("fixture_filter");
    DatasetOptions options = Version("v1.0-tiny");
    options.filter.classes = {"truck"};
    NuScenesDataset dataset(dir.string(), options);
    const Frame frame = dataset.LoadFrame(0, false);
    ASSERT_EQ(frame.annotations.size(), 1u);
    EXPECT_EQ(frame.annotations[0].category, "vehicle.truck");
}

TEST(NuScenesFixture, LoadFrameIsThreadSafe) {
    const fs::path dir = FixtureCopy("fixture_threads");
    NuScenesDataset dataset(dir.string(), Version("v1.0-tiny"));
    std::vector<size_t> counts(4, 0);
    std::vector<std::thread> threads;
    for (size_t t = 0; t < counts.size(); ++t) {
        threads.emplace_back([&, t] {
            for (size_t i = 0; i < dataset.NumFrames(); ++i) {
                counts[t] += size_t(dataset.LoadFrame(i).points.cols());
            }
        });
    }
    for (auto& thread : threads) thread.join();
    for (size_t t = 1; t < counts.size(); ++t) EXPECT_EQ(counts[t], counts[0]);
}

// ---------------------------------------------------------------------------------------------
// Errors: each names the file.

TEST(NuScenesErrors, MissingVersionFolderListsTheVersionsPresent) {
    const fs::path dir = FixtureCopy("err_version");
    const std::string message =
        ErrorOf([&] { NuScenesDataset(dir.string(), Version("v1.0-mini")); });
    EXPECT_TRUE(Contains(message, "v1.0-mini")) << message;
    EXPECT_TRUE(Contains(message, "v1.0-tiny")) << message;
    EXPECT_TRUE(Contains(ErrorOf([&] { NuScenesDataset((dir / "nope").string(), {}); }), "nope"));
}

TEST(NuScenesErrors, MissingTable) {
    const fs::path dir = FixtureCopy("err_missing_table");
    fs::remove(dir / "v1.0-tiny/instance.json");
    const std::string message =
        ErrorOf([&] { NuScenesDataset(dir.string(), Version("v1.0-tiny")); });
    EXPECT_TRUE(Contains(message, "instance.json")) << message;
    EXPECT_TRUE(Contains(message, "missing")) << message;
}

TEST(NuScenesErrors, MalformedJsonNamesTheTable) {
    const fs::path dir = FixtureCopy("err_malformed");
    const fs::path path = dir / "v1.0-tiny/sample_annotation.json";
    fs::resize_file(path, fs::file_size(path) / 2);
    std::string message = ErrorOf([&] { NuScenesDataset(dir.string(), Version("v1.0-tiny")); });
    EXPECT_TRUE(Contains(message, "sample_annotation.json")) << message;
    EXPECT_TRUE(Contains(message, "malformed JSON")) << message;

    // Not an array, trailing garbage, an empty file, a wrong type: all errors, no crash.
    for (const char* text : {"{\"token\": 1}", "[]]", "", "[{\"token\": 5, \"name\": \"x\"}]",
                             "[{\"token\": \"a\"}]"}) {
        std::ofstream(dir / "v1.0-tiny/sample_annotation.json") << "[]";
        std::ofstream(dir / "v1.0-tiny/category.json") << text;
        message = ErrorOf([&] { NuScenesDataset(dir.string(), Version("v1.0-tiny")); });
        EXPECT_TRUE(Contains(message, "category.json")) << text << " -> " << message;
    }
}

TEST(NuScenesErrors, DanglingTokensAreReportedAtLoad) {
    struct Case {
        const char* table;
        const char* field;
    };
    for (const Case& c :
         {Case{"sample_annotation", "sample_token"}, Case{"sample_annotation", "instance_token"},
          Case{"sample_annotation", "visibility_token"},
          Case{"sample_data", "calibrated_sensor_token"}, Case{"sample_data", "ego_pose_token"},
          Case{"instance", "category_token"}, Case{"sample", "scene_token"},
          Case{"calibrated_sensor", "sensor_token"}, Case{"scene", "log_token"}}) {
        const fs::path dir = FixtureCopy("err_dangling");
        const fs::path path = dir / "v1.0-tiny" / (std::string(c.table) + ".json");
        nlohmann::json json = ReadJson(path);
        json[1][c.field] = "0123456789abcdef0123456789abcdef";
        WriteJson(path, json);
        const std::string message =
            ErrorOf([&] { NuScenesDataset(dir.string(), Version("v1.0-tiny")); });
        EXPECT_TRUE(Contains(message, std::string(c.table) + ".json")) << message;
        EXPECT_TRUE(Contains(message, c.field)) << message;
        EXPECT_TRUE(Contains(message, "0123456789abcdef0123456789abcdef")) << message;
    }
}

TEST(NuScenesErrors, BadRecordValues) {
    struct Case {
        const char* table;
        const char* field;
        nlohmann::json value;  ///< null: remove the field
        const char* expected;
    };
    const std::vector<Case> cases = {
        {"calibrated_sensor", "camera_intrinsic",
         nlohmann::json::array({{0, 0, 0}, {0, 0, 0}, {0, 0, 1}}), "pinhole"},
        {"calibrated_sensor", "camera_intrinsic", nlohmann::json::array({{1, 0, 0}}), "3x3"},
        {"ego_pose", "rotation", nlohmann::json::array({0, 0, 0, 0}), "quaternion"},
        {"sample_annotation", "translation", nlohmann::json::array({1, 2}), "translation"},
        {"sample_annotation", "size", "big", "malformed JSON"},
        {"sample", "timestamp", nullptr, "missing field 'timestamp'"},
        {"sample_data", "is_key_frame", nullptr, "missing field 'is_key_frame'"},
    };
    for (const Case& c : cases) {
        const fs::path dir = FixtureCopy("err_values");
        const fs::path path = dir / "v1.0-tiny" / (std::string(c.table) + ".json");
        nlohmann::json json = ReadJson(path);
        if (c.value.is_null()) {
            json[1].erase(c.field);
        } else {
            json[1][c.field] = c.value;
        }
        WriteJson(path, json);
        const std::string message =
            ErrorOf([&] { NuScenesDataset(dir.string(), Version("v1.0-tiny")); });
        EXPECT_TRUE(Contains(message, std::string(c.table) + ".json")) << message;
        EXPECT_TRUE(Contains(message, c.expected)) << message;
    }
}

TEST(NuScenesErrors, SampleWithoutLidarTop) {
    const fs::path dir = FixtureCopy("err_no_lidar");
    const fs::path path = dir / "v1.0-tiny/sample_data.json";
    nlohmann::json json = ReadJson(path);
    json.erase(json.begin());  // the first sample's LIDAR_TOP keyframe
    WriteJson(path, json);
    const std::string message =
        ErrorOf([&] { NuScenesDataset(dir.string(), Version("v1.0-tiny")); });
    EXPECT_TRUE(Contains(message, "sample_data.json")) << message;
    EXPECT_TRUE(Contains(message, "LIDAR_TOP")) << message;
}

TEST(NuScenesErrors, MissingOrTruncatedPointCloudWhenTheFrameLoads) {
    const fs::path dir = FixtureCopy("err_points");
    NuScenesDataset dataset(dir.string(), Version("v1.0-tiny"));
    const Frame frame0 = dataset.LoadFrame(0, false);
    const Frame frame1 = dataset.LoadFrame(1, false);
    fs::remove(frame0.lidar_path);
    fs::resize_file(frame1.lidar_path, fs::file_size(frame1.lidar_path) - 7);
    EXPECT_NO_THROW(dataset.LoadFrame(0, false));
    std::string message = ErrorOf([&] { dataset.LoadFrame(0); });
    EXPECT_TRUE(Contains(message, frame0.lidar_path)) << message;
    message = ErrorOf([&] { dataset.LoadFrame(1); });
    EXPECT_TRUE(Contains(message, frame1.lidar_path)) << message;
    EXPECT_TRUE(Contains(message, "truncated")) << message;
    EXPECT_NO_THROW(dataset.LoadFrame(2));
}

TEST(NuScenesErrors, UnknownSceneOrSplit) {
    const fs::path dir = FixtureCopy("err_selection");
    DatasetOptions options = Version("v1.0-tiny");
    options.scenes = {"scene-tiny-01", "scene-nope"};
    std::string message = ErrorOf([&] { NuScenesDataset(dir.string(), options); });
    EXPECT_TRUE(Contains(message, "scene.json")) << message;
    EXPECT_TRUE(Contains(message, "scene-nope")) << message;

    options.scenes.clear();
    options.split = "nope";
    message = ErrorOf([&] { NuScenesDataset(dir.string(), options); });
    EXPECT_TRUE(Contains(message, "unknown split 'nope'")) << message;
    EXPECT_TRUE(Contains(message, "mini_val")) << message;
    EXPECT_TRUE(Contains(message, "tiny_train")) << message;

    // An official split none of whose scenes is in this version.
    options.split = "val";
    message = ErrorOf([&] { NuScenesDataset(dir.string(), options); });
    EXPECT_TRUE(Contains(message, "v1.0-tiny")) << message;

    // A splits.json entry naming a scene that does not exist.
    std::ofstream(dir / "v1.0-tiny/splits.json") << R"({"bad": ["scene-tiny-01", "scene-x"]})";
    options.split = "bad";
    message = ErrorOf([&] { NuScenesDataset(dir.string(), options); });
    EXPECT_TRUE(Contains(message, "splits.json")) << message;
    EXPECT_TRUE(Contains(message, "scene-x")) << message;
}

// ---------------------------------------------------------------------------------------------
// Real data: one nuScenes v1.0-mini keyframe (scene-0061).

TEST(NuScenesSample, OneKeyframeWithSixCamerasAnd68Boxes) {
    FRUSTUM3D_REQUIRE_SHARED("data/nuscenes-sample");
    const fs::path root = frustum3d::testing::SharedDir() / "data/nuscenes-sample";
    NuScenesDataset dataset(root.string(), Version("v1.0-sample"));
    ASSERT_EQ(dataset.NumFrames(), 1u);
    EXPECT_EQ(dataset.SceneNames(), std::vector<std::string>{"scene-0061"});
    EXPECT_EQ(dataset.SampleTokens()[0], "ca9a282c9e77460f8360f564131a8af5");
    EXPECT_EQ(dataset.Counts().sample_annotation, 68u);
    EXPECT_EQ(dataset.Counts().sample_data, 7u);

    const Frame frame = dataset.LoadFrame(0);
    EXPECT_EQ(frame.scene, "scene-0061");
    EXPECT_EQ(frame.timestamp, 1532402927647951);
    EXPECT_EQ(frame.points.cols(), 34688);
    ASSERT_EQ(frame.cameras.size(), 6u);
    for (const auto& camera : frame.cameras) {
        EXPECT_EQ(camera.camera.width, 1600);
        EXPECT_EQ(camera.camera.height, 900);
        EXPECT_TRUE(fs::exists(camera.image_path)) << camera.image_path;
    }
    ASSERT_EQ(frame.annotations.size(), 68u);

    std::map<std::string, int> categories;
    for (const Annotation& a : frame.annotations) {
        ++categories[a.category];
        EXPECT_EQ(a.visibility, 0);  // visibility_token is '' in this folder
    }
    EXPECT_EQ(categories["human.pedestrian.adult"], 30);
    EXPECT_EQ(categories["movable_object.barrier"], 22);
    EXPECT_EQ(categories["vehicle.car"], 8);

    // README: num_lidar_pts recomputed from the real cloud agrees for every box.
    int agree = 0;
    EXPECT_GE(PointCountAgreement(frame, true, &agree), 0.95) << agree << " of 68";
    EXPECT_EQ(agree, 68);
    // The yaw-only boxes in the (1 degree tilted) LiDAR frame: 60 of 68 agree exactly, and the
    // others are off by a few edge points.
    EXPECT_GE(PointCountAgreement(frame, false, &agree), 0.85) << agree << " of 68";
    for (const Annotation& a : frame.annotations) {
        const int count = frustum3d::CountPointsInBox(frame.points, a.box);
        EXPECT_LE(std::abs(count - a.num_lidar_pts), std::max(2, a.num_lidar_pts / 8)) << a.token;
    }

    // The truck of the published record 83d881a6b3d94ef3a3bc3b585cc514f8.
    const auto truck = std::find_if(
        frame.annotations.begin(), frame.annotations.end(),
        [](const Annotation& a) { return a.token == "83d881a6b3d94ef3a3bc3b585cc514f8"; });
    ASSERT_NE(truck, frame.annotations.end());
    EXPECT_EQ(truck->category, "vehicle.truck");
    EXPECT_EQ(truck->detection_class, "truck");
    EXPECT_NEAR(truck->box_global.center.x(), 409.989, 1e-6);
    EXPECT_NEAR(truck->box_global.center.y(), 1164.099, 1e-6);
    EXPECT_NEAR(truck->box_global.center.z(), 1.623, 1e-6);
    const Eigen::Vector3d back_to_global = frame.T_global_lidar * truck->box.center;
    EXPECT_LT((back_to_global - truck->box_global.center).norm(), 1e-9);
}

TEST(NuScenesSample, CameraFrontLooksAlongLidarPlusY) {
    FRUSTUM3D_REQUIRE_SHARED("data/nuscenes-sample");
    const fs::path root = frustum3d::testing::SharedDir() / "data/nuscenes-sample";
    NuScenesDataset dataset(root.string(), Version("v1.0-sample"));
    const Frame frame = dataset.LoadFrame(0, false);
    ASSERT_EQ(frame.cameras[0].name, "CAM_FRONT");
    const auto& camera = frame.cameras[0].camera;
    // nuScenes LIDAR_TOP: x right, y forward, z up. A point 10 m ahead is ~10 m deep in CAM_FRONT
    // and lands near the image centre.
    const Eigen::Vector3d p = camera.T_cam_lidar * Eigen::Vector3d(0.0, 10.0, 0.0);
    EXPECT_GT(p.z(), 9.0);
    EXPECT_LT(p.z(), 11.5);
    const Eigen::Vector2d uv = frustum3d::ProjectCameraPoint(camera.K, p);
    EXPECT_TRUE(camera.ImageBox().Contains(uv.x(), uv.y())) << uv.transpose();
    // The same point is behind CAM_BACK.
    ASSERT_EQ(frame.cameras[3].name, "CAM_BACK");
    EXPECT_LT((frame.cameras[3].camera.T_cam_lidar * Eigen::Vector3d(0.0, 10.0, 0.0)).z(), 0.0);
    // Lidar points that CAM_FRONT sees mostly have y > 0.
    const Frame with_points = dataset.LoadFrame(0);
    int visible = 0, ahead = 0;
    for (Eigen::Index i = 0; i < with_points.points.cols(); ++i) {
        const Eigen::Vector3d q = with_points.points.col(i).cast<double>();
        const Eigen::Vector3d c = camera.T_cam_lidar * q;
        if (c.z() < 1.0) continue;
        const Eigen::Vector2d px = frustum3d::ProjectCameraPoint(camera.K, c);
        if (!camera.ImageBox().Contains(px.x(), px.y())) continue;
        ++visible;
        ahead += q.y() > 0.0;
    }
    EXPECT_GT(visible, 1000);
    EXPECT_EQ(ahead, visible);
}

// ---------------------------------------------------------------------------------------------
// Real data: PandaSet sequence 002 in the nuScenes schema.

TEST(NuScenesPandaset, CountsMatchTheReadme) {
    FRUSTUM3D_REQUIRE_SHARED("data/nuscenes-pandaset");
    const fs::path root = frustum3d::testing::SharedDir() / "data/nuscenes-pandaset";
    NuScenesDataset dataset(root.string(), Version("v1.0-pandaset"));
    const auto& counts = dataset.Counts();
    EXPECT_EQ(counts.sample, 50u);
    EXPECT_EQ(counts.sample_data, 350u);
    EXPECT_EQ(counts.keyframe_sample_data, 350u);
    EXPECT_EQ(counts.ego_pose, 350u);
    EXPECT_EQ(counts.sample_annotation, 4667u);
    EXPECT_EQ(counts.instance, 94u);
    EXPECT_EQ(counts.category, 32u);
    ASSERT_EQ(dataset.NumFrames(), 50u);

    std::map<std::string, int> boxes, attributes;
    std::map<std::string, std::set<std::string>> instances;
    std::map<int, int> visibility;
    int64_t previous = 0;
    for (size_t i = 0; i < dataset.NumFrames(); ++i) {
        const Frame frame = dataset.LoadFrame(i, false);
        EXPECT_GT(frame.timestamp, previous);
        previous = frame.timestamp;
        EXPECT_EQ(frame.cameras.size(), 6u);
        for (const Annotation& a : frame.annotations) {
            ++boxes[a.category];
            instances[a.category].insert(a.instance_token);
            ++visibility[a.visibility];
            for (const auto& attribute : a.attributes) ++attributes[attribute];
        }
    }
    const std::map<std::string, std::pair<int, size_t>> expected = {
        {"vehicle.car", {3645, 73}},        {"human.pedestrian.adult", {372, 8}},
        {"vehicle.construction", {200, 4}}, {"movable_object.trafficcone", {200, 4}},
        {"vehicle.truck", {150, 3}},        {"vehicle.motorcycle", {50, 1}},
        {"vehicle.trailer", {50, 1}}};
    EXPECT_EQ(boxes.size(), expected.size());
    for (const auto& [category, count] : expected) {
        EXPECT_EQ(boxes[category], count.first) << category;
        EXPECT_EQ(instances[category].size(), count.second) << category;
    }
    EXPECT_EQ(attributes["vehicle.parked"], 2650);
    EXPECT_EQ(attributes["vehicle.moving"], 1195);
    EXPECT_EQ(attributes["vehicle.stopped"], 200);
    EXPECT_EQ(attributes["pedestrian.moving"], 325);
    EXPECT_EQ(attributes["pedestrian.standing"], 47);
    EXPECT_EQ(attributes["cycle.with_rider"], 50);
    EXPECT_EQ(visibility[1], 2747);
    EXPECT_EQ(visibility[2], 513);
    EXPECT_EQ(visibility[3], 426);
    EXPECT_EQ(visibility[4], 981);
}

TEST(NuScenesPandaset, SplitsAndPointCounts) {
    FRUSTUM3D_REQUIRE_SHARED("data/nuscenes-pandaset");
    const fs::path root = frustum3d::testing::SharedDir() / "data/nuscenes-pandaset";
    DatasetOptions options = Version("v1.0-pandaset");
    options.split = "dev";
    NuScenesDataset dev(root.string(), options);
    EXPECT_EQ(dev.NumFrames(), 50u);
    EXPECT_EQ(dev.SceneNames(), std::vector<std::string>{"pandaset-002-a"});

    options.split = "nope";
    const std::string message = ErrorOf([&] { NuScenesDataset(root.string(), options); });
    EXPECT_TRUE(Contains(message, "nope")) << message;
    EXPECT_TRUE(Contains(message, "dev")) << message;

    // num_lidar_pts is an exact oriented-box count of the Pandar64 points.
    for (const size_t index : {size_t(0), size_t(49)}) {
        const Frame frame = dev.LoadFrame(index);
        EXPECT_GT(frame.points.cols(), 90000);
        EXPECT_EQ(frame.cameras[0].camera.width, 960);
        int agree = 0;
        EXPECT_GE(PointCountAgreement(frame, true, &agree), 0.95)
            << agree << " of " << frame.annotations.size() << " in frame " << index;
        int agree_lidar = 0;
        PointCountAgreement(frame, false, &agree_lidar);
        std::printf(
            "pandaset frame %zu: num_lidar_pts agrees for %d (global frame) and %d (tilted "
            "LiDAR frame) of %zu boxes\n",
            index, agree, agree_lidar, frame.annotations.size());
    }
}

// The local ground map (core/segmentation) on a real nuScenes scene.
namespace frustum3d {
namespace {

// scene-0916's later keyframes: the cars stand on a lot about 0.85 m above the road under the
// ego. The map finds their ground; the frame plane does not.
TEST(GroundMap, RealNuScenesParkingLotAboveTheRoad) {
    FRUSTUM3D_REQUIRE_SHARED("data/nuscenes-singapore/v1.0-singapore/sample.json");
    DatasetOptions options;
    options.version = "v1.0-singapore";
    options.filter.classes = {"car"};
    options.filter.min_lidar_points = 1;
    const auto dataset = OpenDataset(
        "nuscenes", (testing::SharedDir() / "data/nuscenes-singapore").string(), options);
    ASSERT_GE(dataset->NumFrames(), 40u);
    GroundConfig config;  // the local ground
    config.method = GroundConfig::Method::kLocal;
    std::vector<double> map_error, plane_error;
    GroundMap map;
    for (size_t f = dataset->NumFrames() - 4; f < dataset->NumFrames(); ++f) {
        const Frame frame = dataset->LoadFrame(f);
        map.Fit(frame.points, FitGroundPlane(frame.points, config), config);
        for (const Annotation& a : frame.annotations) {
            const Box3D& box = a.box;
            const double bottom = box.center.z() - box.h / 2.0;
            map_error.push_back(std::abs(bottom - map.HeightAt(box.center.x(), box.center.y())));
            plane_error.push_back(
                std::abs(bottom - map.frame_plane().HeightAt(box.center.x(), box.center.y())));
        }
    }
    ASSERT_GE(map_error.size(), 100u);
    auto median = [](std::vector<double> v) {
        std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
        return v[v.size() / 2];
    };
    EXPECT_GT(median(plane_error), 0.6);
    EXPECT_LT(median(map_error), 0.3);
}

}  // namespace
}  // namespace frustum3d
