// Bad input, end to end: each case damages a copy of a small valid input (the embedded nuScenes
// fixture, two KITTI frames of ../shared, files made from them), runs the frustum3d binary of this
// build tree on it and checks the exit status, that the message names the file and the field, and
// that the output given with --out is not left behind. Records skipped by design (invalid
// detections of a detection file) must be counted and named in one line per file.
//
// Labels beside unit (tests/CMakeLists.txt; gtest patterns, ':' between):
// ctest-label real-data: KittiReal.*

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "testing_support.hpp"

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

using frustum3d::testing::CliRun;
using frustum3d::testing::ReadText;
using frustum3d::testing::RunCli;
using frustum3d::testing::WriteText;

Json ReadJson(const fs::path& path) {
    std::ifstream in(path);
    return Json::parse(in);
}

void WriteJson(const fs::path& path, const Json& json) { WriteText(path, json.dump(1)); }

/// The command failed with exit status 1, its message names `file` and every one of `words`, and
/// `out` does not exist.
void ExpectRefused(const CliRun& run, const fs::path& file, const std::vector<std::string>& words,
                   const fs::path& out) {
    EXPECT_EQ(run.exit_code, 1) << run.output;
    EXPECT_NE(run.output.find(file.string()), std::string::npos)
        << "the message does not name " << file << ":\n"
        << run.output;
    for (const std::string& word : words) {
        EXPECT_NE(run.output.find(word), std::string::npos)
            << "the message does not name '" << word << "':\n"
            << run.output;
    }
    EXPECT_FALSE(fs::exists(out)) << out << " was left behind";
}

