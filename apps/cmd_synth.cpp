// frustum3d synth: writes a simulated LiDAR + camera dataset in the nuScenes schema.

#include <cstdio>

#include "common.hpp"
#include "frustum3d/synth/writer.hpp"

namespace frustum3d::cli {

void RegisterSynth(CLI::App* app) {
    auto* command = app->add_subcommand(
        "synth",
        "Simulate a spinning LiDAR and six cameras driving along a road and write the scenes as a "
        "nuScenes-schema dataset (version v1.0-synth)");
    auto out = std::make_shared<std::string>();
    auto options = std::make_shared<synth::SynthOptions>();
    auto no_images = std::make_shared<bool>(false);
    command->add_option("--out", *out, "Dataset root to write (replaced as a whole once complete)")
        ->required();
    command->add_option("--scenes", options->num_scenes, "Scenes (synth-0000, ...)")
        ->check(CLI::Range(1, 9999))
        ->capture_default_str();
    command
        ->add_option("--samples-per-scene", options->samples_per_scene,
                     "Keyframe samples per scene, 0.5 s apart")
        ->check(CLI::Range(1, 10000))
        ->capture_default_str();
    command
        ->add_option("--sweeps", options->sweeps_per_sample,
                     "LIDAR_TOP sweeps before each keyframe, 0.05 s apart (nuScenes' 20 Hz; "
                     "detect measures velocities on them)")
        ->check(CLI::Range(0, 9))
        ->capture_default_str();
    command->add_option("--seed", options->seed, "Random seed")->capture_default_str();
    command->add_option("--version", options->version, "Version folder name")
        ->capture_default_str();
    command
        ->add_option("--train-scenes", options->train_scenes,
                     "splits.json: the first this many scenes are \"train\", the rest \"val\" "
                     "(-1: 70 %)")
        ->capture_default_str();
    command
        ->add_option("--annotation-range", options->annotation_range,
                     "Annotate objects within this BEV range of the LiDAR [m]")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    command->add_flag("--no-images", *no_images, "Skip writing the camera images");
    command->add_option("--threads", options->threads, "Samples generated in parallel")
        ->check(CLI::Range(1, 256))
        ->capture_default_str();
    command->callback([out, options, no_images] {
        options->write_images = !*no_images;
        const synth::SynthSummary s = synth::WriteSyntheticNuScenes(*out, *options);
        std::printf(
            "wrote %s to %s: %d scenes, %d samples, %d annotations of %d instances, %lld points, "
            "%.1f MB of sample files\n",
            options->version.c_str(), out->c_str(), s.scenes, s.samples, s.annotations, s.instances,
            static_cast<long long>(s.points), double(s.bytes) / 1e6);
    });
}

}  // namespace frustum3d::cli
