#include "frustum3d/core/geometry/camera.hpp"

#include <stdexcept>
#include <string>

namespace frustum3d {

void ValidateCamera(const PinholeCamera& camera, const char* what) {
    const std::string name = what != nullptr ? what : "camera";
    if (camera.width <= 0 || camera.height <= 0) {
        throw std::invalid_argument(name + ": image size " + std::to_string(camera.width) + "x" +
                                    std::to_string(camera.height) + " is not positive");
    }
    if (!camera.K.allFinite() || std::abs(camera.K.determinant()) < 1e-9 || camera.K(2, 2) == 0.0) {
        throw std::invalid_argument(name + ": intrinsic matrix K is singular or not finite");
    }
    // Focal lengths and principal points of real cameras are pixels, thousands at most; values
    // past this bound project every point to infinity (NaN boxes), so they are refused.
    if (camera.K.cwiseAbs().maxCoeff() > kMaxIntrinsic) {
        throw std::invalid_argument(name + ": intrinsic matrix K has an entry beyond " +
                                    std::to_string(int(kMaxIntrinsic)) + " px");
    }
    if (!camera.T_cam_lidar.matrix().allFinite() ||
        std::abs(camera.T_cam_lidar.linear().determinant()) < 1e-9) {
        throw std::invalid_argument(name + ": T_cam_lidar is singular or not finite");
    }
}

}  // namespace frustum3d