void CopyTree(const fs::path& from, const fs::path& to) {
    fs::create_directories(to);
    fs::copy(from, to, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
    for (const auto& entry : fs::recursive_directory_iterator(to)) {
        fs::permissions(entry.path(), fs::perms::owner_write, fs::perm_options::add);
    }
}

// ------------------------------------------------------------------------------- nuScenes

/// The embedded fixture (v1.0-tiny: 2 scenes of 3 samples) under `dir`/data.
fs::path MakeFixture(const fs::path& dir) {
    const fs::path data = dir / "data";
    const CliRun run = RunCli("fixture --out " + data.string());
    EXPECT_EQ(run.exit_code, 0) << run.output;
    return data;
}

std::string NuScenesArgs(const fs::path& data) {
    return "--dataset nuscenes --dataroot " + data.string() + " --version v1.0-tiny ";
}

/// One damaged table: `edit` changes the table's JSON array; the message must name the table's
/// file and `words`.
struct TableCase {
    const char* name;
    const char* table;
    std::function<void(Json&)> edit;
    std::vector<std::string> words;
};

/// The index of the first record of `table` for which `pred` holds.
size_t Find(const Json& table, const std::function<bool(const Json&)>& pred) {
    for (size_t i = 0; i < table.size(); ++i) {
        if (pred(table[i])) return i;
    }
    ADD_FAILURE() << "no such record";
    return 0;
}

Json& Camera(Json& calibrated) {
    return calibrated[Find(calibrated,
                           [](const Json& r) { return !r["camera_intrinsic"].empty(); })];
}

Json& ByToken(Json& table, const std::string& token) {
    return table[Find(table, [&](const Json& r) { return r["token"] == token; })];
}

std::vector<TableCase> AnnotationCases() {
    return {
        {"size zero", "sample_annotation", [](Json& t) { t[0]["size"][1] = 0.0; }, {"size"}},
        {"size negative",
         "sample_annotation",
         [](Json& t) { t[0]["size"][2] = -1.6; },
         {"size", "positive"}},
        {"rotation of norm 2",
         "sample_annotation",
         [](Json& t) {
             t[0]["rotation"] = {2.0, 0.0, 0.0, 0.0};
         },
         {"rotation", "norm"}},
        {"rotation zero",
         "sample_annotation",
         [](Json& t) {
             t[0]["rotation"] = {0.0, 0.0, 0.0, 0.0};
         },
         {"rotation", "norm 0"}},
        {"rotation of 3 numbers",
         "sample_annotation",
         [](Json& t) {
             t[0]["rotation"] = {1.0, 0.0, 0.0};
         },
         {"rotation", "4 numbers"}},
        {"translation of 2 numbers",
         "sample_annotation",
         [](Json& t) {
             t[0]["translation"] = {1.0, 2.0};
         },
         {"translation", "3 numbers"}},
        {"translation a string",
         "sample_annotation",
         [](Json& t) { t[0]["translation"] = "0 0 0"; },
         {"field 'translation'"}},
        {"num_lidar_pts negative",
         "sample_annotation",
         [](Json& t) { t[0]["num_lidar_pts"] = -5; },
         {"num_lidar_pts"}},
        {"size missing",
         "sample_annotation",
         [](Json& t) { t[0].erase("size"); },
         {"missing field 'size'"}},
        {"instance_token dangling",
         "sample_annotation",
         [](Json& t) { t[0]["instance_token"] = std::string(32, 'f'); },
         {"instance_token"}},
        {"next dangling",
         "sample_annotation",
         [](Json& t) { t[0]["next"] = std::string(32, 'e'); },
         {"next", "is not in"}},
        {"next of another instance",
         "sample_annotation",
         [](Json& t) {
             const size_t other = Find(
                 t, [&](const Json& r) { return r["instance_token"] != t[0]["instance_token"]; });
             t[0]["next"] = t[other]["token"];
         },
         {"next", "instance_token"}},
        {"next earlier in time",
         "sample_annotation",
         [](Json& t) {  // the instance's last box points back to its first
             Json* last = &t[0];
             while (!(*last)["next"].get<std::string>().empty()) {
                 last = &ByToken(t, (*last)["next"]);
             }
             (*last)["next"] = t[0]["token"];
             t[0]["prev"] = (*last)["token"];
         },
         {"next", "timestamp"}},
    };
}

std::vector<TableCase> PoseAndCameraCases() {
    return {
        {"ego rotation of norm 0.5",
         "ego_pose",
         [](Json& t) {
             t[0]["rotation"] = {0.5, 0.0, 0.0, 0.0};
         },
         {"rotation", "norm 0.5"}},
        {"ego translation of 4 numbers",
         "ego_pose",
         [](Json& t) {
             t[0]["translation"] = {1.0, 2.0, 3.0, 4.0};
         },
         {"translation"}},
        {"sensor rotation not unit",
         "calibrated_sensor",
         [](Json& t) {
             t[0]["rotation"] = {1.0, 1.0, 0.0, 0.0};
         },
         {"rotation", "norm 1.41421"}},
        {"fx zero",
         "calibrated_sensor",
         [](Json& t) { Camera(t)["camera_intrinsic"][0][0] = 0.0; },
         {"camera_intrinsic", "fx, fy > 0"}},
        {"fy negative",
         "calibrated_sensor",
         [](Json& t) { Camera(t)["camera_intrinsic"][1][1] = -800.0; },
         {"camera_intrinsic"}},
        {"skew",
         "calibrated_sensor",
         [](Json& t) { Camera(t)["camera_intrinsic"][0][1] = 5.0; },
         {"camera_intrinsic", "pinhole"}},
        {"bottom row",
         "calibrated_sensor",
         [](Json& t) {
             Camera(t)["camera_intrinsic"][2] = {0.0, 0.0, 2.0};
         },
         {"camera_intrinsic", "pinhole"}},
        {"two rows",
         "calibrated_sensor",
         [](Json& t) { Camera(t)["camera_intrinsic"].erase(2); },
         {"camera_intrinsic", "3x3"}},
        {"camera width zero",
         "sample_data",
         [](Json& t) {
             t[Find(t, [](const Json& r) { return r["width"].get<int>() > 0; })]["width"] = 0;
         },
         {"width"}},
        {"calibrated_sensor_token dangling",
         "sample_data",
         [](Json& t) { t[0]["calibrated_sensor_token"] = std::string(32, 'a'); },
         {"calibrated_sensor_token"}},
    };
}

std::vector<TableCase> SampleCases() {
    // The fixture's samples: scene 1 is samples 0 -> 1 -> 2 by next.
    return {
        {"timestamp after next",
         "sample",
         [](Json& t) {
             t[0]["timestamp"] = ByToken(t, t[0]["next"])["timestamp"].get<int64_t>() + 1;
         },
         {"next", "timestamps do not increase"}},
        {"timestamp a string",
         "sample",
         [](Json& t) { t[0]["timestamp"] = "noon"; },
         {"field 'timestamp'"}},
        {"next dangling",
         "sample",
         [](Json& t) { t[0]["next"] = std::string(32, 'b'); },
         {"next", "is not in sample.json"}},
        {"next in another scene",
         "sample",
         [](Json& t) {
             const size_t other =
                 Find(t, [&](const Json& r) { return r["scene_token"] != t[0]["scene_token"]; });
             t[0]["next"] = t[other]["token"];
         },
         {"next", "scene_token"}},
        {"next skipping a sample",
         "sample",
         [](Json& t) { t[0]["next"] = ByToken(t, t[0]["next"])["next"]; },
         {"prev"}},
        {"scene_token dangling",
         "sample",
         [](Json& t) { t[0]["scene_token"] = std::string(32, 'c'); },
         {"scene_token"}},
    };
}

void RunTableCases(const std::string& suite, const std::vector<TableCase>& cases) {
    const fs::path base = MakeFixture(frustum3d::testing::ScratchDir("bad_input_" + suite));
    for (const TableCase& c : cases) {
        SCOPED_TRACE(c.name);
        const fs::path dir = frustum3d::testing::ScratchDir("bad_input_" + suite + "_case");
        const fs::path data = dir / "data";
        CopyTree(base / "v1.0-tiny", data / "v1.0-tiny");
        fs::create_directory_symlink(base / "samples", data / "samples");
        const fs::path table = data / "v1.0-tiny" / (std::string(c.table) + ".json");
        Json json = ReadJson(table);
        c.edit(json);
        WriteJson(table, json);
        const fs::path out = dir / "info.json";
        ExpectRefused(RunCli("info " + NuScenesArgs(data) + "--json " + out.string()), table,
                      c.words, out);
    }
}

TEST(BadInput, NuScenesAnnotationFields) { RunTableCases("annotations", AnnotationCases()); }

TEST(BadInput, NuScenesPoseAndCameraFields) { RunTableCases("poses", PoseAndCameraCases()); }

TEST(BadInput, NuScenesSampleChains) { RunTableCases("samples", SampleCases()); }

TEST(BadInput, NuScenesMalformedTable) {
    const fs::path dir = frustum3d::testing::ScratchDir("bad_input_malformed_table");
    const fs::path data = MakeFixture(dir);
    const fs::path table = data / "v1.0-tiny" / "sample_annotation.json";
    const std::string text = ReadText(table);
    WriteText(table, text.substr(0, text.size() / 2));  // truncated mid-record
    const fs::path out = dir / "info.json";
    ExpectRefused(RunCli("info " + NuScenesArgs(data) + "--json " + out.string()), table,
                  {"malformed JSON", "sample_annotation"}, out);
}

TEST(BadInput, NuScenesPointFiles) {
    const fs::path dir = frustum3d::testing::ScratchDir("bad_input_pcd");
    const fs::path data = MakeFixture(dir);
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(data / "samples" / "LIDAR_TOP")) {
        files.push_back(entry.path());
    }
    ASSERT_GE(files.size(), 3u);
    std::sort(files.begin(), files.end());
    const fs::path out = dir / "model.json";
    const std::string train =
        "train " + NuScenesArgs(data) + "--learner mean --out " + out.string();
    // Truncated: not a whole number of 20-byte points.
    fs::resize_file(files[0], fs::file_size(files[0]) - 7);
    ExpectRefused(RunCli(train), files[0], {"20-byte points"}, out);
    fs::remove(files[0]);
    ExpectRefused(RunCli(train), files[0], {"point file is missing"}, out);
    fs::remove_all(data);
    MakeFixture(dir);  // the files again
    // A NaN coordinate in the second point.
    std::string bytes = ReadText(files[1]);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(bytes.data() + 5 * sizeof(float), &nan, sizeof nan);
    WriteText(files[1], bytes);
    ExpectRefused(RunCli(train), files[1], {"point 1 of", "non-finite coordinate"}, out);
}

