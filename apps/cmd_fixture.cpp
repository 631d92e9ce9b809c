// frustum3d fixture: writes the small embedded nuScenes-schema dataset used by the demo and tests.

#include <cstdio>

#include "common.hpp"
#include "frustum3d/datasets/fixture.hpp"

namespace frustum3d::cli {

void RegisterFixture(CLI::App* app) {
    auto* command = app->add_subcommand(
        "fixture",
        "Write the tiny embedded nuScenes-schema dataset (version v1.0-tiny) to a folder");
    auto out = std::make_shared<std::string>();
    auto options = std::make_shared<TinyFixtureOptions>();
    command->add_option("--out", *out, "Dataset root to write (replaced as a whole once complete)")
        ->required();
    command->add_option("--seed", options->seed, "Random seed")->capture_default_str();
    command->callback([out, options] {
        WriteTinyNuScenesFixture(*out, *options);
        std::printf("wrote a v1.0-tiny nuScenes-schema dataset to %s\n", out->c_str());
    });
}

}  // namespace frustum3d::cli
