// Values that parse but cannot be real (datasets/plausibility.hpp): each case damages one value
// of a copy of the embedded nuScenes fixture or of a hand-made KITTI tree and checks what the docs
// say (docs/RELIABILITY.md): an impossible calibration or motion is an error naming the table and
// the record; an impossible box is skipped, counted and named, and the CLI says so once.
//
// Labels beside unit (tests/CMakeLists.txt; gtest patterns, ':' between):
// ctest-label real-data: PlausibilityReal.*

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "cli_support.hpp"
#include "frustum3d/core/base/text.hpp"
#include "frustum3d/datasets/dataset.hpp"
#include "frustum3d/datasets/fixture.hpp"
#include "frustum3d/datasets/kitti.hpp"
#include "frustum3d/datasets/nuscenes.hpp"
#include "frustum3d/datasets/plausibility.hpp"
#include "frustum3d/io/point_cloud.hpp"
#include "io_support.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;
using testing::DatasetErrorOf;
using testing::ReadText;
using testing::ScratchDir;
using testing::WriteText;

bool Has(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

Json ReadJson(const fs::path& path) { return Json::parse(ReadText(path)); }
void WriteJson(const fs::path& path, const Json& json) { WriteText(path, json.dump(1)); }

DatasetOptions Tiny() {
    DatasetOptions options;
    options.version = "v1.0-tiny";
    return options;
}

/// The fixture (2 scenes of 3 samples, 5 m/s along +x) under a fresh folder.
fs::path Fixture(const std::string& name) {
    const fs::path root = ScratchDir(name);
    WriteTinyNuScenesFixture(root.string());
    return root;
}

fs::path Table(const fs::path& root, const std::string& name) {
    return root / "v1.0-tiny" / (name + ".json");
}

/// Applies `edit` to one table of the fixture at `root`.
template <typename Edit>
void EditTable(const fs::path& root, const std::string& name, Edit edit) {
    Json json = ReadJson(Table(root, name));
    edit(json);
    WriteJson(Table(root, name), json);
}

/// Every annotation token the frames of `dataset` carry.
std::vector<std::string> AnnotationTokens(const Dataset& dataset) {
    std::vector<std::string> tokens;
    for (size_t f = 0; f < dataset.NumFrames(); ++f) {
        for (const Annotation& a : dataset.LoadFrame(f, false).annotations) {
            tokens.push_back(a.token);
        }
    }
    return tokens;
}

bool Contains(const std::vector<std::string>& tokens, const std::string& token) {
    return std::find(tokens.begin(), tokens.end(), token) != tokens.end();
}

TEST(Plausibility, TheFixtureHasNoImpossibleValues) {
    const fs::path root = Fixture("plausibility_clean");
    const NuScenesDataset dataset(root.string(), Tiny());
    EXPECT_EQ(dataset.Skipped().Count(), 0u);
    EXPECT_TRUE(dataset.Skipped().Summary().empty());
    EXPECT_EQ(AnnotationTokens(dataset).size(), ReadJson(Table(root, "sample_annotation")).size());
}

TEST(Plausibility, TruckEightyMetresLongIsSkippedCountedAndNamed) {
    const fs::path root = Fixture("plausibility_long_box");
    std::string token;
    EditTable(root, "sample_annotation", [&](Json& t) {
        t[1]["size"][1] = 80.0;
        token = t[1]["token"];
    });
    const NuScenesDataset dataset(root.string(), Tiny());
    EXPECT_EQ(dataset.Skipped().Count(), 1u);
    EXPECT_EQ(dataset.Skipped().Count(ImplausibleKind::kBoxSize), 1u);
    const auto tokens = AnnotationTokens(dataset);
    EXPECT_FALSE(Contains(tokens, token)) << "the 80 m box is still in its frame";
    EXPECT_EQ(tokens.size() + 1, ReadJson(Table(root, "sample_annotation")).size());
    const auto summary = dataset.Skipped().Summary();
    ASSERT_EQ(summary.size(), 1u);
    EXPECT_TRUE(Has(summary[0], Table(root, "sample_annotation").string())) << summary[0];
    EXPECT_TRUE(Has(summary[0], "'" + token + "'")) << summary[0];
    EXPECT_TRUE(Has(summary[0], "80.00")) << summary[0];
    EXPECT_TRUE(Has(summary[0], "max_box_side")) << summary[0];
    EXPECT_TRUE(Has(summary[0], "1 record of")) << summary[0];
    // The process-wide log the CLI prints holds it too.
    EXPECT_TRUE(Has(Join(ProcessSkipLog().Summary()), token));

    // A limit raised in the options keeps it.
    DatasetOptions generous = Tiny();
    generous.plausibility.max_box_side = 100.0;
    const NuScenesDataset kept(root.string(), generous);
    EXPECT_EQ(kept.Skipped().Count(), 0u);
    EXPECT_TRUE(Contains(AnnotationTokens(kept), token));
}

TEST(Plausibility, TallBoxAndFarBoxAreSkippedByKind) {
    const fs::path root = Fixture("plausibility_far_box");
    std::string far, tall;
    EditTable(root, "sample_annotation", [&](Json& t) {
        t[0]["translation"][0] = t[0]["translation"][0].get<double>() + 2000.0;  // 2 km away
        far = t[0]["token"];
        t[2]["size"][2] = 30.0;
        tall = t[2]["token"];
    });
    const NuScenesDataset dataset(root.string(), Tiny());
    EXPECT_EQ(dataset.Skipped().Count(ImplausibleKind::kRange), 1u);
    EXPECT_EQ(dataset.Skipped().Count(ImplausibleKind::kBoxSize), 1u);
    const auto tokens = AnnotationTokens(dataset);
    EXPECT_FALSE(Contains(tokens, far));
    EXPECT_FALSE(Contains(tokens, tall));
    const std::string summary = dataset.Skipped().Summary().at(0);
    EXPECT_TRUE(Has(summary, "2 records of")) << summary;
    EXPECT_TRUE(Has(summary, "max_range")) << summary;
    EXPECT_TRUE(Has(summary, "max_box_height")) << summary;
}

/// The error opening the fixture at `root` gives (empty when it opens).
std::string OpenError(const fs::path& root, const DatasetOptions& options = Tiny()) {
    return DatasetErrorOf([&] { NuScenesDataset dataset(root.string(), options); });
}

TEST(Plausibility, TimestampsGoingBackwardsInASceneAreAnError) {
    const fs::path root = Fixture("plausibility_time");
    // Along the prev/next chain.
    EditTable(root, "sample",
              [](Json& t) { t[1]["timestamp"] = t[0]["timestamp"].get<int64_t>() - 500000; });
    std::string error = OpenError(root);
    EXPECT_TRUE(Has(error, Table(root, "sample").string())) << error;
    EXPECT_TRUE(Has(error, "timestamps do not increase")) << error;

    // Without links: two samples of a scene at the same time.
    const fs::path flat = Fixture("plausibility_time_flat");
    std::string first, second;
    EditTable(flat, "sample", [&](Json& t) {
        for (Json& sample : t) sample["prev"] = sample["next"] = "";
        t[1]["timestamp"] = t[0]["timestamp"];
        first = t[0]["token"];
        second = t[1]["token"];
    });
    EditTable(flat, "sample_annotation", [](Json& t) {
        for (Json& box : t) box["prev"] = box["next"] = "";
    });
    error = OpenError(flat);
    EXPECT_TRUE(Has(error, Table(flat, "sample").string())) << error;
    EXPECT_TRUE(Has(error, "same timestamp")) << error;
    EXPECT_TRUE(Has(error, first) && Has(error, second)) << error;
}

TEST(Plausibility, PrincipalPointFarOutsideTheImageIsAnError) {
    const fs::path root = Fixture("plausibility_intrinsics");
    std::string token;
    EditTable(root, "calibrated_sensor", [&](Json& t) {
        for (Json& record : t) {
            if (record["camera_intrinsic"].empty()) continue;
            record["camera_intrinsic"][0][2] = 5000.0;  // the images are 1600 px wide
            token = record["token"];
            break;
        }
    });
    const std::string error = OpenError(root);
    EXPECT_TRUE(Has(error, Table(root, "calibrated_sensor").string())) << error;
    EXPECT_TRUE(Has(error, "'" + token + "'")) << error;
    EXPECT_TRUE(Has(error, "principal point (5000.0")) << error;
    EXPECT_TRUE(Has(error, "1600 x 900")) << error;

    // Within the margin (a cropped image) it opens.
    EditTable(root, "calibrated_sensor", [&](Json& t) {
        for (Json& record : t) {
            if (record["token"] == token) record["camera_intrinsic"][0][2] = 1900.0;
        }
    });
    EXPECT_EQ(OpenError(root), "");
}

/// Moves the ego poses of the first scene's second sample by 1 km along x: only its LIDAR_TOP
/// keyframe's (`lidar_only`), or those of all its sensors.
std::string MoveEgoPoses(const fs::path& root, bool lidar_only) {
    const std::string sample = ReadJson(Table(root, "sample"))[0]["next"];
    std::vector<std::string> poses;
    for (const Json& data : ReadJson(Table(root, "sample_data"))) {
        const std::string file = data["filename"];
        if (data["sample_token"] == sample && (!lidar_only || Has(file, "LIDAR_TOP"))) {
            poses.push_back(data["ego_pose_token"]);
        }
    }
    EXPECT_FALSE(poses.empty());
    EditTable(root, "ego_pose", [&](Json& t) {
        for (Json& record : t) {
            if (Contains(poses, record["token"])) {
                record["translation"][0] = record["translation"][0].get<double>() + 1000.0;
            }
        }
    });
    return sample;
}

TEST(Plausibility, EgoPoseJumpingAKilometreIsAnError) {
    // Between two samples 0.5 s apart.
    const fs::path root = Fixture("plausibility_ego");
    const std::string sample = MoveEgoPoses(root, false);
    std::string error = OpenError(root);
    EXPECT_TRUE(Has(error, Table(root, "ego_pose").string())) << error;
    EXPECT_TRUE(Has(error, "samples '")) << error;
    EXPECT_TRUE(Has(error, sample)) << error;
    EXPECT_TRUE(Has(error, "the ego moves 100")) << error;  // 1000 m, give or take the drive
    EXPECT_TRUE(Has(error, "in 0.500 s")) << error;
    EXPECT_TRUE(Has(error, "max_ego_speed 70 m/s")) << error;
    // A limit that allows it (a plane, say) opens it.
    DatasetOptions plane = Tiny();
    plane.plausibility.max_ego_speed = 1e4;
    EXPECT_EQ(OpenError(root, plane), "");

    // Between a sample's LIDAR_TOP and its cameras (tens of milliseconds apart).
    const fs::path lidar = Fixture("plausibility_ego_lidar");
    MoveEgoPoses(lidar, true);
    error = OpenError(lidar);
    EXPECT_TRUE(Has(error, Table(lidar, "ego_pose").string())) << error;
    EXPECT_TRUE(Has(error, "to that of camera sample_data")) << error;
    EXPECT_TRUE(Has(error, "the ego moves 100")) << error;
}

TEST(Plausibility, LimitsMustBePositiveNumbers) {
    PlausibilityLimits limits;
    EXPECT_NO_THROW(CheckPlausibilityLimits(limits));
    limits.max_range = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(CheckPlausibilityLimits(limits), std::invalid_argument);
    limits = PlausibilityLimits{};
    limits.principal_point_margin = 0.0;
    EXPECT_THROW(CheckPlausibilityLimits(limits), std::invalid_argument);
    const fs::path root = Fixture("plausibility_limits");
    DatasetOptions options = Tiny();
    options.plausibility.max_ego_speed = -1.0;
    EXPECT_THROW(NuScenesDataset(root.string(), options), std::invalid_argument);
}

TEST(Plausibility, EgoJumpAndBoxProblemsSayTheirNumbers) {
    const PlausibilityLimits limits;
    const std::string jump = EgoJumpProblem({0, 0, 0}, 0, {1000, 0, 0}, 500000, limits);
    EXPECT_TRUE(Has(jump, "1000.0 m in 0.500 s (2000 m/s")) << jump;
    EXPECT_EQ(EgoJumpProblem({0, 0, 0}, 0, {5, 0, 0}, 500000, limits), "");  // 10 m/s
    EXPECT_EQ(EgoJumpProblem({0, 0, 0}, 0, {0.5, 0, 0}, 0, limits), "");     // the slack
    Box3D box;
    box.w = 2.5;
    box.l = 12.0;
    box.h = 3.5;
    box.center = {40.0, 10.0, 0.0};
    EXPECT_EQ(ImplausibleBoxProblem(box, limits), "");
    box.center = {0.0, 600.0, 0.0};
    ImplausibleKind kind = ImplausibleKind::kNone;
    EXPECT_TRUE(Has(ImplausibleBoxProblem(box, limits, &kind), "600.0 m from the LiDAR"));
    EXPECT_EQ(kind, ImplausibleKind::kRange);
    box.center = {10.0, 0.0, 0.0};
    box.w = std::numeric_limits<double>::quiet_NaN();  // NaN is never plausible
    EXPECT_FALSE(ImplausibleBoxProblem(box, limits, &kind).empty());
    EXPECT_EQ(kind, ImplausibleKind::kBoxSize);
}

// ---------------------------------------------------------------------------------- KITTI

/// A PNG signature and IHDR of a `width` x `height` image (all ReadPngSize reads).
std::string PngHeader(uint32_t width, uint32_t height) {
    std::string bytes = "\x89PNG\r\n\x1a\n";
    bytes += std::string("\0\0\0\x0dIHDR", 8);
    for (const uint32_t v : {width, height}) {
        for (int shift = 24; shift >= 0; shift -= 8) bytes += char((v >> shift) & 0xff);
    }
    bytes += std::string("\x08\x02\0\0\0", 5) + std::string(4, '\0');  // CRC not checked
    return bytes;
}

std::string Calib(double cx) {
    return "P0: 700 0 600 0 0 700 180 0 0 0 1 0\nP1: 700 0 600 -380 0 700 180 0 0 0 1 0\n"
           "P2: 700 0 " +
           std::to_string(cx) +
           " 45 0 700 180 -0.3 0 0 1 0.005\nP3: 700 0 600 -334 0 700 180 2.3 0 0 1 0.003\n"
           "R0_rect: 1 0 0 0 1 0 0 0 1\nTr_velo_to_cam: 0 -1 0 0.1 0 0 -1 -0.2 1 0 0 0.3\n"
           "Tr_imu_to_velo: 1 0 0 0 0 1 0 0 0 0 1 0\n";
}

/// One KITTI frame 000000 of a 1242 x 375 image: a car, a truck 80 m long, a car 900 m away.
fs::path KittiTree(const std::string& name, double cx) {
    const fs::path root = ScratchDir(name);
    const fs::path dir = root / "training";
    for (const char* folder : {"velodyne", "calib", "image_2", "label_2"}) {
        fs::create_directories(dir / folder);
    }
    WriteText(dir / "calib" / "000000.txt", Calib(cx));
    WriteText(dir / "image_2" / "000000.png", PngHeader(1242, 375));
    WriteFloatPointFile((dir / "velodyne" / "000000.bin").string(), 4, Points(3, 0), {});
    WriteText(dir / "label_2" / "000000.txt",
              "Car 0.00 0 -1.50 500.00 150.00 600.00 200.00 1.50 1.60 4.00 2.00 1.50 10.00 0\n"
              "Truck 0.00 0 -1.50 500.00 150.00 600.00 200.00 3.50 2.50 80.00 2.00 1.50 50.00 0\n"
              "Car 0.00 0 -1.50 500.00 150.00 501.00 151.00 1.50 1.60 4.00 2.00 1.50 900.00 0\n");
    return root;
}

TEST(Plausibility, KittiLabelsOfImpossibleBoxesAreSkippedAndNamed) {
    const fs::path root = KittiTree("plausibility_kitti", 600.0);
    const KittiDataset dataset(root.string(), DatasetOptions{});
    EXPECT_EQ(dataset.Skipped().Count(), 0u);  // nothing read yet
    const Frame frame = dataset.LoadFrame(0, false);
    ASSERT_EQ(frame.annotations.size(), 1u);
    EXPECT_EQ(frame.annotations[0].token, "000000_0");
    EXPECT_EQ(dataset.Skipped().Count(ImplausibleKind::kBoxSize), 1u);
    EXPECT_EQ(dataset.Skipped().Count(ImplausibleKind::kRange), 1u);
    dataset.LoadFrame(0, false);  // loaded again: counted once
    EXPECT_EQ(dataset.Skipped().Count(), 2u);
    const std::string summary = dataset.Skipped().Summary().at(0);
    const fs::path labels = root / "training" / "label_2" / "000000.txt";
    EXPECT_TRUE(Has(summary, labels.string())) << summary;
    EXPECT_TRUE(Has(summary, "line 2 (Truck)")) << summary;
    EXPECT_TRUE(Has(summary, "line 3 (Car)")) << summary;
}

TEST(Plausibility, KittiPrincipalPointOutsideTheImageIsNoted) {
    const fs::path root = KittiTree("plausibility_kitti_calib", 9000.0);
    const KittiDataset dataset(root.string(), DatasetOptions{});
    const Frame frame = dataset.LoadFrame(0, false);  // the frame is kept
    EXPECT_EQ(frame.cameras.size(), 1u);
    EXPECT_EQ(dataset.Skipped().Count(ImplausibleKind::kCalibration), 1u);
    const auto summary = dataset.Skipped().Summary();
    const std::string calib = (root / "training" / "calib" / "000000.txt").string();
    bool named = false;
    for (const std::string& line : summary) named |= Has(line, calib) && Has(line, "9000.0");
    EXPECT_TRUE(named) << Join(summary);
}

// ------------------------------------------------------------------------------------ CLI

TEST(Plausibility, CliWarnsOnceNamingTheFileAndTheRecords) {
    const fs::path root = Fixture("plausibility_cli");
    std::string token;
    EditTable(root, "sample_annotation", [&](Json& t) {
        t[3]["size"][1] = 80.0;
        token = t[3]["token"];
    });
    const auto run = testing::RunCli("info --dataset nuscenes --dataroot " + root.string() +
                                     " --version v1.0-tiny");
    EXPECT_EQ(run.exit_code, 0) << run.output;
    const std::string line = "frustum3d: warning: impossible values in 1 record of " +
                             Table(root, "sample_annotation").string();
    EXPECT_TRUE(Has(run.output, line)) << run.output;
    EXPECT_TRUE(Has(run.output, token)) << run.output;
    EXPECT_EQ(run.output.find(line), run.output.rfind(line)) << "said more than once";

    // An impossible calibration stops the command, naming the file.
    EditTable(root, "calibrated_sensor", [](Json& t) {
        for (Json& record : t) {
            if (!record["camera_intrinsic"].empty()) record["camera_intrinsic"][1][2] = -5000.0;
        }
    });
    const auto refused = testing::RunCli("info --dataset nuscenes --dataroot " + root.string() +
                                         " --version v1.0-tiny");
    EXPECT_EQ(refused.exit_code, 1) << refused.output;
    EXPECT_TRUE(Has(
        refused.output,
        "frustum3d: error: " + Table(root, "calibrated_sensor").string() + ": calibrated_sensor '"))
        << refused.output;
}

// ----------------------------------------------------------------------------- real data

TEST(PlausibilityReal, RealDatasetsHaveNoImpossibleValues) {
    FRUSTUM3D_REQUIRE_SHARED("data/nuscenes-pandaset");
    const fs::path data = testing::SharedDir() / "data";
    for (const auto& [folder, version] :
         std::vector<std::pair<std::string, std::string>>{{"nuscenes-pandaset", "v1.0-pandaset"},
                                                          {"nuscenes-singapore", "v1.0-singapore"},
                                                          {"nuscenes-sample", "v1.0-sample"}}) {
        SCOPED_TRACE(folder);
        if (!fs::exists(data / folder)) continue;
        DatasetOptions options;
        options.version = version;
        const NuScenesDataset dataset((data / folder).string(), options);
        EXPECT_EQ(dataset.Skipped().Count(), 0u) << Join(dataset.Skipped().Summary());
    }
    if (fs::exists(data / "kitti")) {
        const KittiDataset kitti((data / "kitti").string(), DatasetOptions{});
        for (size_t f = 0; f < kitti.NumFrames(); ++f) kitti.LoadFrame(f, false);
        EXPECT_EQ(kitti.Skipped().Count(), 0u) << Join(kitti.Skipped().Summary());
    }
}

}  // namespace
}  // namespace frustum3d