/// A valid submission of the fixture: every sample with one car box.
Json ValidSubmission(const fs::path& data) {
    Json results = Json::object();
    for (const Json& sample : ReadJson(data / "v1.0-tiny" / "sample.json")) {
        const std::string token = sample["token"];
        results[token] = Json::array({Json{{"sample_token", token},
                                           {"translation", {610.0, 1596.0, 0.8}},
                                           {"size", {1.9, 4.6, 1.6}},
                                           {"rotation", {1.0, 0.0, 0.0, 0.0}},
                                           {"velocity", {0.0, 0.0}},
                                           {"detection_name", "car"},
                                           {"detection_score", 0.5},
                                           {"attribute_name", "vehicle.parked"}}});
    }
    return Json{{"meta", {{"use_camera", true}, {"use_lidar", true}}}, {"results", results}};
}

struct SubmissionCase {
    const char* name;
    std::function<void(Json& box, Json& results)> edit;
    std::vector<std::string> words;
};

TEST(BadInput, NuScenesSubmissions) {
    const fs::path dir = frustum3d::testing::ScratchDir("bad_input_submission");
    const fs::path data = MakeFixture(dir);
    const fs::path file = dir / "submission.json";
    const fs::path out = dir / "summary.json";
    const std::string evaluate =
        "evaluate " + NuScenesArgs(data) + "--results " + file.string() + " --out " + out.string();
    WriteJson(file, ValidSubmission(data));
    const CliRun valid = RunCli(evaluate);
    ASSERT_EQ(valid.exit_code, 0) << valid.output;
    fs::remove(out);
    const std::vector<SubmissionCase> cases = {
        {"score above 1",
         [](Json& b, Json&) { b["detection_score"] = 1.5; },
         {"detection_score", "not in [0, 1]"}},
        {"score negative",
         [](Json& b, Json&) { b["detection_score"] = -0.1; },
         {"detection_score"}},
        {"rotation of norm 2",
         [](Json& b, Json&) {
             b["rotation"] = {0.0, 0.0, 0.0, 2.0};
         },
         {"rotation", "norm"}},
        {"size zero", [](Json& b, Json&) { b["size"][0] = 0.0; }, {"size must be positive"}},
        {"velocity of 3 numbers",
         [](Json& b, Json&) {
             b["velocity"] = {0.0, 0.0, 0.0};
         },
         {"velocity"}},
        {"unknown class",
         [](Json& b, Json&) { b["detection_name"] = "tram"; },
         {"detection_name 'tram'"}},
        {"attribute of another class",
         [](Json& b, Json&) { b["attribute_name"] = "pedestrian.moving"; },
         {"attribute_name"}},
        {"sample_token differs",
         [](Json& b, Json&) { b["sample_token"] = "elsewhere"; },
         {"sample_token 'elsewhere'"}},
        {"a sample missing",
         [](Json&, Json& r) { r.erase(r.begin()); },
         {"missing from \"results\""}},
        {"translation missing",
         [](Json& b, Json&) { b.erase("translation"); },
         {"missing field 'translation'"}},
    };
    for (const SubmissionCase& c : cases) {
        SCOPED_TRACE(c.name);
        Json json = ValidSubmission(data);
        Json& results = json["results"];
        c.edit(results.begin().value()[0], results);
        WriteJson(file, json);
        ExpectRefused(RunCli(evaluate), file, c.words, out);
    }
    // Python's json writes NaN, which JSON does not have.
    std::string text = ValidSubmission(data).dump();
    text.replace(text.find("610.0"), 5, "NaN");
    WriteText(file, text);
    ExpectRefused(RunCli(evaluate), file, {"NaN"}, out);
}

