// `report`'s options (report.hpp), in one table.

#include <stdexcept>

#include "frustum3d/viz/report.hpp"

namespace frustum3d {

std::vector<OptionSpec> ReportOptionTable() {
    using Path = OptionSpec::Path;
    return {
        ExistingPath(TextOption("metrics",
                                "Metrics JSON from eval or experiment (METRICS.objects.json and "
                                "METRICS.gallery/ are read from beside it)"),
                     Path::kFile),
        TextOption("objects", "Per-object records (default: METRICS.objects.json)"),
        TextOption("gallery",
                   "Gallery folder (default: METRICS.gallery, when present); its scene3d.json "
                   "becomes the report's 3D view"),
        ExistingPath(TextOption("nuscenes-summary",
                                "Summary JSON of `evaluate --format nuscenes --out`: adds its "
                                "tables"),
                     Path::kFile),
        ExistingPath(TextOption("nuscenes-details",
                                "Curves JSON of `evaluate --details`: adds precision-recall plots"),
                     Path::kFile),
        Required(TextOption("out", "Report folder (index.html and the PNGs)")),
    };
}

ReportInputs ReportInputsOf(const OptionValues& values) {
    ReportInputs inputs;
    inputs.metrics_json = TextOf(values, "metrics");
    inputs.objects_json = TextOf(values, "objects");
    inputs.gallery_dir = TextOf(values, "gallery");
    inputs.nuscenes_summary_json = TextOf(values, "nuscenes-summary");
    inputs.nuscenes_details_json = TextOf(values, "nuscenes-details");
    if (inputs.metrics_json.empty() && inputs.nuscenes_summary_json.empty() &&
        inputs.gallery_dir.empty()) {
        throw std::invalid_argument(
            "report: give --metrics, --nuscenes-summary or --gallery (nothing to report)");
    }
    return inputs;
}

}  // namespace frustum3d
