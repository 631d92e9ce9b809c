#include "testing_support.hpp"

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <random>

namespace frustum3d::testing {

std::filesystem::path SharedDir() {
    if (const char* env = std::getenv("FRUSTUM3D_SHARED_DIR"); env != nullptr && *env != '\0') {
        return env;
    }
    return FRUSTUM3D_SHARED_DIR;
}

void SmoothRegressionData(int n, uint64_t seed, Eigen::MatrixXd* X, Eigen::VectorXd* y) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-2.0, 2.0);
    X->resize(n, 3);
    y->resize(n);
    for (int i = 0; i < n; ++i) {
        for (int j = 0; j < 3; ++j) (*X)(i, j) = u(rng);
        (*y)[i] = std::cos((*X)(i, 0)) + 0.3 * (*X)(i, 1) * (*X)(i, 2);
    }
}

PinholeCamera ForwardCamera(double focal, int width, int height, const Eigen::Vector3d& centre,
                            double yaw) {
    PinholeCamera camera;
    camera.K << focal, 0, 0.5 * width, 0, focal, 0.5 * height, 0, 0, 1;
    camera.width = width;
    camera.height = height;
    Eigen::Matrix3d R_cam_lidar;
    R_cam_lidar << 0, -1, 0, 0, 0, -1, 1, 0, 0;
    R_cam_lidar =
        R_cam_lidar * Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    camera.T_cam_lidar = Transform::Identity();
    camera.T_cam_lidar.linear() = R_cam_lidar;
    camera.T_cam_lidar.translation() = -R_cam_lidar * centre;
    return camera;
}

CliRun RunCli(const std::string& arguments) {
    const std::string command =
        std::string(FRUSTUM3D_BINARY_DIR) + "/frustum3d " + arguments + " 2>&1";
    CliRun run;
    FILE* pipe = popen(command.c_str(), "r");
    if (pipe == nullptr) return run;
    char buffer[4096];
    for (size_t n; (n = fread(buffer, 1, sizeof buffer, pipe)) > 0;) run.output.append(buffer, n);
    const int status = pclose(pipe);
    run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return run;
}

std::filesystem::path ScratchDir(const std::string& name) {
    const auto dir = std::filesystem::path(FRUSTUM3D_BINARY_DIR) / "test_scratch" / name;
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

void WriteText(const std::filesystem::path& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << text;
}

std::string ReadText(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace frustum3d::testing
