// frustum3d view: one frame in an interactive 3D page (points, boxes, frustums, images).

#include <cstdio>
#include <limits>

#include "common.hpp"
#include "frustum3d/core/base/text.hpp"
#include "frustum3d/io/files.hpp"
#include "frustum3d/io/model_file.hpp"
#include "frustum3d/viz/viewer.hpp"
#include "frustum3d/workflows/detect.hpp"

namespace frustum3d::cli {
namespace {

struct ViewArgs {
    std::string model;
    std::string sample;
    long frame = -1;
    std::string out;
    ViewerConfig viewer;
    bool no_images = false;
};

// The frame of --sample (a nuScenes sample token or a KITTI frame id) or --frame (default 0).
size_t FrameIndex(const Dataset& dataset, const ViewArgs& args) {
    const size_t n = dataset.NumFrames();
    if (n == 0) throw std::invalid_argument("view: the dataset has no frames (check --split)");
    if (!args.sample.empty()) {
        for (size_t i = 0; i < n; ++i) {
            if (dataset.LoadFrame(i, false).token == args.sample) return i;
        }
        throw std::invalid_argument("view: --sample " + args.sample + " is not a frame of " +
                                    dataset.Name() + " (" + std::to_string(n) +
                                    " frames; check --split / --scenes)");
    }
    const long index = args.frame < 0 ? 0 : args.frame;
    if (size_t(index) >= n) {
        throw std::invalid_argument("view: --frame " + std::to_string(index) +
                                    " is out of range: the dataset has " + std::to_string(n) +
                                    " frames (0 to " + std::to_string(n - 1) + ")");
    }
    return size_t(index);
}

}  // namespace

void RegisterView(CLI::App* app) {
    auto* command = app->add_subcommand(
        "view",
        "Write one frame as an interactive 3D page (self-contained HTML, works offline): LiDAR "
        "points by height (frustum points by cluster), ground-truth (green) and predicted (red) "
        "boxes with headings, frustum wedges and the camera images; orbit, pan, zoom, click a box "
        "for its numbers");
    auto data = std::make_shared<DatasetArgs>();
    auto proposals = std::make_shared<ProposalArgs>();
    auto sources = std::make_shared<ProposalSourceArgs>();
    auto args = std::make_shared<ViewArgs>();
    data->Register(command);
    proposals->Register(command);
    sources->Register(command, "");
    command->add_option("--model", args->model,
                        "Model file from train: predicted boxes and their IoU, centre error and "
                        "score (without it: ground truth, frustums and clusters only)");
    auto* sample = command->add_option("--sample", args->sample,
                                       "The frame by nuScenes sample token or KITTI frame id");
    command->add_option("--frame", args->frame, "The frame by index in the dataset (default 0)")
        ->check(CLI::NonNegativeNumber)
        ->excludes(sample);
    command
        ->add_option("--max-points", args->viewer.max_points,
                     "Points in the page at most: above it every frustum point is kept and the "
                     "others are thinned evenly to fill it (0 = all); positions are Float32, "
                     "12 bytes (16 as base64) a point")
        ->capture_default_str();
    command
        ->add_option("--wedge-range", args->viewer.wedge_range_m,
                     "Frustum wedges reach this camera depth [m]")
        ->capture_default_str();
    command
        ->add_option("--image-width", args->viewer.image_width_px,
                     "Camera images are scaled down to this width [px] (JPEG)")
        ->capture_default_str();
    command->add_flag("--no-images", args->no_images, "Leave the camera images out of the page");
    command->add_option("--out", args->out, "The HTML page to write")->required();
    command->callback([=] {
        if (!ViewerAvailable()) throw std::runtime_error("view: " + ViewerUnavailableMessage());
        TrainingRecord record;
        const Detector detector =
            args->model.empty() ? Detector() : LoadModel(args->model, &record);
        DatasetArgs dataset_args = *data;
        if (dataset_args.classes.empty()) dataset_args.classes = SplitList(record.classes);
        const auto dataset = dataset_args.Open();
        const size_t index = FrameIndex(*dataset, *args);
        const std::unique_ptr<ProposalSource> source =
            MakeProposalSource(sources->ToOptions(proposals->config));
        source->CheckDataset(*dataset);
        const ProposalFunction propose = ProposalsOfClasses(*source, dataset_args.classes);
        const Frame frame = dataset->LoadFrame(index, true);
        FrameDetections detections;
        if (!args->model.empty()) {
            detections = DetectFrame(frame, index, detector, propose, DuplicateConfig{});
        }
        const std::vector<ViewerObject> objects =
            args->model.empty() ? ViewerObjectsOf(frame, detector, propose(frame))
                                : ViewerObjectsOf(frame, detector, detections);
        ViewerConfig config = args->viewer;
        config.images = !args->no_images;
        const std::string title = dataset->Name() + " " + frame.scene + " frame " +
                                  std::to_string(index) + " (" + frame.token + ")";
        const std::string page = ViewerPage(ViewerSceneJson(frame, objects, title, config), title);
        WriteFileAtomic(args->out, page);
        std::printf("wrote %s: frame %zu (%s), %zu objects, %.1f MB\n", args->out.c_str(), index,
                    frame.token.c_str(), objects.size(), double(page.size()) / 1e6);
        if (detections.merged > 0) {
            std::printf("%d duplicate boxes merged (as detect does)\n", detections.merged);
        }
        for (const auto& [name, count] : detections.unserved) {
            std::printf("%s: %d proposal(s) left out (the model has no trained %s model)\n",
                        name.c_str(), count, name.c_str());
        }
    });
}

}  // namespace frustum3d::cli
