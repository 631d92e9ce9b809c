// frustum3d info: what a dataset holds, and what its ground-truth frustum proposals look like.

#include <cstdio>

#include "common.hpp"
#include "frustum3d/datasets/dataset_options.hpp"
#include "frustum3d/eval/dataset_stats.hpp"
#include "frustum3d/io/files.hpp"
#include "frustum3d/proposals/proposal_options.hpp"

namespace frustum3d::cli {

void RegisterInfo(CLI::App* app) {
    auto* command = app->add_subcommand(
        "info",
        "Scenes, samples, annotations per class, proposals per camera and frustum statistics");
    auto flags = std::make_shared<OptionFlags>();
    flags->Add(command, DatasetOptionTable());
    flags->Add(command, GtProposalOptionTable());
    flags->Add(command, {TextOption("json", "Also write the statistics as JSON to this file"),
                         IntOption("threads", "Worker threads over frames (0 = all cores)", {},
                                   OptionSpec::Check::kNonNegative)});
    command->callback([flags] {
        const OptionValues values = flags->Values();
        const std::string name = TextOf(values, "dataset"), root = TextOf(values, "dataroot");
        const DatasetOptions options = DatasetOptionsOf(values);
        const auto dataset = OpenDataset(name, root, options);
        DatasetStatsConfig config;
        config.proposals = GtProposalConfigOf(values);
        config.threads = int(IntOf(values, "threads", 0));
        ProgressBar bar("info");
        const DatasetStats stats = ComputeDatasetStats(*dataset, config, bar.Callback());
        std::printf("%s", DatasetStatsText(stats, name, root).c_str());
        const std::string json = TextOf(values, "json");
        if (json.empty()) return;
        WriteFileAtomic(json, DatasetStatsJson(stats, name, root, options));
        std::printf("\nwrote %s\n", json.c_str());
    });
}

}  // namespace frustum3d::cli
