// `synth`'s options (writer.hpp), in one table.

#include "frustum3d/synth/writer.hpp"

namespace frustum3d::synth {

std::vector<OptionSpec> SynthOptionTable() {
    const SynthOptions defaults;
    return {
        Required(TextOption("out", "Dataset root to write (replaced as a whole once complete)")),
        InRange(
            IntOption("scenes", "Scenes (synth-0000, ...)", std::to_string(defaults.num_scenes)), 1,
            9999),
        InRange(IntOption("samples-per-scene", "Keyframe samples per scene, 0.5 s apart",
                          std::to_string(defaults.samples_per_scene)),
                1, 10000),
        InRange(IntOption("sweeps",
                          "LIDAR_TOP sweeps before each keyframe, 0.05 s apart (nuScenes' 20 Hz; "
                          "detect measures velocities on them)",
                          std::to_string(defaults.sweeps_per_sample)),
                0, 9),
        UnsignedOption("seed", "Random seed", std::to_string(defaults.seed)),
        TextOption("version", "Version folder name", defaults.version),
        IntOption("train-scenes",
                  "splits.json: the first this many scenes are \"train\", the rest \"val\" (-1: "
                  "70 %)",
                  std::to_string(defaults.train_scenes)),
        NumberOption("annotation-range", "Annotate objects within this BEV range of the LiDAR [m]",
                     DefaultNumber(defaults.annotation_range), OptionSpec::Check::kPositive),
        FlagOption("no-images", "Skip writing the camera images"),
        InRange(
            IntOption("threads", "Samples generated in parallel", std::to_string(defaults.threads)),
            1, 256),
    };
}

SynthOptions SynthOptionsOf(const OptionValues& values) {
    SynthOptions options;
    options.num_scenes = int(IntOf(values, "scenes", options.num_scenes));
    options.samples_per_scene = int(IntOf(values, "samples-per-scene", options.samples_per_scene));
    options.sweeps_per_sample = int(IntOf(values, "sweeps", options.sweeps_per_sample));
    options.seed = UnsignedOf(values, "seed", options.seed);
    options.version = TextOf(values, "version", options.version);
    options.train_scenes = int(IntOf(values, "train-scenes", options.train_scenes));
    options.annotation_range = NumberOf(values, "annotation-range", options.annotation_range);
    options.write_images = !FlagOf(values, "no-images");
    options.threads = int(IntOf(values, "threads", options.threads));
    return options;
}

}  // namespace frustum3d::synth
