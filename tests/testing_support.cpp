#include "testing_support.hpp"

#include <cstdlib>

namespace frustum3d::testing {

std::filesystem::path SharedDir() {
    if (const char* env = std::getenv("FRUSTUM3D_SHARED_DIR"); env != nullptr && *env != '\0') {
        return env;
    }
    return FRUSTUM3D_SHARED_DIR;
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

}  // namespace frustum3d::testing
