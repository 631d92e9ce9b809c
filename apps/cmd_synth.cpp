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
    auto flags = std::make_shared<OptionFlags>();
    flags->Add(command, synth::SynthOptionTable());
    command->callback([flags] {
        const OptionValues values = flags->Values();
        const synth::SynthOptions options = synth::SynthOptionsOf(values);
        const std::string out = TextOf(values, "out");
        const synth::SynthSummary s = synth::WriteSyntheticNuScenes(out, options);
        std::printf(
            "wrote %s to %s: %d scenes, %d samples, %d annotations of %d instances, %lld points, "
            "%.1f MB of sample files\n",
            options.version.c_str(), out.c_str(), s.scenes, s.samples, s.annotations, s.instances,
            static_cast<long long>(s.points), double(s.bytes) / 1e6);
    });
}

}  // namespace frustum3d::cli