TEST(BadInput, ModelFile) {
    const fs::path dir = frustum3d::testing::ScratchDir("bad_input_model");
    const fs::path data = MakeFixture(dir);
    const fs::path model = dir / "model.json";
    WriteText(model, "{\"format_version\": 5, \"config\": ");
    const fs::path out = dir / "submission.json";
    ExpectRefused(RunCli("detect " + NuScenesArgs(data) + "--model " + model.string() + " --out " +
                         out.string()),
                  model, {}, out);
}

// ----------------------------------------------------------------------- detection files

/// A COCO results file of the fixture's camera keyframes: one car box per image.
Json CocoOfFixture(const fs::path& data) {
    Json entries = Json::array();
    for (const Json& record : ReadJson(data / "v1.0-tiny" / "sample_data.json")) {
        if (!record["is_key_frame"].get<bool>() || record["width"].get<int>() == 0) continue;
        entries.push_back({{"sample_data_token", record["token"]},
                           {"category_name", "car"},
                           {"bbox", {700.0, 400.0, 200.0, 120.0}},
                           {"score", 0.8}});
    }
    return entries;
}

/// The fixture and a mean-learner model trained on it.
struct Trained {
    fs::path dir, data, model;
};

Trained TrainOnFixture(const std::string& name) {
    Trained t;
    t.dir = frustum3d::testing::ScratchDir(name);
    t.data = MakeFixture(t.dir);
    t.model = t.dir / "model.json";
    const CliRun run =
        RunCli("train " + NuScenesArgs(t.data) + "--learner mean --out " + t.model.string());
    EXPECT_EQ(run.exit_code, 0) << run.output;
    return t;
}

