#pragma once
// A tiny, deterministic nuScenes-schema dataset written on demand, so that the demo and the tests
// have real-looking input without a download.

#include <cstdint>
#include <string>
#include <vector>

#include "frustum3d/io/option_table.hpp"

namespace frustum3d {

struct TinyFixtureOptions {
    uint64_t seed = 1;                  ///< object placement, sizes and point jitter
    std::string version = "v1.0-tiny";  ///< version folder name
    int num_scenes = 2;                 ///< scenes, each in its own log
    int samples_per_scene = 3;          ///< keyframes per scene, 0.5 s apart
};

/// Writes DATAROOT/VERSION/ with all 13 tables (scene, sample, sample_data, ego_pose,
/// calibrated_sensor, sensor, sample_annotation, instance, category, attribute, visibility, log,
/// map) plus splits.json ({"tiny_train": [first scene], "tiny_val": [the others]}), and
/// DATAROOT/samples/LIDAR_TOP/*.pcd.bin. The rig is nuScenes': LIDAR_TOP 1.84 m up (x right,
/// y forward), six 1600x900 cameras with nuScenes-like intrinsics and extrinsics (image files are
/// not written). The ego drives along global +x at 5 m/s; cars, a truck and pedestrians stand or
/// move around it. Points lie on the box faces that face the LiDAR and on a ground plane, and every
/// num_lidar_pts is CountPointsInBox of the written cloud in the LiDAR frame. Visibility is "4".
/// Files are written through a temporary name and a rename. The same options give the same bytes.
/// Throws DatasetError when a file cannot be written, std::invalid_argument for bad options.
void WriteTinyNuScenesFixture(const std::string& dataroot, const TinyFixtureOptions& options = {});

/// `fixture`'s options (option_table.hpp): --out and --seed.
std::vector<OptionSpec> FixtureOptionTable();
TinyFixtureOptions FixtureOptionsOf(const OptionValues& values);

}  // namespace frustum3d
