#pragma once
// Helpers every test folder may use (core and up): where ../shared is and a skip when it is
// absent, scratch folders and whole files, a forward camera, smooth regression data.
// io_support.hpp and cli_support.hpp add what needs io or the frustum3d binary.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "frustum3d/core/base/types.hpp"
#include "frustum3d/core/geometry/camera.hpp"

namespace frustum3d::testing {

/// ../shared beside the source tree (FRUSTUM3D_SHARED_DIR overrides it from the environment).
std::filesystem::path SharedDir();

/// A pinhole camera at `centre` (LiDAR frame) looking along LiDAR +x turned by `yaw` about LiDAR z,
/// with image x right (= LiDAR -y) and y down (= LiDAR -z), focal length `focal` [px] and the
/// principal point at the image centre.
PinholeCamera ForwardCamera(double focal = 1000.0, int width = 1600, int height = 900,
                            const Eigen::Vector3d& centre = Eigen::Vector3d::Zero(),
                            double yaw = 0.0);

/// n rows of 3 features uniform in [-2, 2] and the smooth target cos(x0) + 0.3 x1 x2, seeded.
void SmoothRegressionData(int n, uint64_t seed, Eigen::MatrixXd* X, Eigen::VectorXd* y);

/// A fresh empty directory under the build tree for one test's files.
std::filesystem::path ScratchDir(const std::string& name);

/// Writes `text` to `path` (binary, truncating).
void WriteText(const std::filesystem::path& path, const std::string& text);

/// The whole content of `path` (empty when it cannot be read).
std::string ReadText(const std::filesystem::path& path);

/// The xyz of a raw LiDAR scan of float32 records, `floats_per_point` floats each (KITTI's .bin 4,
/// nuScenes' .pcd.bin 5): core's tests on real scans, without io's reader. A file that cannot be
/// read whole fails the test and gives no points.
Points ReadScanXyz(const std::filesystem::path& path, int floats_per_point);

}  // namespace frustum3d::testing

/// Skips the current test with a clear message when a ../shared dataset is missing.
#define FRUSTUM3D_REQUIRE_SHARED(relative)                                                \
    do {                                                                                  \
        const auto shared_path__ = ::frustum3d::testing::SharedDir() / (relative);        \
        if (!std::filesystem::exists(shared_path__)) {                                    \
            GTEST_SKIP() << "real-data test skipped: " << shared_path__.string()          \
                         << " is absent (it exists in CI; see ../shared/data/README.md)"; \
        }                                                                                 \
    } while (0)
