// frustum3d: camera-LiDAR frustum 3D object detection on a CPU.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "common.hpp"
#include "frustum3d/datasets/plausibility.hpp"
#include "frustum3d/io/staged_output.hpp"

int main(int argc, char** argv) {
    // An interrupted run removes what it was still writing; finished outputs stay.
    frustum3d::InstallInterruptCleanup();
    CLI::App app{
        "frustum3d: 3D boxes from 2D proposals and LiDAR frustums (camera-LiDAR fusion on a CPU)"};
    app.require_subcommand(1);
    app.set_version_flag("--version-info", "frustum3d 0.1.0");
    frustum3d::cli::RegisterInfo(&app);
    frustum3d::cli::RegisterFixture(&app);
    frustum3d::cli::RegisterSynth(&app);
    frustum3d::cli::RegisterPipeline(&app);
    frustum3d::cli::RegisterDetect(&app);
    frustum3d::cli::RegisterReport(&app);
    frustum3d::cli::RegisterView(&app);
    frustum3d::cli::RegisterEvaluate(&app);
    // Every output of the command is claimed before it starts, held until it ends: a second run
    // writing the same output fails at once, naming it, and never mixes its files in.
    std::vector<std::unique_ptr<frustum3d::OutputLock>> output_locks;
    app.parse_complete_callback([&app, &output_locks] {
        for (const CLI::App* command : app.get_subcommands()) {
            for (const char* name : {"--out", "--report", "--tracks", "--json", "--details"}) {
                const CLI::Option* option = command->get_option_no_throw(name);
                if (option == nullptr || option->count() == 0) continue;
                for (const std::string& value : option->results()) {
                    if (!value.empty()) {
                        output_locks.push_back(std::make_unique<frustum3d::OutputLock>(value));
                    }
                }
            }
        }
    });
    // Annotations skipped for impossible values, said once at the end (also of a failed run).
    const auto say_skipped = [] {
        for (const std::string& line : frustum3d::ProcessSkipLog().Summary()) {
            std::fprintf(stderr, "frustum3d: warning: %s\n", line.c_str());
        }
    };
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    } catch (const std::exception& e) {
        say_skipped();
        std::fprintf(stderr, "frustum3d: error: %s\n", e.what());
        return 1;
    }
    say_skipped();
    return 0;
}
