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

std::string DescribeWritten(const WrittenEvalOutputs& written) {
    std::string text;
    if (!written.metrics.empty()) {
        text += "wrote " + written.metrics + " (and " + written.objects + ")\n";
        text += "wrote the gallery " + written.gallery + "\n";
    }
    if (!written.report_index.empty()) {
        text += "wrote the report " + written.report_index +
                " (with metrics.json, its objects and gallery)\n";
    }
    return text;
}

ResultsEvaluation WriteDetectReport(const DatasetRun& run, const DetectOutcome& outcome,
                                    const Detector& detector, const std::string& results,
                                    const std::string& dir) {
    StagedFolder staged(dir);
    const std::string staging = staged.path();
    ReportInputs inputs;
    DatasetOptions unfiltered = run.options;  // the official evaluation needs every annotation
    unfiltered.filter = AnnotationFilter{};
    const bool nuscenes = outcome.format == "nuscenes";
    if (nuscenes) {
        inputs.nuscenes_summary_json = staging + "/nuscenes_summary.json";
        inputs.nuscenes_details_json = staging + "/nuscenes_details.json";
    }
    const std::string summary =
        nuscenes ? inputs.nuscenes_summary_json : staging + "/kitti_summary.json";
    const ResultsEvaluation evaluation =
        EvaluateResultsTo(*OpenDataset(run.name, run.root, unfiltered), results, outcome.format,
                          summary, inputs.nuscenes_details_json);
    if (!nuscenes) inputs.evaluation_text = evaluation.table;  // nuScenes: tables instead
    inputs.gallery_dir = staging + "/frames.gallery";
    RenderDetectionGallery(*outcome.dataset, detector, outcome.run, inputs.gallery_dir);
    WriteReport(inputs, staging);
    staged.Commit();
    return evaluation;
}

}  // namespace frustum3d