TEST(BadInput, CocoDetectionFiles) {
    const Trained t = TrainOnFixture("bad_input_coco");
    const fs::path file = t.dir / "detections.json";
    const fs::path out = t.dir / "submission.json";
    const std::string detect = "detect " + NuScenesArgs(t.data) + "--model " + t.model.string() +
                               " --proposals file --detections " + file.string() + " --out " +
                               out.string();
    WriteJson(file, CocoOfFixture(t.data));
    const CliRun valid = RunCli(detect);
    ASSERT_EQ(valid.exit_code, 0) << valid.output;
    EXPECT_EQ(valid.output.find("dropped"), std::string::npos) << valid.output;
    fs::remove(out);
    const std::vector<std::pair<std::function<void(Json&)>, std::vector<std::string>>> cases = {
        {[](Json& e) { e["score"] = 2.0; }, {"entry 0", "score 2.0 is not in [0, 1]"}},
        {[](Json& e) { e["bbox"][2] = -5.0; }, {"entry 0", "bbox width or height is negative"}},
        {[](Json& e) {
             e["bbox"] = {1.0, 2.0, 3.0};
         },
         {"entry 0", "bbox"}},
        {[](Json& e) {
             e.erase("category_name");
             e["category_id"] = 12;
         },
         {"entry 0", "category_id 12"}},
        {[](Json& e) { e["sample_data_token"] = "not-a-camera"; }, {"not-a-camera"}},
    };
    for (const auto& [edit, words] : cases) {
        SCOPED_TRACE(words.back());
        Json json = CocoOfFixture(t.data);
        edit(json[0]);
        WriteJson(file, json);
        ExpectRefused(RunCli(detect), file, words, out);
    }
}

