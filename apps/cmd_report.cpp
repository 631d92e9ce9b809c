// frustum3d report: the HTML report of an evaluation from the files eval / experiment wrote.

#include <cstdio>

#include "common.hpp"
#include "frustum3d/viz/report.hpp"

namespace frustum3d::cli {

void RegisterReport(CLI::App* app) {
    auto* command = app->add_subcommand(
        "report", "Write a self-contained HTML report (tables, plots, gallery) of an evaluation");
    auto flags = std::make_shared<OptionFlags>();
    flags->Add(command, ReportOptionTable());
    command->callback([flags] {
        const OptionValues values = flags->Values();
        WriteReport(ReportInputsOf(values), TextOf(values, "out"));
        std::printf("wrote %s/index.html\n", TextOf(values, "out").c_str());
    });
}

}  // namespace frustum3d::cli
