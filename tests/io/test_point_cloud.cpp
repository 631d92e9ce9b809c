// Float point files (KITTI velodyne .bin, nuScenes .pcd.bin): round trips and every error path.

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "frustum3d/io/errors.hpp"
#include "frustum3d/io/point_cloud.hpp"
#include "io_support.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

namespace fs = std::filesystem;

void WriteRaw(const fs::path& path, const std::vector<float>& values, size_t extra_bytes = 0) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(values.data()),
              std::streamsize(values.size() * sizeof(float)));
    for (size_t i = 0; i < extra_bytes; ++i) out.put('\x7f');
}

std::vector<float> ReadRaw(const fs::path& path) {
    std::vector<float> values(fs::file_size(path) / sizeof(float));
    std::ifstream in(path, std::ios::binary);
    in.read(reinterpret_cast<char*>(values.data()), std::streamsize(values.size() * sizeof(float)));
    return values;
}

using testing::DatasetErrorOf;

bool Has(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

TEST(PointCloud, RoundTripFourFloats) {
    const auto dir = testing::ScratchDir("point_cloud_round_trip");
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> coord(-80.0f, 80.0f), refl(0.0f, 1.0f);
    Points points(3, 1000);
    std::vector<float> intensity(1000);
    for (int i = 0; i < 1000; ++i) {
        points.col(i) << coord(rng), coord(rng), coord(rng);
        intensity[size_t(i)] = refl(rng);
    }
    const std::string path = (dir / "cloud.bin").string();
    WriteFloatPointFile(path, 4, points, intensity);
    EXPECT_EQ(fs::file_size(path), 1000u * 16u);

    Points read;
    std::vector<float> read_intensity;
    ReadFloatPointFile(path, 4, &read, &read_intensity);
    ASSERT_EQ(read.cols(), 1000);
    EXPECT_EQ(read, points);  // bit-exact: float in, float out
    EXPECT_EQ(read_intensity, intensity);

    // The write went through a temporary and a rename: nothing else is left in the folder.
    EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
}

TEST(PointCloud, FiveFloatsLayoutZeroesExtraChannels) {
    const auto dir = testing::ScratchDir("point_cloud_five");
    Points points(3, 2);
    points << 1, 4, 2, 5, 3, 6;
    const std::string path = (dir / "cloud.pcd.bin").string();
    WriteFloatPointFile(path, 5, points, {0.5f, 0.25f});
    EXPECT_EQ(ReadRaw(path), (std::vector<float>{1, 2, 3, 0.5f, 0, 4, 5, 6, 0.25f, 0}));

    Points read;
    std::vector<float> intensity;
    ReadFloatPointFile(path, 5, &read, &intensity);
    EXPECT_EQ(read, points);
    EXPECT_EQ(intensity, (std::vector<float>{0.5f, 0.25f}));
}

TEST(PointCloud, ThreeFloatsAndNoIntensity) {
    const auto dir = testing::ScratchDir("point_cloud_three");
    const fs::path path = dir / "xyz.bin";
    WriteRaw(path, {1, 2, 3, 4, 5, 6});
    Points read;
    std::vector<float> intensity;
    ReadFloatPointFile(path.string(), 3, &read, &intensity);
    ASSERT_EQ(read.cols(), 2);
    EXPECT_EQ(read(2, 1), 6.0f);
    EXPECT_EQ(intensity, (std::vector<float>{0.0f, 0.0f}));

    // Writing without intensities gives zeros in the fourth channel.
    Points points(3, 1);
    points << 7, 8, 9;
    WriteFloatPointFile(path.string(), 4, points, {});
    EXPECT_EQ(ReadRaw(path), (std::vector<float>{7, 8, 9, 0}));
}

TEST(PointCloud, EmptyFileIsZeroPoints) {
    const auto dir = testing::ScratchDir("point_cloud_empty");
    const fs::path path = dir / "empty.bin";
    WriteRaw(path, {});
    Points read = Points::Ones(3, 5);
    std::vector<float> intensity(5, 1.0f);
    ReadFloatPointFile(path.string(), 4, &read, &intensity);
    EXPECT_EQ(read.cols(), 0);
    EXPECT_TRUE(intensity.empty());

    WriteFloatPointFile(path.string(), 4, Points(3, 0), {});
    EXPECT_EQ(fs::file_size(path), 0u);
}

TEST(PointCloud, OverwritesAnExistingFile) {
    const auto dir = testing::ScratchDir("point_cloud_overwrite");
    const fs::path path = dir / "cloud.bin";
    WriteRaw(path, std::vector<float>(400, 1.0f));
    Points points(3, 1);
    points << 1, 2, 3;
    WriteFloatPointFile(path.string(), 4, points, {9.0f});
    EXPECT_EQ(ReadRaw(path), (std::vector<float>{1, 2, 3, 9}));
}

TEST(PointCloud, TruncatedFileNamesSizeAndRecord) {
    const auto dir = testing::ScratchDir("point_cloud_truncated");
    const fs::path path = dir / "cut.bin";
    WriteRaw(path, {1, 2, 3, 4}, 1);  // one whole point and one stray byte
    Points read;
    std::vector<float> intensity;
    const std::string message =
        DatasetErrorOf([&] { ReadFloatPointFile(path.string(), 4, &read, &intensity); });
    EXPECT_TRUE(Has(message, path.string())) << message;
    EXPECT_TRUE(Has(message, "truncated: 17 bytes is not a whole number of 16-byte points"))
        << message;

    const std::string five =
        DatasetErrorOf([&] { ReadFloatPointFile(path.string(), 5, &read, &intensity); });
    EXPECT_TRUE(Has(five, "17 bytes is not a whole number of 20-byte points")) << five;
}

TEST(PointCloud, NonFiniteCoordinateNamesThePoint) {
    const auto dir = testing::ScratchDir("point_cloud_nan");
    const fs::path path = dir / "nan.bin";
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    WriteRaw(path, {1, 2, 3, 0, 4, 5, 6, 0, 7, nan, 9, 0});
    Points read;
    std::vector<float> intensity;
    std::string message =
        DatasetErrorOf([&] { ReadFloatPointFile(path.string(), 4, &read, &intensity); });
    EXPECT_TRUE(Has(message, path.string())) << message;
    EXPECT_TRUE(Has(message, "point 2 of 3 has a non-finite coordinate")) << message;
    EXPECT_EQ(read.cols(), 0);  // no half-filled output

    WriteRaw(path, {1, 2, -inf, 0});
    message = DatasetErrorOf([&] { ReadFloatPointFile(path.string(), 4, &read, &intensity); });
    EXPECT_TRUE(Has(message, "point 0 of 1")) << message;
}

TEST(PointCloud, MissingFileAndFolder) {
    const auto dir = testing::ScratchDir("point_cloud_missing");
    Points read;
    std::vector<float> intensity;
    const std::string missing = (dir / "nope.bin").string();
    std::string message =
        DatasetErrorOf([&] { ReadFloatPointFile(missing, 4, &read, &intensity); });
    EXPECT_TRUE(Has(message, missing)) << message;
    EXPECT_TRUE(Has(message, "missing")) << message;

    message = DatasetErrorOf([&] { ReadFloatPointFile(dir.string(), 4, &read, &intensity); });
    EXPECT_TRUE(Has(message, "not a regular file")) << message;
}

TEST(PointCloud, BadArguments) {
    const auto dir = testing::ScratchDir("point_cloud_arguments");
    Points points = Points::Zero(3, 2);
    EXPECT_THROW(WriteFloatPointFile((dir / "a.bin").string(), 4, points, {1.0f}),
                 std::invalid_argument);
    EXPECT_THROW(WriteFloatPointFile((dir / "a.bin").string(), 2, points, {}),
                 std::invalid_argument);
    std::vector<float> intensity;
    EXPECT_THROW(ReadFloatPointFile((dir / "a.bin").string(), 0, &points, &intensity),
                 std::invalid_argument);
    EXPECT_FALSE(fs::exists(dir / "a.bin"));
}

}  // namespace
}  // namespace frustum3d
