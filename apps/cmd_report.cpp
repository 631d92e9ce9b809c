// frustum3d report: the HTML report of an evaluation from the files eval / experiment wrote.

#include <cstdio>

#include "common.hpp"
#include "frustum3d/viz/report.hpp"

namespace frustum3d::cli {

void RegisterReport(CLI::App* app) {
    auto* command = app->add_subcommand(
        "report", "Write a self-contained HTML report (tables, plots, gallery) of an evaluation");
    auto inputs = std::make_shared<ReportInputs>();
    auto out = std::make_shared<std::string>();
    command
        ->add_option("--metrics", inputs->metrics_json,
                     "Metrics JSON from eval or experiment (METRICS.objects.json and "
                     "METRICS.gallery/ are read from beside it)")
        ->check(CLI::ExistingFile);
    command->add_option("--objects", inputs->objects_json,
                        "Per-object records (default: METRICS.objects.json)");
    command->add_option("--gallery", inputs->gallery_dir,
                        "Gallery folder (default: METRICS.gallery, when present); its scene3d.json "
                        "becomes the report's 3D view");
    command
        ->add_option("--nuscenes-summary", inputs->nuscenes_summary_json,
                     "Summary JSON of `evaluate --format nuscenes --out`: adds its tables")
        ->check(CLI::ExistingFile);
    command
        ->add_option("--nuscenes-details", inputs->nuscenes_details_json,
                     "Curves JSON of `evaluate --details`: adds precision-recall plots")
        ->check(CLI::ExistingFile);
    command->add_option("--out", *out, "Report folder (index.html and the PNGs)")->required();
    command->callback([inputs, out] {
        if (inputs->metrics_json.empty() && inputs->nuscenes_summary_json.empty() &&
            inputs->gallery_dir.empty()) {
            throw std::invalid_argument(
                "report: give --metrics, --nuscenes-summary or --gallery (nothing to report)");
        }
        WriteReport(*inputs, *out);
        std::printf("wrote %s/index.html\n", out->c_str());
    });
}

}  // namespace frustum3d::cli
