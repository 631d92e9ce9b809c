// frustum3d view: one frame in an interactive 3D page (points, boxes, frustums, images).

#include <cstdio>

#include "common.hpp"
#include "frustum3d/io/model_file.hpp"
#include "frustum3d/viz/viewer.hpp"

namespace frustum3d::cli {

void RegisterView(CLI::App* app) {
    auto* command = app->add_subcommand(
        "view",
        "Write one frame as an interactive 3D page (self-contained HTML, works offline): LiDAR "
        "points by height (frustum points by cluster), ground-truth (green) and predicted (red) "
        "boxes with headings, frustum wedges and the camera images; orbit, pan, zoom, click a box "
        "for its numbers");
    auto data = std::make_shared<DatasetFlags>();
    auto flags = std::make_shared<OptionFlags>();
    data->Register(command, {}, "");
    flags->Add(command, ViewOptionTable());
    command->callback([=] {
        if (!ViewerAvailable()) throw std::runtime_error("view: " + ViewerUnavailableMessage());
        const OptionValues values = flags->Values();
        const std::string model = TextOf(values, "model");
        TrainingRecord record;
        const Detector detector = model.empty() ? Detector() : LoadModel(model, &record);
        std::unique_ptr<ProposalSource> source;
        DatasetRun run = data->Run(&source, true);
        run.options = WithModelClasses(run.options, record);
        const auto dataset = OpenDataset(run);
        source->CheckDataset(*dataset);
        const WrittenFrameView view =
            WriteFrameView(*dataset, detector, !model.empty(),
                           ProposalsOfClasses(*source, run.options.filter.classes), values);
        std::printf("wrote %s: frame %zu (%s), %zu objects, %.1f MB\n",
                    TextOf(values, "out").c_str(), view.index, view.token.c_str(), view.objects,
                    double(view.bytes) / 1e6);
        if (view.merged > 0)
            std::printf("%d duplicate boxes merged (as detect does)\n", view.merged);
        for (const auto& [name, count] : view.unserved) {
            std::printf("%s: %d proposal(s) left out (the model has no trained %s model)\n",
                        name.c_str(), count, name.c_str());
        }
    });
}

}  // namespace frustum3d::cli