TEST(BadInput, CocoDetectionsSkippedByDesignAreCountedAndNamed) {
    const Trained t = TrainOnFixture("bad_input_coco_dropped");
    const fs::path file = t.dir / "detections.json";
    const fs::path out = t.dir / "submission.json";
    Json json = CocoOfFixture(t.data);
    json[0]["bbox"][2] = 0.0;
    json[1]["bbox"][3] = 0.0;
    json[2]["bbox"] = {5000.0, 5000.0, 10.0, 10.0};  // outside a 1600 x 900 image
    WriteJson(file, json);
    const CliRun run =
        RunCli("detect " + NuScenesArgs(t.data) + "--model " + t.model.string() +
               " --proposals file --detections " + file.string() + " --out " + out.string());
    ASSERT_EQ(run.exit_code, 0) << run.output;
    EXPECT_NE(run.output.find("dropped 3 detections of " + file.string() +
                              ": 1 bbox height 0, 1 bbox width 0, 1 entirely outside the image"),
              std::string::npos)
        << run.output;
    EXPECT_TRUE(fs::exists(out));
}

TEST(BadInput, ClassMap) {
    const Trained t = TrainOnFixture("bad_input_class_map");
    const fs::path file = t.dir / "detections.json";
    WriteJson(file, CocoOfFixture(t.data));
    const fs::path out = t.dir / "submission.json";
    const std::string detect = "detect " + NuScenesArgs(t.data) + "--model " + t.model.string() +
                               " --proposals file --detections " + file.string() + " --out " +
                               out.string() + " --class-map ";
    for (const auto& [spec, words] : std::vector<std::pair<std::string, std::vector<std::string>>>{
             {"car=plane", {"class map entry 'car=plane'", "'plane' is not a detection class"}},
             {"car", {"class map entry 'car'", "is not name=class"}},
             {"=car", {"class map entry '=car'", "empty name"}},
             {"van=car,van=truck", {"class map entry 'van=truck'", "'van' is mapped twice"}},
         }) {
        SCOPED_TRACE(spec);
        const CliRun run = RunCli(detect + "'" + spec + "'");
        EXPECT_EQ(run.exit_code, 1) << run.output;
        for (const std::string& word : words) {
            EXPECT_NE(run.output.find(word), std::string::npos) << run.output;
        }
        EXPECT_FALSE(fs::exists(out));
    }
}

// --------------------------------------------------------------------------------- KITTI

/// Two frames of ../shared/data/kitti (000001: 1 car, 000004: 2 cars) under `dir`/kitti.
fs::path CopyKitti(const fs::path& dir) {
    const fs::path from = frustum3d::testing::SharedDir() / "data/kitti/training";
    const fs::path root = dir / "kitti";
    for (const char* folder : {"velodyne", "calib", "image_2", "label_2"}) {
        fs::create_directories(root / "training" / folder);
        for (const char* id : {"000001", "000004"}) {
            const std::string ext = std::string(folder) == "velodyne"  ? ".bin"
                                    : std::string(folder) == "image_2" ? ".png"
                                                                       : ".txt";
            const fs::path to = root / "training" / folder / (id + ext);
            fs::copy_file(from / folder / (id + ext), to);
            fs::permissions(to, fs::perms::owner_write, fs::perm_options::add);
        }
    }
    return root;
}

std::string KittiArgs(const fs::path& root) {
    return "--dataset kitti --dataroot " + root.string() + " ";
}

/// `path` with line `line` (1-based) replaced by `text`.
void ReplaceLine(const fs::path& path, int line, const std::string& text) {
    std::istringstream in(ReadText(path));
    std::string result, current;
    for (int number = 1; std::getline(in, current); ++number) {
        result += (number == line ? text : current) + "\n";
    }
    WriteText(path, result);
}

struct LineCase {
    const char* folder;  // label_2 or calib
    int line;
    const char* text;
    std::vector<std::string> words;
};

