// KITTI loader: calib and label parsing, the camera <-> LiDAR box conversion, difficulty, PNG size,
// the dataset on a hand-made tree, and the 12 real frames in ../shared/data/kitti.
//
// Labels beside unit (tests/CMakeLists.txt; gtest patterns, ':' between):
// ctest-label real-data: KittiDataset.TestingSplitHasNoLabels:KittiReal.*

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "frustum3d/core/geometry/box3d.hpp"
#include "frustum3d/core/geometry/frustum.hpp"
#include "frustum3d/core/geometry/transform.hpp"
#include "frustum3d/datasets/kitti.hpp"
#include "frustum3d/io/errors.hpp"
#include "frustum3d/io/point_cloud.hpp"
#include "io_support.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;

using frustum3d::testing::WriteText;

void WriteBytes(const fs::path& path, const std::vector<unsigned char>& bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

using testing::DatasetErrorOf;

bool Has(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

// A complete, valid 3x2 RGB PNG (IHDR, IDAT, IEND with correct CRCs).
const std::vector<unsigned char> kTinyPng = {
    0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44,
    0x52, 0x00, 0x00, 0x00, 0x03, 0x00, 0x00, 0x00, 0x02, 0x08, 0x02, 0x00, 0x00, 0x00, 0x12,
    0x16, 0xf1, 0x4d, 0x00, 0x00, 0x00, 0x10, 0x49, 0x44, 0x41, 0x54, 0x78, 0x9c, 0x63, 0xf8,
    0xcf, 0xc0, 0x00, 0x41, 0x0c, 0x70, 0x16, 0x00, 0x41, 0xd2, 0x05, 0xfb, 0x87, 0xf0, 0xb9,
    0x48, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82};

// An axis-aligned calib: R0_rect = I and Tr maps velodyne (x fwd, y left, z up) to camera
// (x right, y down, z fwd) with a translation t = (0.1, -0.2, 0.3), so cam = (-y, -z, x) + t.
const char* kSimpleCalib =
    "P0: 700 0 600 0 0 700 180 0 0 0 1 0\n"
    "P1: 700 0 600 -380 0 700 180 0 0 0 1 0\n"
    "P2: 700 0 600 45 0 700 180 -0.3 0 0 1 0.005\n"
    "P3: 700 0 600 -334 0 700 180 2.3 0 0 1 0.003\n"
    "R0_rect: 1 0 0 0 1 0 0 0 1\n"
    "Tr_velo_to_cam: 0 -1 0 0.1 0 0 -1 -0.2 1 0 0 0.3\n"
    "Tr_imu_to_velo: 1 0 0 -0.8 0 1 0 0.3 0 0 1 -0.8\n"
    "\n";

// calib/000000.txt of KITTI training: a real, slightly tilted rectification.
const char* kRealCalib =
    "P2: 7.070493000000e+02 0.000000000000e+00 6.040814000000e+02 4.575831000000e+01 "
    "0.000000000000e+00 7.070493000000e+02 1.805066000000e+02 -3.454157000000e-01 "
    "0.000000000000e+00 0.000000000000e+00 1.000000000000e+00 4.981016000000e-03\n"
    "R0_rect: 9.999128000000e-01 1.009263000000e-02 -8.511932000000e-03 -1.012729000000e-02 "
    "9.999406000000e-01 -4.037671000000e-03 8.470675000000e-03 4.123522000000e-03 "
    "9.999556000000e-01\n"
    "Tr_velo_to_cam: 6.927964000000e-03 -9.999722000000e-01 -2.757829000000e-03 "
    "-2.457729000000e-02 -1.162982000000e-03 2.749836000000e-03 -9.999955000000e-01 "
    "-6.127237000000e-02 9.999753000000e-01 6.931141000000e-03 -1.143899000000e-03 "
    "-3.321029000000e-01\n";

KittiCalib CalibFromText(const std::string& name, const std::string& text) {
    const auto dir = testing::ScratchDir("kitti_calib_" + name);
    WriteText(dir / "calib.txt", text);
    return ReadKittiCalib((dir / "calib.txt").string());
}

std::string CalibErrorOf(const std::string& name, const std::string& text) {
    return DatasetErrorOf([&] { CalibFromText(name, text); });
}

KittiLabel MakeLabel(double ry, const Eigen::Vector3d& location) {
    KittiLabel label;
    label.type = "Car";
    label.h = 1.5;
    label.w = 1.6;
    label.l = 4.0;
    label.location = location;
    label.rotation_y = ry;
    return label;
}

// ------------------------------------------------------------------------------------ calib

TEST(KittiCalib, ParsesTheThreeMatrices) {
    const KittiCalib calib = CalibFromText("parse", kSimpleCalib);
    EXPECT_EQ(calib.P2(0, 0), 700.0);
    EXPECT_EQ(calib.P2(0, 3), 45.0);
    EXPECT_EQ(calib.P2(1, 2), 180.0);
    EXPECT_EQ(calib.P2(1, 3), -0.3);
    EXPECT_EQ(calib.P2(2, 3), 0.005);
    EXPECT_TRUE(calib.R0_rect.isIdentity(0.0));
    EXPECT_EQ(calib.Tr_velo_to_cam(0, 1), -1.0);
    EXPECT_EQ(calib.Tr_velo_to_cam(1, 2), -1.0);
    EXPECT_EQ(calib.Tr_velo_to_cam(2, 0), 1.0);
    EXPECT_EQ(calib.Tr_velo_to_cam(1, 3), -0.2);

    // cam = (-y, -z, x) + t for this calib.
    const Eigen::Vector3d p(10.0, 2.0, -1.0);
    EXPECT_TRUE((calib.T_rect_velo() * p).isApprox(Eigen::Vector3d(-1.9, 0.8, 10.3), 1e-15));
}

TEST(KittiCalib, AcceptsRawAndTrackingSpellings) {
    // KITTI raw/tracking calib files spell R_rect and Tr_velo_cam and omit the colon.
    const KittiCalib calib = CalibFromText("spellings",
                                           "P2: 700 0 600 45 0 700 180 -0.3 0 0 1 0.005\r\n"
                                           "R_rect 1 0 0 0 1 0 0 0 1\r\n"
                                           "Tr_velo_cam 0 -1 0 0.1 0 0 -1 -0.2 1 0 0 0.3\r\n");
    EXPECT_EQ(calib.Tr_velo_to_cam(0, 3), 0.1);
    EXPECT_TRUE(calib.R0_rect.isIdentity(0.0));
}

TEST(KittiCalib, ClearErrors) {
    std::string message = CalibErrorOf("no_p2",
                                       "R0_rect: 1 0 0 0 1 0 0 0 1\n"
                                       "Tr_velo_to_cam: 0 -1 0 0 0 0 -1 0 1 0 0 0\n");
    EXPECT_TRUE(Has(message, "calib.txt: no P2 line")) << message;

    message = CalibErrorOf("short_p2",
                           "P0: 1 0 0 0 0 1 0 0 0 0 1 0\n"
                           "R0_rect: 1 0 0 0 1 0 0 0 1\n"
                           "P2: 700 0 600 45 0 700 180 -0.3 0 0 1\n");
    EXPECT_TRUE(Has(message, "line 3: P2 has 11 values, expected 12")) << message;

    message = CalibErrorOf("bad_number", "R0_rect: 1 0 0 0 1 0 0 0 one\n");
    EXPECT_TRUE(Has(message, "line 1: R0_rect value 9 'one' is not a finite number")) << message;

    message = CalibErrorOf("nan", "R0_rect: 1 0 0 0 nan 0 0 0 1\n");
    EXPECT_TRUE(Has(message, "value 5 'nan' is not a finite number")) << message;

    message = CalibErrorOf("duplicate", "R0_rect: 1 0 0 0 1 0 0 0 1\nR_rect: 1 0 0 0 1 0 0 0 1\n");
    EXPECT_TRUE(Has(message, "line 2: R0_rect given again (first on line 1)")) << message;

    message = CalibErrorOf("singular",
                           "P2: 0 0 0 0 0 0 0 0 0 0 0 0\n"
                           "R0_rect: 1 0 0 0 1 0 0 0 1\n"
                           "Tr_velo_to_cam: 0 -1 0 0 0 0 -1 0 1 0 0 0\n");
    EXPECT_TRUE(Has(message, "P2[:, :3] (the intrinsics) is singular")) << message;

    const auto dir = testing::ScratchDir("kitti_calib_missing");
    const std::string missing = (dir / "000000.txt").string();
    message = DatasetErrorOf([&] { ReadKittiCalib(missing); });
    EXPECT_EQ(message, missing + ": calib file is missing");
}

TEST(KittiCalib, Camera2ReproducesP2) {
    for (const char* text : {kSimpleCalib, kRealCalib}) {
        const KittiCalib calib = CalibFromText("camera2", text);
        const PinholeCamera camera = calib.Camera2(1242, 375);
        EXPECT_EQ(camera.width, 1242);
        EXPECT_EQ(camera.height, 375);
        EXPECT_EQ(camera.K, calib.P2.leftCols<3>());
        std::mt19937 rng(3);
        std::uniform_real_distribution<double> coord(-40.0, 40.0);
        for (int i = 0; i < 100; ++i) {
            const Eigen::Vector3d p(coord(rng), coord(rng), coord(rng));
            const Eigen::Vector3d via_camera = camera.K * (camera.T_cam_lidar * p);
            const Eigen::Vector3d via_p2 = calib.P2 * (calib.T_rect_velo() * p).homogeneous();
            EXPECT_LT((via_camera - via_p2).norm(), 1e-12 * (1.0 + via_p2.norm()));
        }
    }
    // Hand-checked: the camera 2 offset K^-1 P2[:, 3] = (0.06, -1.2/700, 0.005).
    const KittiCalib calib = CalibFromText("camera2_offset", kSimpleCalib);
    const Eigen::Vector3d t = calib.Camera2(10, 10).T_cam_lidar.translation();
    EXPECT_NEAR(t.x(), 0.1 + 0.06, 1e-15);
    EXPECT_NEAR(t.y(), -0.2 - 1.2 / 700.0, 1e-15);
    EXPECT_NEAR(t.z(), 0.3 + 0.005, 1e-15);
}

// ------------------------------------------------------------------------------ conversions

TEST(KittiBox, HandCheckedConversion) {
    const KittiCalib calib = CalibFromText("hand_box", kSimpleCalib);
    // Bottom centre (2, 1.5, 10) in the camera, h = 1.5: centre (2, 0.75, 10); minus t gives
    // (1.9, 0.95, 9.7) = (-y, -z, x) in the velodyne frame.
    const Eigen::Vector3d expected_center(9.7, -1.9, -0.95);
    // rotation_y -> yaw: ry = -pi/2 faces camera +z = velodyne +x; ry = 0 faces camera +x
    // (right) = velodyne -y; ry = pi/2 faces backwards; ry = pi/4 faces back-right.
    const std::vector<std::pair<double, double>> cases = {
        {-kPi / 2, 0.0}, {0.0, -kPi / 2}, {kPi / 2, kPi}, {kPi / 4, -3 * kPi / 4}, {-kPi, kPi / 2}};
    for (const auto& [ry, yaw] : cases) {
        const KittiLabel label = MakeLabel(ry, {2.0, 1.5, 10.0});
        const Box3D box = KittiLabelToLidarBox(label, calib);
        EXPECT_LT((box.center - expected_center).norm(), 1e-12) << "ry " << ry;
        EXPECT_LT(HeadingDifference(box.yaw, yaw), 1e-12) << "ry " << ry << " yaw " << box.yaw;
        EXPECT_GT(box.yaw, -kPi);
        EXPECT_LE(box.yaw, kPi);
        EXPECT_EQ(box.w, 1.6);
        EXPECT_EQ(box.l, 4.0);
        EXPECT_EQ(box.h, 1.5);

        KittiLabel back;
        LidarBoxToKittiLabel(box, calib, &back);
        EXPECT_LT((back.location - label.location).norm(), 1e-12);
        EXPECT_LT(HeadingDifference(back.rotation_y, ry), 1e-12);
    }
}

TEST(KittiBox, RoundTripIsExactOnATiltedCalib) {
    const KittiCalib calib = CalibFromText("tilted_round_trip", kRealCalib);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> x(-30.0, 30.0), y(0.5, 2.5), z(2.0, 70.0);
    double worst_location = 0.0, worst_ry = 0.0;
    for (int i = 0; i <= 720; ++i) {
        const double ry = -kPi + i * (2.0 * kPi / 720.0);
        KittiLabel label = MakeLabel(ry, {x(rng), y(rng), z(rng)});
        label.type = "Pedestrian";
        label.bbox = {1, 2, 3, 4};
        label.score = 0.5;
        KittiLabel back = label;
        LidarBoxToKittiLabel(KittiLabelToLidarBox(label, calib), calib, &back);
        worst_location = std::max(worst_location, (back.location - label.location).norm());
        worst_ry = std::max(worst_ry, HeadingDifference(back.rotation_y, ry));
        EXPECT_EQ(back.type, "Pedestrian");  // fields the box does not carry are kept
        EXPECT_EQ(back.bbox.x2, 3.0);
        EXPECT_EQ(back.score, 0.5);
        EXPECT_EQ(back.l, label.l);
    }
    EXPECT_LT(worst_location, 1e-12);
    EXPECT_LT(worst_ry, 1e-12);
}

// ----------------------------------------------------------------------------------- labels

TEST(KittiLabels, ParsesFifteenAndSixteenFields) {
    const auto dir = testing::ScratchDir("kitti_labels_parse");
    WriteText(dir / "label.txt",
              "Car 0.00 0 -1.58 587.01 173.33 614.12 200.12 1.65 1.67 3.64 -0.65 1.71 46.70 -1.59\n"
              "Pedestrian 0.50 2 0.21 100 110 120 180 1.8 0.6 0.9 1 1.6 10 0.2 0.93\r\n"
              "DontCare -1 -1 -10 503.89 169.71 590.61 190.13 -1 -1 -1 -1000 -1000 -1000 -10\n"
              "\n");
    const auto labels = ReadKittiLabels((dir / "label.txt").string());
    ASSERT_EQ(labels.size(), 3u);
    const KittiLabel& car = labels[0];
    EXPECT_EQ(car.type, "Car");
    EXPECT_EQ(car.truncation, 0.0);
    EXPECT_EQ(car.occlusion, 0);
    EXPECT_EQ(car.alpha, -1.58);
    EXPECT_EQ(car.bbox.x1, 587.01);
    EXPECT_EQ(car.bbox.y2, 200.12);
    EXPECT_EQ(car.h, 1.65);
    EXPECT_EQ(car.w, 1.67);
    EXPECT_EQ(car.l, 3.64);
    EXPECT_EQ(car.location, Eigen::Vector3d(-0.65, 1.71, 46.70));
    EXPECT_EQ(car.rotation_y, -1.59);
    EXPECT_FALSE(car.score.has_value());
    EXPECT_EQ(labels[1].occlusion, 2);
    EXPECT_EQ(labels[1].truncation, 0.5);
    ASSERT_TRUE(labels[1].score.has_value());
    EXPECT_EQ(*labels[1].score, 0.93);
    EXPECT_EQ(labels[2].type, "DontCare");
    EXPECT_EQ(labels[2].occlusion, -1);

    WriteText(dir / "empty.txt", "");
    EXPECT_TRUE(ReadKittiLabels((dir / "empty.txt").string()).empty());
}

TEST(KittiLabels, MalformedLinesNameFileAndLine) {
    const auto dir = testing::ScratchDir("kitti_labels_errors");
    const std::string path = (dir / "label.txt").string();
    const std::string good =
        "Car 0.00 0 -1.58 587.01 173.33 614.12 200.12 1.65 1.67 3.64 -0.65 1.71 46.70 -1.59\n";
    auto error_for = [&](const std::string& text) {
        WriteText(path, text);
        return DatasetErrorOf([&] { ReadKittiLabels(path); });
    };
    std::string message = error_for(good + "Car 0.00 0 -1.58 587.01 173.33 614.12 200.12 1.65\n");
    EXPECT_TRUE(Has(message, path + ": line 2: 9 fields, expected 15 (16 with a score)"))
        << message;

    message =
        error_for(good + good + good + good + "Car 0 0 -1.58 1 2 3 4 5 6 7 8 9 10 11 12 13\n");
    EXPECT_TRUE(Has(message, "line 5: 17 fields")) << message;

    message = error_for(
        "Car 0.00 0 left 587.01 173.33 614.12 200.12 1.65 1.67 3.64 -0.65 1.71 "
        "46.70 -1.59\n");
    EXPECT_TRUE(Has(message, path + ": line 1: alpha 'left' is not a finite number")) << message;

    message = error_for(
        "Car 0.00 0 -1.58 587.01 173.33 614.12 200.12 1.65 1.67 3.64 -0.65 1.71 "
        "nan -1.59\n");
    EXPECT_TRUE(Has(message, "location z 'nan'")) << message;

    message = error_for(
        "Car 0.00 1.5 -1.58 587.01 173.33 614.12 200.12 1.65 1.67 3.64 -0.65 1.71 "
        "46.70 -1.59\n");
    EXPECT_TRUE(Has(message, "line 1: occlusion '1.5' is not an integer")) << message;

    message = error_for(
        "Car 0.00 0 -1.58 587.01 173.33 614.12 200.12 1.65 1.67 3.64 -0.65 1.71 "
        "46.70 -1.59 0.9x\n");
    EXPECT_TRUE(Has(message, "score '0.9x'")) << message;

    message = DatasetErrorOf([&] { ReadKittiLabels((dir / "none.txt").string()); });
    EXPECT_TRUE(Has(message, "none.txt: label file is missing")) << message;
}

TEST(KittiLabels, WriterRoundTrip) {
    const auto dir = testing::ScratchDir("kitti_labels_write");
    std::vector<KittiLabel> labels(2);
    labels[0] = MakeLabel(-1.23456, {1.5, 1.7, 20.25});
    labels[0].truncation = 0.25;
    labels[0].occlusion = 1;
    labels[0].alpha = -1.3;
    labels[0].bbox = {100.5, 150.25, 200.75, 190.125};
    labels[1] = MakeLabel(3.0, {-4.0, 1.6, 8.0});
    labels[1].type = "Pedestrian";
    labels[1].bbox = {300.0, 160.0, 340.0, 250.0};  // a reader refuses an empty one
    labels[1].score = 0.8765;
    const std::string path = (dir / "out" / "000001.txt").string();
    WriteKittiLabels(path, labels);
    const auto back = ReadKittiLabels(path);
    ASSERT_EQ(back.size(), 2u);
    EXPECT_EQ(back[0].type, "Car");
    EXPECT_EQ(back[0].truncation, 0.25);
    EXPECT_EQ(back[0].occlusion, 1);
    EXPECT_NEAR(back[0].rotation_y, -1.23456, 5e-5);
    EXPECT_NEAR(back[0].bbox.y2, 190.125, 5e-5);
    EXPECT_LT((back[0].location - labels[0].location).norm(), 1e-4);
    EXPECT_FALSE(back[0].score.has_value());
    ASSERT_TRUE(back[1].score.has_value());
    EXPECT_NEAR(*back[1].score, 0.8765, 5e-5);
    EXPECT_EQ(back[1].type, "Pedestrian");

    // No temporary is left beside the file.
    EXPECT_EQ(std::distance(fs::directory_iterator(dir / "out"), fs::directory_iterator()), 1);

    labels[1].type = "Person sitting";
    EXPECT_THROW(WriteKittiLabels(path, labels), std::invalid_argument);
    labels[1].type = "Pedestrian";
    labels[1].location.x() = std::nan("");
    EXPECT_THROW(WriteKittiLabels(path, labels), std::invalid_argument);
    EXPECT_EQ(ReadKittiLabels(path).size(), 2u);  // the earlier file is untouched
}

// ------------------------------------------------------------------------------- difficulty

KittiDifficulty DifficultyOf(double height, int occlusion, double truncation,
                             const char* type = "Car") {
    KittiLabel label;
    label.type = type;
    label.bbox = {300.0, 100.0, 400.0, 100.0 + height};
    label.occlusion = occlusion;
    label.truncation = truncation;
    return ComputeKittiDifficulty(label);
}

TEST(KittiDifficulty, BoundariesOfTheOfficialRules) {
    using D = KittiDifficulty;
    // Height: the devkit ignores height <= MIN_HEIGHT, so 40 px is not Easy and 25 px is nothing.
    EXPECT_EQ(DifficultyOf(40.01, 0, 0.0), D::kEasy);
    EXPECT_EQ(DifficultyOf(40.0, 0, 0.0), D::kModerate);
    EXPECT_EQ(DifficultyOf(25.01, 0, 0.0), D::kModerate);
    EXPECT_EQ(DifficultyOf(25.0, 0, 0.0), D::kNone);
    // Occlusion 0 / 1 / 2 / 3.
    EXPECT_EQ(DifficultyOf(50.0, 0, 0.0), D::kEasy);
    EXPECT_EQ(DifficultyOf(50.0, 1, 0.0), D::kModerate);
    EXPECT_EQ(DifficultyOf(50.0, 2, 0.0), D::kHard);
    EXPECT_EQ(DifficultyOf(50.0, 3, 0.0), D::kNone);
    // Truncation limits are inclusive (values as parsed from a label file).
    EXPECT_EQ(DifficultyOf(50.0, 0, 0.15), D::kEasy);
    EXPECT_EQ(DifficultyOf(50.0, 0, 0.16), D::kModerate);
    EXPECT_EQ(DifficultyOf(50.0, 0, 0.30), D::kModerate);
    EXPECT_EQ(DifficultyOf(50.0, 0, 0.31), D::kHard);
    EXPECT_EQ(DifficultyOf(50.0, 0, 0.50), D::kHard);
    EXPECT_EQ(DifficultyOf(50.0, 0, 0.51), D::kNone);
    // Combinations take the hardest constraint.
    EXPECT_EQ(DifficultyOf(30.0, 0, 0.0), D::kModerate);
    EXPECT_EQ(DifficultyOf(30.0, 2, 0.1), D::kHard);
    // DontCare regions have no difficulty.
    EXPECT_EQ(DifficultyOf(50.0, -1, -1.0, "DontCare"), D::kNone);
}

// -------------------------------------------------------------------------------------- PNG

TEST(KittiPng, SizeFromTheIhdrHeader) {
    const auto dir = testing::ScratchDir("kitti_png");
    WriteBytes(dir / "tiny.png", kTinyPng);
    EXPECT_EQ(ReadPngSize((dir / "tiny.png").string()), std::make_pair(3, 2));

    // JPEG start-of-image bytes.
    WriteBytes(dir / "photo.png", {0xff, 0xd8, 0xff, 0xe0, 0x00, 0x10, 'J', 'F', 'I', 'F', 0, 1});
    std::string message = DatasetErrorOf([&] { ReadPngSize((dir / "photo.png").string()); });
    EXPECT_TRUE(Has(message, "photo.png: not a PNG file")) << message;

    WriteBytes(dir / "short.png",
               std::vector<unsigned char>(kTinyPng.begin(), kTinyPng.begin() + 20));
    message = DatasetErrorOf([&] { ReadPngSize((dir / "short.png").string()); });
    EXPECT_TRUE(Has(message, "truncated")) << message;

    std::vector<unsigned char> no_ihdr = kTinyPng;
    const char kIdat[4] = {'I', 'D', 'A', 'T'};
    std::copy(kIdat, kIdat + 4, no_ihdr.begin() + 12);
    WriteBytes(dir / "no_ihdr.png", no_ihdr);
    message = DatasetErrorOf([&] { ReadPngSize((dir / "no_ihdr.png").string()); });
    EXPECT_TRUE(Has(message, "does not start with an IHDR chunk")) << message;

    std::vector<unsigned char> zero = kTinyPng;
    zero[19] = 0;
    WriteBytes(dir / "zero.png", zero);
    message = DatasetErrorOf([&] { ReadPngSize((dir / "zero.png").string()); });
    EXPECT_TRUE(Has(message, "invalid size 0x2")) << message;

    message = DatasetErrorOf([&] { ReadPngSize((dir / "absent.png").string()); });
    EXPECT_TRUE(Has(message, "absent.png: image is missing")) << message;
}

// ------------------------------------------------------------------------ dataset (hand-made)

// A KITTI tree with frames 000000 (a car with 2 points inside, a DontCare, a pedestrian) and
// 000001 (no objects), plus a stray file that is not a frame.
fs::path MakeTree(const std::string& name, const std::string& split = "training",
                  bool labels = true) {
    const fs::path root = testing::ScratchDir(name);
    const fs::path dir = root / split;
    for (const char* folder : {"velodyne", "calib", "image_2"})
        fs::create_directories(dir / folder);
    if (labels) fs::create_directories(dir / "label_2");
    for (const char* id : {"000001", "000000"}) {
        WriteText(dir / "calib" / (std::string(id) + ".txt"), kSimpleCalib);
        WriteBytes(dir / "image_2" / (std::string(id) + ".png"), kTinyPng);
    }
    Points points(3, 4);
    points << 9.7, 10.0, 0.0, 20.0,  //
        -1.9, -2.0, 0.0, 5.0,        //
        -0.95, -1.0, 0.0, 1.0;
    WriteFloatPointFile((dir / "velodyne" / "000000.bin").string(), 4, points,
                        {0.1f, 0.2f, 0.3f, 0.4f});
    WriteFloatPointFile((dir / "velodyne" / "000001.bin").string(), 4, Points(3, 0), {});
    WriteText(dir / "velodyne" / "README.txt", "not a frame");
    if (labels) {
        WriteText(dir / "label_2" / "000000.txt",
                  "Car 0.00 0 -1.50 500.00 150.00 600.00 200.00 1.50 1.60 4.00 2.00 1.50 10.00 "
                  "-1.5707963267948966\n"
                  "DontCare -1 -1 -10 10.00 20.00 30.00 40.00 -1 -1 -1 -1000 -1000 -1000 -10\n"
                  "Pedestrian 0.20 1 0.10 100.00 100.00 120.00 130.00 1.80 0.60 0.90 -3.00 1.60 "
                  "15.00 0.00\n");
        WriteText(dir / "label_2" / "000001.txt", "");
    }
    return root;
}

TEST(KittiDataset, LoadsAHandMadeTree) {
    const fs::path root = MakeTree("kitti_tree");
    const KittiDataset dataset(root.string(), DatasetOptions{});
    EXPECT_EQ(dataset.Name(), "kitti");
    EXPECT_EQ(dataset.SceneNames(), std::vector<std::string>{"training"});
    ASSERT_EQ(dataset.NumFrames(), 2u);
    EXPECT_EQ(dataset.FrameIds(), (std::vector<std::string>{"000000", "000001"}));

    const Frame frame = dataset.LoadFrame(0);
    EXPECT_EQ(frame.dataset, "kitti");
    EXPECT_EQ(frame.scene, "training");
    EXPECT_EQ(frame.token, "000000");
    EXPECT_EQ(frame.lidar_path, (root / "training" / "velodyne" / "000000.bin").string());
    EXPECT_EQ(frame.points.cols(), 4);
    EXPECT_EQ(frame.intensity, (std::vector<float>{0.1f, 0.2f, 0.3f, 0.4f}));
    ASSERT_EQ(frame.cameras.size(), 1u);
    EXPECT_EQ(frame.cameras[0].name, "image_2");
    EXPECT_EQ(frame.cameras[0].token, "000000");
    EXPECT_EQ(frame.cameras[0].camera.width, 3);
    EXPECT_EQ(frame.cameras[0].camera.height, 2);
    EXPECT_EQ(frame.cameras[0].image_path, (root / "training" / "image_2" / "000000.png").string());

    // DontCare is not an object; tokens keep the line index.
    ASSERT_EQ(frame.annotations.size(), 2u);
    const Annotation& car = frame.annotations[0];
    EXPECT_EQ(car.token, "000000_0");
    EXPECT_EQ(car.category, "Car");
    EXPECT_EQ(car.detection_class, "car");
    EXPECT_LT((car.box.center - Eigen::Vector3d(9.7, -1.9, -0.95)).norm(), 1e-9);
    EXPECT_NEAR(car.box.yaw, 0.0, 1e-12);
    EXPECT_EQ(car.box_global.center, car.box.center);
    EXPECT_EQ(car.num_lidar_pts, 2);
    EXPECT_EQ(car.difficulty, KittiDifficulty::kEasy);
    EXPECT_EQ(car.bbox2d.x2, 600.0);
    EXPECT_EQ(car.alpha, -1.5);
    const Annotation& pedestrian = frame.annotations[1];
    EXPECT_EQ(pedestrian.token, "000000_2");
    EXPECT_EQ(pedestrian.detection_class, "pedestrian");
    EXPECT_EQ(pedestrian.occlusion, 1);
    EXPECT_EQ(pedestrian.truncation, 0.2);
    EXPECT_EQ(pedestrian.num_lidar_pts, 0);
    EXPECT_EQ(pedestrian.difficulty, KittiDifficulty::kModerate);

    const Frame no_points = dataset.LoadFrame(0, false);
    EXPECT_EQ(no_points.points.cols(), 0);
    EXPECT_TRUE(no_points.intensity.empty());
    ASSERT_EQ(no_points.annotations.size(), 2u);
    EXPECT_EQ(no_points.annotations[0].num_lidar_pts, -1);

    const Frame empty = dataset.LoadFrame(1);
    EXPECT_EQ(empty.points.cols(), 0);
    EXPECT_TRUE(empty.annotations.empty());
    EXPECT_THROW(dataset.LoadFrame(2), std::out_of_range);
}

TEST(KittiDataset, AppliesTheFilter) {
    const fs::path root = MakeTree("kitti_tree_filter");
    DatasetOptions options;
    options.filter.classes = {"car"};
    EXPECT_EQ(KittiDataset(root.string(), options).LoadFrame(0).annotations.size(), 1u);

    // A point-count filter counts even when the caller does not want the points back.
    options.filter.classes.clear();
    options.filter.min_lidar_points = 1;
    const Frame frame = KittiDataset(root.string(), options).LoadFrame(0, false);
    EXPECT_EQ(frame.points.cols(), 0);
    ASSERT_EQ(frame.annotations.size(), 1u);
    EXPECT_EQ(frame.annotations[0].category, "Car");
    EXPECT_EQ(frame.annotations[0].num_lidar_pts, 2);

    options.filter.min_lidar_points = 0;
    options.filter.max_distance = 12.0;  // the pedestrian is ~15 m away
    EXPECT_EQ(KittiDataset(root.string(), options).LoadFrame(0).annotations.size(), 1u);
}

TEST(KittiDataset, MissingFilesAndFolders) {
    const fs::path root = MakeTree("kitti_tree_missing");
    const KittiDataset dataset(root.string(), DatasetOptions{});
    const fs::path dir = root / "training";

    fs::remove(dir / "label_2" / "000001.txt");
    std::string message = DatasetErrorOf([&] { dataset.LoadFrame(1); });
    EXPECT_TRUE(Has(message, (dir / "label_2" / "000001.txt").string() + ": label file is missing"))
        << message;

    fs::remove(dir / "image_2" / "000000.png");
    message = DatasetErrorOf([&] { dataset.LoadFrame(0); });
    EXPECT_TRUE(Has(message, (dir / "image_2" / "000000.png").string() + ": image is missing"))
        << message;

    fs::remove(dir / "calib" / "000000.txt");
    message = DatasetErrorOf([&] { dataset.LoadFrame(0); });
    EXPECT_TRUE(Has(message, (dir / "calib" / "000000.txt").string() + ": calib file is missing"))
        << message;

    message = DatasetErrorOf([&] {
        DatasetOptions options;
        options.split = "testing";
        KittiDataset(root.string(), options);
    });
    EXPECT_TRUE(Has(message, (root / "testing").string() + ": KITTI split folder is missing"))
        << message;

    message = DatasetErrorOf([&] { KittiDataset((root / "nowhere").string(), DatasetOptions{}); });
    EXPECT_TRUE(Has(message, "KITTI split folder is missing")) << message;

    fs::remove_all(dir / "label_2");
    message = DatasetErrorOf([&] { KittiDataset(root.string(), DatasetOptions{}); });
    EXPECT_TRUE(Has(message, "label_2: KITTI folder is missing")) << message;
}

TEST(KittiDataset, TestingSplitHasNoLabels) {
    const fs::path root = MakeTree("kitti_tree_testing", "testing", false);
    DatasetOptions options;
    options.split = "testing";
    const KittiDataset dataset(root.string(), options);
    EXPECT_EQ(dataset.SceneNames(), std::vector<std::string>{"testing"});
    ASSERT_EQ(dataset.NumFrames(), 2u);
    const Frame frame = dataset.LoadFrame(0);
    EXPECT_EQ(frame.scene, "testing");
    EXPECT_EQ(frame.points.cols(), 4);
    EXPECT_TRUE(frame.annotations.empty());
}

// ------------------------------------------------------------------------- real KITTI frames

fs::path RealRoot() { return testing::SharedDir() / "data" / "kitti"; }

TEST(KittiReal, TwelveFramesWithImageSizesFromPng) {
    FRUSTUM3D_REQUIRE_SHARED("data/kitti");
    const KittiDataset dataset(RealRoot().string(), DatasetOptions{});
    EXPECT_EQ(dataset.FrameIds(), (std::vector<std::string>{
                                      "000000", "000001", "000002", "000003", "000004", "000021",
                                      "000076", "000114", "000134", "000142", "000217", "007347"}));
    std::map<std::string, int> types;
    for (size_t i = 0; i < dataset.NumFrames(); ++i) {
        const Frame frame = dataset.LoadFrame(i);
        ASSERT_EQ(frame.cameras.size(), 1u);
        const PinholeCamera& camera = frame.cameras[0].camera;
        // KITTI images are 1224-1242 x 370-376 depending on the drive's rectification.
        EXPECT_GE(camera.width, 1224) << frame.token;
        EXPECT_LE(camera.width, 1242) << frame.token;
        EXPECT_GE(camera.height, 370) << frame.token;
        EXPECT_LE(camera.height, 376) << frame.token;
        EXPECT_EQ(std::make_pair(camera.width, camera.height),
                  ReadPngSize(frame.cameras[0].image_path));
        EXPECT_NO_THROW(ValidateCamera(camera, frame.token.c_str()));
        EXPECT_EQ(uintmax_t(frame.points.cols()) * 16u, fs::file_size(frame.lidar_path));
        EXPECT_EQ(frame.intensity.size(), size_t(frame.points.cols()));
        for (const auto& annotation : frame.annotations) ++types[annotation.category];
    }
    // Exact sizes of two frames (read with an independent tool).
    EXPECT_EQ(dataset.LoadFrame(0, false).cameras[0].camera.width, 1224);
    EXPECT_EQ(dataset.LoadFrame(1, false).cameras[0].camera.width, 1242);
    EXPECT_EQ(dataset.LoadFrame(1, false).cameras[0].camera.height, 375);
    // The counts ../shared/data/README.md gives (DontCare is not an annotation).
    EXPECT_EQ(types, (std::map<std::string, int>{{"Car", 38},
                                                 {"Cyclist", 13},
                                                 {"Misc", 1},
                                                 {"Pedestrian", 23},
                                                 {"Truck", 1},
                                                 {"Van", 4}}));
}

TEST(KittiReal, LabelBoxLabelRoundTrip) {
    FRUSTUM3D_REQUIRE_SHARED("data/kitti");
    const fs::path training = RealRoot() / "training";
    const KittiDataset dataset(RealRoot().string(), DatasetOptions{});
    double worst_location = 0.0, worst_ry = 0.0, worst_size = 0.0;
    int count = 0, dont_care = 0;
    for (const std::string& id : dataset.FrameIds()) {
        const KittiCalib calib = ReadKittiCalib((training / "calib" / (id + ".txt")).string());
        for (const KittiLabel& label :
             ReadKittiLabels((training / "label_2" / (id + ".txt")).string())) {
            if (label.type == "DontCare") {
                ++dont_care;
                continue;
            }
            KittiLabel back;
            LidarBoxToKittiLabel(KittiLabelToLidarBox(label, calib), calib, &back);
            worst_location =
                std::max(worst_location, (back.location - label.location).cwiseAbs().maxCoeff());
            worst_ry = std::max(worst_ry, HeadingDifference(back.rotation_y, label.rotation_y));
            worst_size = std::max({worst_size, std::abs(back.h - label.h),
                                   std::abs(back.w - label.w), std::abs(back.l - label.l)});
            ++count;
        }
    }
    std::printf(
        "[ kitti    ] round trip of %d labels: max |d location| %.3g m, max |d ry| %.3g rad\n",
        count, worst_location, worst_ry);
    EXPECT_EQ(count, 80);
    EXPECT_EQ(dont_care, 22);
    EXPECT_LT(worst_location, 1e-9);
    EXPECT_LT(worst_ry, 1e-9);
    EXPECT_EQ(worst_size, 0.0);
}

TEST(KittiReal, CarsContainLidarPoints) {
    FRUSTUM3D_REQUIRE_SHARED("data/kitti");
    const KittiDataset dataset(RealRoot().string(), DatasetOptions{});
    int cars = 0, with_points = 0;
    for (size_t i = 0; i < dataset.NumFrames(); ++i) {
        const Frame frame = dataset.LoadFrame(i);
        for (const auto& annotation : frame.annotations) {
            if (annotation.category != "Car") continue;
            EXPECT_EQ(annotation.num_lidar_pts, CountPointsInBox(frame.points, annotation.box));
            ++cars;
            with_points += annotation.num_lidar_pts > 0 ? 1 : 0;
        }
    }
    const double fraction = double(with_points) / double(cars);
    std::printf("[ kitti    ] %d of %d Car boxes (%.1f %%) hold at least one LiDAR point\n",
                with_points, cars, 100.0 * fraction);
    EXPECT_EQ(cars, 38);
    EXPECT_GE(fraction, 0.95);
}

TEST(KittiReal, ProjectedBoxesMatchThe2DLabels) {
    FRUSTUM3D_REQUIRE_SHARED("data/kitti");
    const KittiDataset dataset(RealRoot().string(), DatasetOptions{});
    std::vector<double> ious;
    for (size_t i = 0; i < dataset.NumFrames(); ++i) {
        const Frame frame = dataset.LoadFrame(i, false);
        const PinholeCamera& camera = frame.cameras[0].camera;
        for (const auto& annotation : frame.annotations) {
            if (annotation.category != "Car" || annotation.occlusion != 0 ||
                annotation.truncation != 0.0) {
                continue;
            }
            const auto projected = ProjectBoxToImage(annotation.box, camera);
            ASSERT_TRUE(projected.has_value()) << annotation.token;
            const double iou = Iou2D(*projected, annotation.bbox2d);
            EXPECT_GE(iou, 0.7) << annotation.token;
            ious.push_back(iou);
        }
    }
    ASSERT_EQ(ious.size(), 14u);
    std::sort(ious.begin(), ious.end());
    const double median = 0.5 * (ious[ious.size() / 2 - 1] + ious[ious.size() / 2]);
    std::printf(
        "[ kitti    ] 2D IoU of %zu unoccluded, untruncated cars: min %.3f, median %.3f, "
        "max %.3f\n",
        ious.size(), ious.front(), median, ious.back());
}

}  // namespace
}  // namespace frustum3d
