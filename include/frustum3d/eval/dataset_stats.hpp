#pragma once
// What `frustum3d info` reports: scenes, frames, annotations per class, proposals per camera and
// frustum point statistics, gathered over a dataset in parallel.

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "frustum3d/datasets/dataset.hpp"
#include "frustum3d/proposals/proposal.hpp"

namespace frustum3d {

/// Summary statistics of a sample of integers.
struct CountSummary {
    int64_t count = 0;
    int64_t min = 0;
    double median = 0.0;
    int64_t max = 0;
    double mean = 0.0;
};

/// Min, median (mean of the two middle values for an even count), max and mean; zeros when empty.
CountSummary Summarize(std::vector<int64_t> values);

struct DatasetStats {
    std::vector<std::string> scenes;
    int64_t samples = 0;
    int64_t lidar_points = 0;                    ///< over all frames
    std::map<std::string, int64_t> annotations;  ///< per detection class ("" = other)
    std::map<std::string, int64_t> categories;   ///< per raw category / KITTI type
    std::map<std::string, int64_t> proposals;    ///< per camera name
    int64_t annotations_unseen = 0;              ///< annotations no camera sees
    CountSummary frustum_points;                 ///< over all proposals
    CountSummary frustum_points_in_box;          ///< frustum points inside the ground truth box
};

struct DatasetStatsConfig {
    GtProposalConfig proposals;  ///< how ground-truth proposals are formed
    int threads = 0;             ///< worker threads over frames; 0 = hardware concurrency
};

/// Loads every frame (in parallel, in order-independent fashion) and gathers the statistics.
/// `progress(done, total)` is called from the calling thread as frames complete (may be empty).
DatasetStats ComputeDatasetStats(const Dataset& dataset, const DatasetStatsConfig& config,
                                 const std::function<void(size_t, size_t)>& progress = {});

/// What `info` prints: the statistics of `dataset` (its name) at `root` as a table.
std::string DatasetStatsText(const DatasetStats& stats, const std::string& dataset,
                             const std::string& root);

/// What `info --json` writes: {"dataset", "dataroot", "version" (nuScenes), "split", "scenes",
/// "scene_names", "samples", "lidar_points", "annotations", "categories", "proposals",
/// "annotations_unseen", "frustum_points", "frustum_points_in_box"}.
std::string DatasetStatsJson(const DatasetStats& stats, const std::string& dataset,
                             const std::string& root, const DatasetOptions& options);

}  // namespace frustum3d
