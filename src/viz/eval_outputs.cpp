#include "frustum3d/viz/eval_outputs.hpp"

#include <optional>

#include "frustum3d/io/files.hpp"
#include "frustum3d/io/staged_output.hpp"
#include "frustum3d/viz/report.hpp"

namespace frustum3d {

WrittenEvalOutputs WriteEvalOutputs(const EvalOutputs& outputs, const RunInfo& info,
                                    const EvalResult& eval, const Detector& detector,
                                    const Dataset& dataset,
                                    const std::vector<const ObjectRecord*>& objects) {
    std::optional<StagedFolder> report;
    if (!outputs.report_dir.empty()) report.emplace(outputs.report_dir);
    std::vector<std::string> metrics_files;
    if (!outputs.metrics_path.empty()) metrics_files.push_back(outputs.metrics_path);
    if (report) metrics_files.push_back(report->path() + "/metrics.json");
    WrittenEvalOutputs written;
    if (metrics_files.empty()) return written;
    // The gallery re-runs steps 1-2 on its frames: rendered once, beside the first metrics file.
    const std::string gallery = GalleryPathFor(metrics_files.front());
    RenderGallery(dataset, detector, objects, eval, gallery);
    for (const std::string& path : metrics_files) {
        WriteFileAtomic(path, MetricsJson(info, eval, detector));
        WriteFileAtomic(ObjectsPathFor(path), ObjectsJson(objects, eval));
    }
    if (report) {
        ReportInputs inputs;
        inputs.metrics_json = report->path() + "/metrics.json";
        inputs.gallery_dir = gallery;
        WriteReport(inputs, report->path());
        report->Commit();
        written.report_index = outputs.report_dir + "/index.html";
    }
    if (!outputs.metrics_path.empty()) {
        written.metrics = outputs.metrics_path;
        written.objects = ObjectsPathFor(outputs.metrics_path);
        written.gallery = gallery;
    }
    return written;
}

}  // namespace frustum3d
