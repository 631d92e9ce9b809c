#pragma once
// The report: one self-contained HTML page (every image embedded) with the metrics tables, the
// plots (3D IoU histogram, predicted vs true per target, error by distance, time per module,
// nuScenes precision-recall curves) and a gallery of the best, median and worst objects.

#include <string>
#include <vector>

#include "frustum3d/datasets/dataset.hpp"
#include "frustum3d/io/option_table.hpp"
#include "frustum3d/workflows/detect.hpp"
#include "frustum3d/workflows/workflows.hpp"

namespace frustum3d {

struct GalleryEntry {
    std::string title;       ///< "best 1: CAM_FRONT, 3D IoU 0.85, 12.3 m"
    std::string camera_png;  ///< file name inside the gallery folder
    std::string bev_png;
};

/// Renders a camera view and a bird's-eye view of the `per_group` best, median and worst
/// objects by 3D IoU into `dir` (created), re-running steps 1-2 on their frames for the point
/// sets, and lists them in `dir/gallery.json`. `objects` and `eval.detections` are parallel. With
/// the 3D viewer in the build, `dir/scene3d.json` holds the frame with the most objects in 3D.
std::vector<GalleryEntry> RenderGallery(const Dataset& dataset, const Detector& detector,
                                        const std::vector<const ObjectRecord*>& objects,
                                        const EvalResult& eval, const std::string& dir,
                                        int per_group = 3);

/// Pictures of whole frames from a detection run: the camera with the most boxes and the
/// bird's-eye view, with every box of the frame (ground truth where a proposal matched one), for
/// the `frames` frames with the most boxes. Writes `dir/gallery.json` like RenderGallery, and
/// `dir/scene3d.json` (the first of those frames in 3D) when the build has the viewer.
std::vector<GalleryEntry> RenderDetectionGallery(const Dataset& dataset, const Detector& detector,
                                                 const DetectRunResult& run, const std::string& dir,
                                                 int frames = 4);

struct ReportInputs {
    std::string metrics_json;  ///< what eval / experiment wrote; empty: no paper tables or plots
    std::string objects_json;  ///< per-object records; empty: METRICS stem + ".objects.json"
    std::string gallery_dir;   ///< empty: METRICS stem + ".gallery" when it exists
    std::string nuscenes_summary_json;  ///< optional: `evaluate --out` (nuScenes tables)
    std::string nuscenes_details_json;  ///< optional: `evaluate --details` (PR curves)
    std::string evaluation_text;        ///< optional: an official table as printed (KITTI)
};

/// `report`'s options (option_table.hpp): --metrics, --objects, --gallery, --nuscenes-summary,
/// --nuscenes-details and --out, and the inputs they name. Throws std::invalid_argument when
/// none of --metrics, --nuscenes-summary and --gallery is given (nothing to report).
std::vector<OptionSpec> ReportOptionTable();
ReportInputs ReportInputsOf(const OptionValues& values);

/// The files a metrics JSON has beside it (`m.json` -> `m.objects.json`, `m.gallery`).
std::string ObjectsPathFor(const std::string& metrics_json);
std::string GalleryPathFor(const std::string& metrics_json);

/// Writes `out_dir/index.html` and the plots as PNG files in `out_dir`; the gallery's
/// scene3d.json becomes a 3D view (a note instead when the build has no viewer). Throws
/// DatasetError naming the file for a missing or malformed input.
void WriteReport(const ReportInputs& inputs, const std::string& out_dir);

}  // namespace frustum3d
