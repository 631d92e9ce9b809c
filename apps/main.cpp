// frustum3d: camera-LiDAR frustum 3D object detection on a CPU.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "common.hpp"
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
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "frustum3d: error: %s\n", e.what());
        return 1;
    }
    return 0;
}
