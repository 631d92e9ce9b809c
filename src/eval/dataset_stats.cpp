#include "frustum3d/eval/dataset_stats.hpp"

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "frustum3d/core/base/parallel.hpp"

namespace frustum3d {

CountSummary Summarize(std::vector<int64_t> values) {
    CountSummary summary;
    summary.count = int64_t(values.size());
    if (values.empty()) return summary;
    std::sort(values.begin(), values.end());
    const size_t n = values.size();
    summary.min = values.front();
    summary.max = values.back();
    summary.median = n % 2 == 1 ? double(values[n / 2])
                                : 0.5 * (double(values[n / 2 - 1]) + double(values[n / 2]));
    double sum = 0.0;
    for (int64_t v : values) sum += double(v);
    summary.mean = sum / double(n);
    return summary;
}

namespace {

struct FrameStats {
    int64_t lidar_points = 0;
    std::map<std::string, int64_t> annotations, categories, proposals;
    int64_t unseen = 0;
    std::vector<int64_t> frustum_points, frustum_points_in_box;
};

FrameStats StatsOfFrame(const Frame& frame, const GtProposalConfig& config) {
    FrameStats stats;
    stats.lidar_points = frame.points.cols();
    for (const Annotation& annotation : frame.annotations) {
        ++stats.annotations[annotation.detection_class];
        ++stats.categories[annotation.category];
    }
    const std::vector<Proposal> proposals = GenerateGtProposals(frame, config);
    std::vector<bool> seen(frame.annotations.size(), false);
    Points frustum;
    for (const Proposal& proposal : proposals) {
        ++stats.proposals[proposal.camera_name];
        seen[proposal.annotation_index] = true;
        stats.frustum_points.push_back(int64_t(proposal.frustum_indices.size()));
        frustum.resize(3, Eigen::Index(proposal.frustum_indices.size()));
        for (size_t i = 0; i < proposal.frustum_indices.size(); ++i) {
            frustum.col(Eigen::Index(i)) = frame.points.col(proposal.frustum_indices[i]);
        }
        stats.frustum_points_in_box.push_back(CountPointsInBox(frustum, *proposal.gt_box));
    }
    for (size_t a = 0; a < seen.size(); ++a) {
        stats.unseen += !seen[a] && IsValidBox(frame.annotations[a].box);
    }
    return stats;
}

}  // namespace

DatasetStats ComputeDatasetStats(const Dataset& dataset, const DatasetStatsConfig& config,
                                 const std::function<void(size_t, size_t)>& progress) {
    const size_t total = dataset.NumFrames();
    std::vector<FrameStats> per_frame(total);
    ParallelFor(
        total, config.threads,
        [&](size_t i) {
            per_frame[i] = StatsOfFrame(dataset.LoadFrame(i, true), config.proposals);
        },
        progress);

    DatasetStats stats;
    stats.scenes = dataset.SceneNames();
    stats.samples = int64_t(total);
    std::vector<int64_t> frustum_points, in_box;
    for (FrameStats& frame : per_frame) {
        stats.lidar_points += frame.lidar_points;
        for (const auto& [k, v] : frame.annotations) stats.annotations[k] += v;
        for (const auto& [k, v] : frame.categories) stats.categories[k] += v;
        for (const auto& [k, v] : frame.proposals) stats.proposals[k] += v;
        stats.annotations_unseen += frame.unseen;
        frustum_points.insert(frustum_points.end(), frame.frustum_points.begin(),
                              frame.frustum_points.end());
        in_box.insert(in_box.end(), frame.frustum_points_in_box.begin(),
                      frame.frustum_points_in_box.end());
    }
    stats.frustum_points = Summarize(std::move(frustum_points));
    stats.frustum_points_in_box = Summarize(std::move(in_box));
    return stats;
}

namespace {

void Appendf(std::string* out, const char* format, ...) {
    char line[512];
    va_list args;
    va_start(args, format);
    std::vsnprintf(line, sizeof(line), format, args);
    va_end(args);
    *out += line;
}

nlohmann::ordered_json SummaryJson(const CountSummary& s) {
    return {
        {"count", s.count}, {"min", s.min}, {"median", s.median}, {"max", s.max}, {"mean", s.mean}};
}

template <typename Map>
nlohmann::ordered_json CountsJson(const Map& counts, const std::string& unnamed = "") {
    nlohmann::ordered_json json = nlohmann::ordered_json::object();
    for (const auto& [name, count] : counts) json[name.empty() ? unnamed : name] = count;
    return json;
}

}  // namespace

std::string DatasetStatsText(const DatasetStats& stats, const std::string& dataset,
                             const std::string& root) {
    std::string out;
    Appendf(&out, "dataset      %s (%s)\n", dataset.c_str(), root.c_str());
    Appendf(&out, "scenes       %zu\n", stats.scenes.size());
    Appendf(&out, "samples      %lld\n", static_cast<long long>(stats.samples));
    Appendf(&out, "lidar points %lld\n", static_cast<long long>(stats.lidar_points));
    Appendf(&out, "\n%-22s %10s\n", "annotations", "count");
    for (const auto& [name, count] : stats.annotations) {
        Appendf(&out, "%-22s %10lld\n", name.empty() ? "other" : name.c_str(),
                static_cast<long long>(count));
    }
    Appendf(&out, "\n%-22s %10s\n", "proposals", "count");
    int64_t total = 0;
    for (const auto& [name, count] : stats.proposals) {
        Appendf(&out, "%-22s %10lld\n", name.c_str(), static_cast<long long>(count));
        total += count;
    }
    Appendf(&out, "%-22s %10lld\n", "total", static_cast<long long>(total));
    Appendf(&out, "%-22s %10lld\n", "not seen by a camera",
            static_cast<long long>(stats.annotations_unseen));
    const CountSummary& f = stats.frustum_points;
    const CountSummary& b = stats.frustum_points_in_box;
    Appendf(&out, "\nfrustum points         min %lld  median %.1f  max %lld  mean %.1f\n",
            static_cast<long long>(f.min), f.median, static_cast<long long>(f.max), f.mean);
    Appendf(&out, "  of them in the box   min %lld  median %.1f  max %lld  mean %.1f\n",
            static_cast<long long>(b.min), b.median, static_cast<long long>(b.max), b.mean);
    return out;
}

std::string DatasetStatsJson(const DatasetStats& stats, const std::string& dataset,
                             const std::string& root, const DatasetOptions& options) {
    nlohmann::ordered_json json;
    json["dataset"] = dataset;
    json["dataroot"] = root;
    if (dataset == "nuscenes") json["version"] = options.version;
    json["split"] = options.split;
    json["scenes"] = stats.scenes.size();
    json["scene_names"] = stats.scenes;
    json["samples"] = stats.samples;
    json["lidar_points"] = stats.lidar_points;
    json["annotations"] = CountsJson(stats.annotations, "other");
    json["categories"] = CountsJson(stats.categories);
    json["proposals"] = CountsJson(stats.proposals);
    json["annotations_unseen"] = stats.annotations_unseen;
    json["frustum_points"] = SummaryJson(stats.frustum_points);
    json["frustum_points_in_box"] = SummaryJson(stats.frustum_points_in_box);
    return json.dump(2) + "\n";
}

}  // namespace frustum3d
