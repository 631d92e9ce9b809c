// The fuzzers' reproducers (tests/fuzz/regressions/<target>/*) fed to their targets: each must be
// accepted or refused with a DatasetError, never crash or throw anything else.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <map>

#include "fuzz_targets.hpp"

namespace frustum3d {
namespace {

namespace fs = std::filesystem;

const std::map<std::string, std::function<void(const uint8_t*, size_t)>>& Targets() {
    static const std::map<std::string, std::function<void(const uint8_t*, size_t)>> targets = {
        {"class_map", fuzz::ClassMaps},
        {"coco_detections", fuzz::CocoDetectionFiles},
        {"darknet_cfg", fuzz::DarknetCfg},
        {"kitti_calib", fuzz::KittiCalib},
        {"kitti_labels", fuzz::KittiLabels},
        {"model_file", fuzz::ModelFiles},
        {"npy", fuzz::NpyArrays},
        {"nuscenes_submission", fuzz::NuScenesSubmissions},
        {"nuscenes_tables", fuzz::NuScenesTables},
        {"observation_store", fuzz::ObservationStores},
        {"points", fuzz::PointFiles},
    };
    return targets;
}

TEST(FuzzRegressions, EveryReproducerIsAcceptedOrRefusedCleanly) {
    const fs::path root = fs::path(FRUSTUM3D_FUZZ_DIR) / "regressions";
    int count = 0;
    for (const auto& entry : fs::directory_iterator(root)) {
        if (!entry.is_directory()) continue;
        const std::string target = entry.path().filename().string();
        ASSERT_TRUE(Targets().contains(target)) << "no fuzz target " << target;
        std::vector<fs::path> files;
        for (const auto& file : fs::directory_iterator(entry.path())) files.push_back(file.path());
        std::sort(files.begin(), files.end());
        for (const fs::path& file : files) {
            const std::string bytes = fuzz::ReadBytes(file);
            SCOPED_TRACE(file.string());
            EXPECT_NO_THROW(
                Targets().at(target)(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()));
            ++count;
        }
    }
    EXPECT_GT(count, 0);
}

}  // namespace
}  // namespace frustum3d
