#include "testing_support.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <random>
#include <vector>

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

Points ReadScanXyz(const std::filesystem::path& path, int floats_per_point) {
    std::ifstream in(path, std::ios::binary);
    std::vector<float> raw(std::filesystem::file_size(path) / sizeof(float));
    in.read(reinterpret_cast<char*>(raw.data()), std::streamsize(raw.size() * sizeof(float)));
    if (!in.good()) {
        ADD_FAILURE() << "cannot read " << path;
        return Points(3, 0);
    }
    const auto stride = size_t(floats_per_point);
    Points points(3, Eigen::Index(raw.size() / stride));
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
        const size_t first = size_t(i) * stride;
        points.col(i) = Eigen::Vector3f(raw[first], raw[first + 1], raw[first + 2]);
    }
    return points;
}

}  // namespace frustum3d::testing