TEST(KittiReal, BadInputLabelsAndCalib) {
    FRUSTUM3D_REQUIRE_SHARED("data/kitti/training");
    const fs::path base = CopyKitti(frustum3d::testing::ScratchDir("bad_input_kitti"));
    const std::vector<LineCase> cases = {
        {"label_2",
         2,
         "Car 0.00 0 1.85 387.63 181.54 423.81 203.12 0 1.87 3.69 -16.53 2.39 58.49 "
         "1.57",
         {"line 2", "height, width and length must be positive"}},
        {"label_2",
         2,
         "Car 1.50 0 1.85 387.63 181.54 423.81 203.12 1.67 1.87 3.69 -16.53 2.39 "
         "58.49 1.57",
         {"line 2", "truncation"}},
        {"label_2",
         2,
         "Car 0.00 7 1.85 387.63 181.54 423.81 203.12 1.67 1.87 3.69 -16.53 2.39 "
         "58.49 1.57",
         {"line 2", "occlusion"}},
        {"label_2",
         2,
         "Car 0.00 0 1.85 423.81 181.54 387.63 203.12 1.67 1.87 3.69 -16.53 2.39 "
         "58.49 1.57",
         {"line 2", "x2 <= x1"}},
        {"label_2",
         2,
         "Car 0.00 0 1.85 387.63 203.12 423.81 203.12 1.67 1.87 3.69 -16.53 2.39 "
         "58.49 1.57",
         {"line 2", "y2 <= y1"}},
        {"label_2",
         2,
         "Car 0.00 0 1.85 387.63 181.54 423.81 203.12 1.67 1.87 3.69 -16.53 2.39 "
         "far 1.57",
         {"line 2", "location z 'far'"}},
        {"label_2",
         2,
         "Car 0.00 0 1.85 387.63 181.54 423.81 203.12 1.67 1.87 3.69 -16.53 2.39",
         {"line 2", "13 fields"}},
        {"calib",
         3,
         "P2: 7.215377e+02 3.0 6.095593e+02 4.485728e+01 0.0 7.215377e+02 1.728540e+02 "
         "2.163791e-01 0.0 0.0 1.0 2.745884e-03",
         {"P2", "pinhole"}},
        {"calib",
         3,
         "P2: 0.0 0.0 6.095593e+02 4.485728e+01 0.0 7.215377e+02 1.728540e+02 2.163791e-01 0.0 "
         "0.0 1.0 2.745884e-03",
         {"P2", "singular"}},
        {"calib", 5, "R0_rect: 2 0 0 0 2 0 0 0 2", {"R0_rect is not a rotation"}},
        {"calib", 6, "Tr_velo_to_cam: 1 0 0 0 0 1 0 0 0 0 -1 0", {"Tr_velo_to_cam", "rotation"}},
        {"calib", 3, "P2: 1 2 3", {"line 3", "P2 has 3 values, expected 12"}},
        {"calib", 3, "P0: 1 2 3 4 5 6 7 8 9 10 11 12", {"no P2 line"}},
    };
    for (const LineCase& c : cases) {
        SCOPED_TRACE(c.text);
        const fs::path dir = frustum3d::testing::ScratchDir("bad_input_kitti_case");
        CopyTree(base, dir / "kitti");
        const fs::path file = dir / "kitti/training" / c.folder / (std::string("000001") + ".txt");
        ReplaceLine(file, c.line, c.text);
        const fs::path out = dir / "info.json";
        ExpectRefused(RunCli("info " + KittiArgs(dir / "kitti") + "--json " + out.string()), file,
                      c.words, out);
    }
}

TEST(KittiReal, BadInputPointFiles) {
    FRUSTUM3D_REQUIRE_SHARED("data/kitti/training");
    const fs::path dir = frustum3d::testing::ScratchDir("bad_input_kitti_points");
    const fs::path root = CopyKitti(dir);
    const fs::path file = root / "training/velodyne/000004.bin";
    const fs::path out = dir / "info.json";
    const std::string info = "info " + KittiArgs(root) + "--json " + out.string();
    const std::string bytes = ReadText(file);
    WriteText(file, bytes.substr(0, bytes.size() - 2));
    ExpectRefused(RunCli(info), file, {"16-byte points"}, out);
    std::string damaged = bytes;
    const float infinity = std::numeric_limits<float>::infinity();
    std::memcpy(damaged.data() + 16 * 3 + 4, &infinity, sizeof infinity);
    WriteText(file, damaged);
    ExpectRefused(RunCli(info), file, {"point 3 of", "non-finite coordinate"}, out);
}

