// frustum3d info: what a dataset holds, and what its ground-truth frustum proposals look like.

#include <cstdio>
#include <nlohmann/json.hpp>

#include "common.hpp"
#include "frustum3d/eval/dataset_stats.hpp"
#include "frustum3d/io/files.hpp"

namespace frustum3d::cli {
namespace {

nlohmann::ordered_json SummaryJson(const CountSummary& s) {
    return {
        {"count", s.count}, {"min", s.min}, {"median", s.median}, {"max", s.max}, {"mean", s.mean}};
}

nlohmann::ordered_json StatsJson(const DatasetArgs& args, const DatasetStats& stats) {
    nlohmann::ordered_json json;
    json["dataset"] = args.dataset;
    json["dataroot"] = args.dataroot;
    if (args.dataset == "nuscenes") json["version"] = args.version;
    json["split"] = args.split;
    json["scenes"] = stats.scenes.size();
    json["scene_names"] = stats.scenes;
    json["samples"] = stats.samples;
    json["lidar_points"] = stats.lidar_points;
    nlohmann::ordered_json annotations = nlohmann::ordered_json::object();
    for (const auto& [name, count] : stats.annotations)
        annotations[name.empty() ? "other" : name] = count;
    json["annotations"] = annotations;
    nlohmann::ordered_json categories = nlohmann::ordered_json::object();
    for (const auto& [name, count] : stats.categories) categories[name] = count;
    json["categories"] = categories;
    nlohmann::ordered_json proposals = nlohmann::ordered_json::object();
    for (const auto& [name, count] : stats.proposals) proposals[name] = count;
    json["proposals"] = proposals;
    json["annotations_unseen"] = stats.annotations_unseen;
    json["frustum_points"] = SummaryJson(stats.frustum_points);
    json["frustum_points_in_box"] = SummaryJson(stats.frustum_points_in_box);
    return json;
}

void PrintStats(const DatasetArgs& args, const DatasetStats& stats) {
    std::printf("dataset      %s (%s)\n", args.dataset.c_str(), args.dataroot.c_str());
    std::printf("scenes       %zu\n", stats.scenes.size());
    std::printf("samples      %lld\n", static_cast<long long>(stats.samples));
    std::printf("lidar points %lld\n", static_cast<long long>(stats.lidar_points));
    std::printf("\n%-22s %10s\n", "annotations", "count");
    for (const auto& [name, count] : stats.annotations) {
        std::printf("%-22s %10lld\n", name.empty() ? "other" : name.c_str(),
                    static_cast<long long>(count));
    }
    std::printf("\n%-22s %10s\n", "proposals", "count");
    int64_t total = 0;
    for (const auto& [name, count] : stats.proposals) {
        std::printf("%-22s %10lld\n", name.c_str(), static_cast<long long>(count));
        total += count;
    }
    std::printf("%-22s %10lld\n", "total", static_cast<long long>(total));
    std::printf("%-22s %10lld\n", "not seen by a camera",
                static_cast<long long>(stats.annotations_unseen));
    const auto& f = stats.frustum_points;
    const auto& b = stats.frustum_points_in_box;
    std::printf("\nfrustum points         min %lld  median %.1f  max %lld  mean %.1f\n",
                static_cast<long long>(f.min), f.median, static_cast<long long>(f.max), f.mean);
    std::printf("  of them in the box   min %lld  median %.1f  max %lld  mean %.1f\n",
                static_cast<long long>(b.min), b.median, static_cast<long long>(b.max), b.mean);
}

}  // namespace

void RegisterInfo(CLI::App* app) {
    auto* command = app->add_subcommand(
        "info",
        "Scenes, samples, annotations per class, proposals per camera and frustum statistics");
    auto args = std::make_shared<DatasetArgs>();
    auto proposal_args = std::make_shared<ProposalArgs>();
    auto json_path = std::make_shared<std::string>();
    auto threads = std::make_shared<int>(0);
    args->Register(command);
    proposal_args->Register(command);
    command->add_option("--json", *json_path, "Also write the statistics as JSON to this file");
    command->add_option("--threads", *threads, "Worker threads over frames (0 = all cores)")
        ->check(CLI::NonNegativeNumber);
    command->callback([args, proposal_args, json_path, threads] {
        const auto dataset = args->Open();
        DatasetStatsConfig config;
        config.proposals = proposal_args->config;
        config.threads = *threads;
        ProgressBar bar("info");
        const DatasetStats stats = ComputeDatasetStats(
            *dataset, config, [&bar](size_t done, size_t total) { bar.Update(done, total); });
        PrintStats(*args, stats);
        if (!json_path->empty()) {
            WriteFileAtomic(*json_path, StatsJson(*args, stats).dump(2) + "\n");
            std::printf("\nwrote %s\n", json_path->c_str());
        }
    });
}

}  // namespace frustum3d::cli
