// The explicit limits of the parsers that allocate from a size they read (issue 16, "Limits"): a
// file above its limit is refused with a message naming the file and the limit before anything is
// allocated. The large files are sparse (resize_file), so the tests neither write nor read them.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "frustum3d/datasets/fixture.hpp"
#include "frustum3d/datasets/kitti.hpp"
#include "frustum3d/datasets/nuscenes.hpp"
#include "frustum3d/detectors2d/yolo.hpp"
#include "frustum3d/io/files.hpp"
#include "frustum3d/io/model_file.hpp"
#include "frustum3d/io/nuscenes_submission.hpp"
#include "frustum3d/io/observation_store.hpp"
#include "frustum3d/io/point_cloud.hpp"
#include "frustum3d/proposals/detection_files.hpp"
#include "io_support.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

namespace fs = std::filesystem;

// A sparse file of `bytes` zeros.
fs::path SparseFile(const fs::path& path, uintmax_t bytes) {
    fs::create_directories(path.parent_path());
    std::ofstream(path, std::ios::binary).put('\0');
    fs::resize_file(path, bytes);
    return path;
}

void ExpectLimitError(const std::string& message, const fs::path& file, const char* limit) {
    EXPECT_NE(message.find(file.string()), std::string::npos) << message;
    EXPECT_NE(message.find("larger than the limit"), std::string::npos) << message;
    EXPECT_NE(message.find(limit), std::string::npos) << message;
}

TEST(InputLimits, PointFileOf2GiBIsRefused) {
    const auto dir = testing::ScratchDir("limits_points");
    for (const uintmax_t bytes : {uintmax_t(2) << 30, uintmax_t(kMaxPointFileBytes) + 16}) {
        const fs::path file = SparseFile(dir / "000000.bin", bytes);
        Points points;
        std::vector<float> intensity;
        ExpectLimitError(testing::DatasetErrorOf(
                             [&] { ReadFloatPointFile(file.string(), 4, &points, &intensity); }),
                         file, "kMaxPointFileBytes");
        EXPECT_EQ(points.cols(), 0);
    }
}

TEST(InputLimits, PointsBelowTheLimitAreRead) {
    const std::vector<char> zeros(size_t(1) << 20, '\0');
    Points points;
    ParseFloatPoints(zeros.data(), zeros.size(), 4, "zeros.bin", &points, nullptr);
    EXPECT_EQ(points.cols(), Eigen::Index(zeros.size() / 16));
}

TEST(InputLimits, NuScenesTableAboveTheLimitIsRefused) {
    const auto root = testing::ScratchDir("limits_tables");
    WriteTinyNuScenesFixture(root.string());
    const fs::path table = root / "v1.0-tiny" / "sample_annotation.json";
    SparseFile(table, uintmax_t(kMaxNuScenesTableBytes) + 1);
    DatasetOptions options;
    options.version = "v1.0-tiny";
    ExpectLimitError(
        testing::DatasetErrorOf([&] { NuScenesDataset dataset(root.string(), options); }), table,
        "kMaxNuScenesTableBytes");
}

TEST(InputLimits, FilesAboveTheirLimitsAreRefused) {
    const auto dir = testing::ScratchDir("limits_files");
    struct Case {
        const char* file;
        size_t limit;
        const char* limit_name;
        std::function<void(const std::string&)> read;
    };
    const Case cases[] = {
        {"model.json", kMaxModelFileBytes, "kMaxModelFileBytes",
         [](const std::string& path) { LoadModel(path); }},
        {"det.json", kMaxCocoDetectionsBytes, "kMaxCocoDetectionsBytes",
         [](const std::string& path) { ReadCocoDetections(path); }},
        {"label.txt", kMaxKittiTextBytes, "kMaxKittiTextBytes",
         [](const std::string& path) { ReadKittiLabels(path); }},
        {"calib.txt", kMaxKittiTextBytes, "kMaxKittiTextBytes",
         [](const std::string& path) { ReadKittiCalib(path); }},
        {"any.bin", kMaxReadFileBytes, "kMaxReadFileBytes",
         [](const std::string& path) { ReadFile(path); }},
        {"results.json", kMaxSubmissionBytes, "kMaxSubmissionBytes",
         [](const std::string& path) { ReadNuScenesSubmission(path); }},
        {"store/index.json", kMaxStoreIndexBytes, "kMaxStoreIndexBytes",
         [](const std::string& path) { ReadObservationStore(fs::path(path).parent_path()); }},
    };
    for (const Case& c : cases) {
        const fs::path file = SparseFile(dir / c.file, uintmax_t(c.limit) + 1);
        ExpectLimitError(testing::DatasetErrorOf([&] { c.read(file.string()); }), file,
                         c.limit_name);
    }
}

TEST(InputLimits, DarknetInputSizeIsBounded) {
    EXPECT_EQ(ParseDarknetNet("[net]\nwidth=4096\nheight=32\n", "a.cfg").width, 4096);
    for (const char* cfg : {"[net]\nwidth=4128\n", "[net]\nheight=0\n", "[net]\nwidth=-32\n",
                            "[net]\nheight=99999999999\n"}) {
        const std::string message =
            testing::DatasetErrorOf([&] { ParseDarknetNet(cfg, "yolo.cfg"); });
        EXPECT_NE(message.find("yolo.cfg: [net] "), std::string::npos) << cfg << message;
    }
}

}  // namespace
}  // namespace frustum3d