TEST(KittiReal, BadInputResultFiles) {
    FRUSTUM3D_REQUIRE_SHARED("data/kitti/training");
    const fs::path dir = frustum3d::testing::ScratchDir("bad_input_kitti_results");
    const fs::path root = CopyKitti(dir);
    const fs::path results = dir / "results";
    fs::create_directories(results);
    const fs::path file = results / "000004.txt";
    const fs::path out = dir / "summary.json";
    const std::string evaluate = "evaluate " + KittiArgs(root) + "--format kitti --results " +
                                 results.string() + " --out " + out.string();
    const std::string box =
        "Car -1 -1 -10 387.63 181.54 423.81 203.12 1.67 1.87 3.69 -16.53 2.39 "
        "58.49 1.57";
    WriteText(file, box + " 0.9\n");
    const CliRun valid = RunCli(evaluate);
    ASSERT_EQ(valid.exit_code, 0) << valid.output;
    fs::remove(out);
    for (const auto& [line, words] : std::vector<std::pair<std::string, std::vector<std::string>>>{
             {box + " 1.5", {"line 1", "score not in [0, 1]"}},
             {box, {"line 1", "no score"}},
             {"Car -1 -1 -10 387.63 203.12 423.81 181.54 1.67 1.87 3.69 -16.53 2.39 58.49 1.57 "
              "0.9",
              {"line 1", "y2 <= y1"}},
             {"Car -1 -1 -10 387.63 181.54 423.81 203.12 -1.67 1.87 3.69 -16.53 2.39 58.49 1.57 "
              "0.9",
              {"line 1", "height, width and length"}},
         }) {
        SCOPED_TRACE(line);
        WriteText(file, line + "\n");
        ExpectRefused(RunCli(evaluate), file, words, out);
    }
}

TEST(KittiReal, BadInputDetectionFiles) {
    FRUSTUM3D_REQUIRE_SHARED("data/kitti/training");
    const Trained t = TrainOnFixture("bad_input_kitti_detections");
    const fs::path root = CopyKitti(t.dir);
    const fs::path detections = t.dir / "detections";
    fs::create_directories(detections);
    const fs::path file = detections / "000001.txt";
    const fs::path out = t.dir / "results";
    const std::string detect = "detect " + KittiArgs(root) + "--model " + t.model.string() +
                               " --proposals file --detections " + detections.string() + " --out " +
                               out.string();
    const std::string good =
        "Car -1 -1 -10 387.63 181.54 423.81 203.12 -1 -1 -1 -1000 -1000 -1000 "
        "-10 0.9\n";
    // A malformed line is an error.
    WriteText(file, good +
                        "Car -1 -1 -10 387.63 x 423.81 203.12 -1 -1 -1 -1000 -1000 -1000 -10 "
                        "0.9\n");
    ExpectRefused(RunCli(detect), file, {"line 2", "bbox top 'x'"}, out);
    // Impossible boxes and scores are skipped by design, counted and named in one line.
    WriteText(file, good +
                        "Car -1 -1 -10 423.81 181.54 387.63 203.12 -1 -1 -1 -1000 -1000 -1000 -10 "
                        "0.9\n"
                        "Car -1 -1 -10 400 181.54 400 203.12 -1 -1 -1 -1000 -1000 -1000 -10 0.9\n"
                        "Car -1 -1 -10 387.63 181.54 423.81 203.12 -1 -1 -1 -1000 -1000 -1000 -10 "
                        "1.5\n"
                        "Car -1 -1 -10 3000 100 3100 200 -1 -1 -1 -1000 -1000 -1000 -10 0.5\n");
    const CliRun run = RunCli(detect);
    ASSERT_EQ(run.exit_code, 0) << run.output;
    EXPECT_NE(run.output.find("dropped 4 detections of " + file.string() +
                              ": 1 entirely outside the image, 1 score not in [0, 1], 2 x2 <= x1 "
                              "(bbox right <= bbox left)"),
              std::string::npos)
        << run.output;
    EXPECT_EQ(run.output.find("000004.txt:"), std::string::npos) << run.output;
}

}  // namespace
