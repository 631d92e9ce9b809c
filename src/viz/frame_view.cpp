// `view` (viewer.hpp): one frame of a dataset as a 3D page.

#include <stdexcept>

#include "frustum3d/io/files.hpp"
#include "frustum3d/viz/viewer.hpp"

namespace frustum3d {
namespace {

// The frame of --sample or --frame (default 0).
size_t FrameIndex(const Dataset& dataset, const OptionValues& values) {
    const size_t n = dataset.NumFrames();
    if (n == 0) throw std::invalid_argument("view: the dataset has no frames (check --split)");
    const std::string sample = TextOf(values, "sample");
    if (!sample.empty()) {
        for (size_t i = 0; i < n; ++i) {
            if (dataset.LoadFrame(i, false).token == sample) return i;
        }
        throw std::invalid_argument("view: --sample " + sample + " is not a frame of " +
                                    dataset.Name() + " (" + std::to_string(n) +
                                    " frames; check --split / --scenes)");
    }
    const int64_t index = std::max<int64_t>(0, IntOf(values, "frame", 0));
    if (size_t(index) >= n) {
        throw std::invalid_argument("view: --frame " + std::to_string(index) +
                                    " is out of range: the dataset has " + std::to_string(n) +
                                    " frames (0 to " + std::to_string(n - 1) + ")");
    }
    return size_t(index);
}

}  // namespace

std::vector<OptionSpec> ViewOptionTable() {
    const ViewerConfig viewer;
    OptionSpec sample =
        TextOption("sample", "The frame by nuScenes sample token or KITTI frame id");
    OptionSpec frame = IntOption("frame", "The frame by index in the dataset (default 0)", {},
                                 OptionSpec::Check::kNonNegative);
    frame.excludes = "sample";
    return {
        TextOption("model",
                   "Model file from train: predicted boxes and their IoU, centre error and score "
                   "(without it: ground truth, frustums and clusters only)"),
        sample,
        frame,
        UnsignedOption("max-points",
                       "Points in the page at most: above it every frustum point is kept and the "
                       "others are thinned evenly to fill it (0 = all); positions are Float32, 12 "
                       "bytes (16 as base64) a point",
                       std::to_string(viewer.max_points)),
        NumberOption("wedge-range", "Frustum wedges reach this camera depth [m]",
                     DefaultNumber(viewer.wedge_range_m)),
        IntOption("image-width", "Camera images are scaled down to this width [px] (JPEG)",
                  std::to_string(viewer.image_width_px)),
        FlagOption("no-images", "Leave the camera images out of the page"),
        Required(TextOption("out", "The HTML page to write")),
    };
}

WrittenFrameView WriteFrameView(const Dataset& dataset, const Detector& detector, bool detect,
                                const ProposalFunction& propose, const OptionValues& values) {
    WrittenFrameView view;
    view.index = FrameIndex(dataset, values);
    const Frame frame = dataset.LoadFrame(view.index, true);
    view.token = frame.token;
    FrameDetections detections;
    if (detect) detections = DetectFrame(frame, view.index, detector, propose, DuplicateConfig{});
    const std::vector<ViewerObject> objects =
        detect ? ViewerObjectsOf(frame, detector, detections)
               : ViewerObjectsOf(frame, detector, propose(frame));
    ViewerConfig config;
    config.max_points = size_t(UnsignedOf(values, "max-points", config.max_points));
    config.wedge_range_m = NumberOf(values, "wedge-range", config.wedge_range_m);
    config.image_width_px = int(IntOf(values, "image-width", config.image_width_px));
    config.images = !FlagOf(values, "no-images");
    const std::string title = dataset.Name() + " " + frame.scene + " frame " +
                              std::to_string(view.index) + " (" + frame.token + ")";
    const std::string page = ViewerPage(ViewerSceneJson(frame, objects, title, config), title);
    WriteFileAtomic(TextOf(values, "out"), page);
    view.objects = objects.size();
    view.bytes = page.size();
    view.merged = detections.merged;
    view.unserved = detections.unserved;
    return view;
}

}  // namespace frustum3d
