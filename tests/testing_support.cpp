#include "testing_support.hpp"

#include <cstdlib>

namespace frustum3d::testing {

std::filesystem::path SharedDir() {
    if (const char* env = std::getenv("FRUSTUM3D_SHARED_DIR"); env != nullptr && *env != '\0') {
        return env;
    }
    return FRUSTUM3D_SHARED_DIR;
}

std::filesystem::path ScratchDir(const std::string& name) {
    const auto dir = std::filesystem::path(FRUSTUM3D_BINARY_DIR) / "test_scratch" / name;
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

}  // namespace frustum3d::testing
