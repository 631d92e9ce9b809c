// The frustum3d command line, end to end: fixture -> info (text and JSON), --help, bad input.

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "testing_support.hpp"

namespace {

namespace fs = std::filesystem;

struct Result {
    int exit_code = -1;
    std::string output;  // stdout and stderr
};

Result RunCli(const std::string& arguments) {
    const std::string command =
        std::string(FRUSTUM3D_BINARY_DIR) + "/frustum3d " + arguments + " 2>&1";
    Result result;
    FILE* pipe = popen(command.c_str(), "r");
    if (pipe == nullptr) return result;
    char buffer[4096];
    size_t n;
    while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) result.output.append(buffer, n);
    const int status = pclose(pipe);
    result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return result;
}

nlohmann::json ReadJson(const fs::path& path) {
    std::ifstream in(path);
    return nlohmann::json::parse(in);
}

TEST(Cli, HelpOnEveryCommand) {
    for (const char* command : {"", "info ", "fixture "}) {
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

}  // namespace
