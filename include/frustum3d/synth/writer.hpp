#pragma once
// The simulator's dataset writer: scenes of keyframe samples in the nuScenes v1.0 schema (all 13
// tables plus splits.json), LIDAR_TOP sweeps (.pcd.bin, float32 x y z intensity ring) and six
// camera images (8-bit palette PNG) per sample. The same options give byte-identical files.

#include <cstdint>
#include <string>
#include <vector>

#include "frustum3d/io/option_table.hpp"
#include "frustum3d/synth/lidar.hpp"
#include "frustum3d/synth/scene.hpp"

namespace frustum3d::synth {

struct SynthOptions {
    uint64_t seed = 1;                   ///< everything random derives from it
    std::string version = "v1.0-synth";  ///< version folder name
    int num_scenes = 2;                  ///< scenes "synth-0000", ... each in its own log
    int samples_per_scene = 10;          ///< keyframes, 0.5 s apart
    /// LIDAR_TOP sweeps before each keyframe, 0.05 s apart (nuScenes' 20 Hz), in sweeps/LIDAR_TOP
    /// with is_key_frame false and no annotations; 0..9. With sweeps the scene starts this much
    /// earlier, so that the first keyframe's sweeps happen in it.
    int sweeps_per_sample = 0;
    int train_scenes = -1;  ///< splits.json "train" = the first this many scenes, "val" the rest;
                            ///< -1: 70 % of them (at least one scene on each side when >= 2)
    bool write_images = true;        ///< false: the camera sample_data still point at PNG names
    double annotation_range = 70.0;  ///< objects annotated within this BEV range of the LiDAR [m]
    int threads = 1;                 ///< samples generated in parallel (the output is the same)
    SceneConfig scene;               ///< duration is set from samples_per_scene
    LidarConfig lidar;
};

/// What was written, and where the time went (wall time summed over the threads) [s].
struct SynthSummary {
    int scenes = 0;
    int samples = 0;
    int annotations = 0;
    int instances = 0;
    int64_t points = 0;
    int64_t bytes = 0;  ///< of the sample files (point clouds and images)
    double scene_s = 0.0, lidar_s = 0.0, render_s = 0.0, encode_s = 0.0, write_s = 0.0;
};

/// `synth`'s options (option_table.hpp): --out, --scenes, --samples-per-scene, --sweeps,
/// --seed, --version, --train-scenes, --annotation-range, --no-images and --threads.
std::vector<OptionSpec> SynthOptionTable();
SynthOptions SynthOptionsOf(const OptionValues& values);

/// Writes DATAROOT/VERSION/*.json, DATAROOT/samples/LIDAR_TOP/*.pcd.bin,
/// DATAROOT/samples/CAM_*/*.png and DATAROOT/sweeps/LIDAR_TOP/*.pcd.bin. Throws
/// std::invalid_argument for bad options and DatasetError when a file cannot be written.
SynthSummary WriteSyntheticNuScenes(const std::string& dataroot, const SynthOptions& options = {});

/// The scene name of scene `index` ("synth-0000").
std::string SynthSceneName(int index);

}  // namespace frustum3d::synth
