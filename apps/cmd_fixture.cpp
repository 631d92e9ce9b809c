// frustum3d fixture: writes the small embedded nuScenes-schema dataset used by the demo and tests.

#include <cstdio>

#include "common.hpp"
#include "frustum3d/datasets/fixture.hpp"

namespace frustum3d::cli {

void RegisterFixture(CLI::App* app) {
    auto* command = app->add_subcommand(
        "fixture",
        "Write the tiny embedded nuScenes-schema dataset (version v1.0-tiny) to a folder");
    auto flags = std::make_shared<OptionFlags>();
    flags->Add(command, FixtureOptionTable());
    command->callback([flags] {
        const OptionValues values = flags->Values();
        WriteTinyNuScenesFixture(TextOf(values, "out"), FixtureOptionsOf(values));
        std::printf("wrote a v1.0-tiny nuScenes-schema dataset to %s\n",
                    TextOf(values, "out").c_str());
    });
}

}  // namespace frustum3d::cli
