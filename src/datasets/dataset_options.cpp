#include "frustum3d/datasets/dataset_options.hpp"

#include <limits>

namespace frustum3d {

std::vector<OptionSpec> DatasetOptionTable(bool with_filters,
                                           const std::vector<std::string>& classes) {
    using Check = OptionSpec::Check;
    OptionSpec scenes = ListOption("scenes", "Explicit nuScenes scene names (comma separated)");
    scenes.excludes = "split";
    std::vector<OptionSpec> table = {
        Required(ChoiceOption("dataset", "Dataset format", {"kitti", "nuscenes"})),
        ExistingPath(Required(TextOption("dataroot", "Dataset root folder")),
                     OptionSpec::Path::kDirectory),
        TextOption("version", "nuScenes version folder (v1.0-mini, v1.0-trainval, ...)",
                   DatasetOptions{}.version),
        TextOption("split",
                   "nuScenes: mini_train, mini_val, train, val, test or a splits.json key; KITTI: "
                   "training (default) or testing"),
        scenes,
        ChoiceOption("time-part",
                     "nuScenes: only this part of each scene in time, by experiment --protocol "
                     "time's rule (the first 80 % of the samples train, 5 dropped, the rest test; "
                     "val-train / val-test split the train part again)",
                     TimePartNames()),
    };
    if (!with_filters) return table;
    table.push_back(ListOption("classes",
                               classes.empty()
                                   ? "Detection classes to keep, e.g. car,truck (default all)"
                                   : "Detection classes to keep, e.g. car,truck",
                               DefaultList(classes)));
    table.push_back(
        InRange(IntOption("min-visibility", "Keep nuScenes visibility level >= this (1-4)"), 0, 4));
    table.push_back(IntOption("min-lidar-points", "Keep annotations with num_lidar_pts >= this", {},
                              Check::kNonNegative));
    table.push_back(NumberOption(
        "max-distance", "Keep annotations within this BEV range of the LiDAR [m] (0 = all)", {},
        Check::kNonNegative));
    return table;
}

DatasetOptions DatasetOptionsOf(const OptionValues& values, DatasetOptions base) {
    DatasetOptions options = std::move(base);
    options.version = TextOf(values, "version", options.version);
    options.split = TextOf(values, "split", options.split);
    options.scenes = ListOf(values, "scenes", options.scenes);
    options.time.part = TextOf(values, "time-part", options.time.part);
    AnnotationFilter& filter = options.filter;
    filter.classes = ListOf(values, "classes", filter.classes);
    filter.min_visibility = int(IntOf(values, "min-visibility", filter.min_visibility));
    filter.min_lidar_points = int(IntOf(values, "min-lidar-points", filter.min_lidar_points));
    if (Given(values, "max-distance")) {
        const double distance = NumberOf(values, "max-distance", 0.0);
        filter.max_distance = distance > 0.0 ? distance : std::numeric_limits<double>::infinity();
    }
    options.past_scans.max_scans = int(IntOf(values, "past-scans", options.past_scans.max_scans));
    options.past_scans.max_age = NumberOf(values, "past-scan-age", options.past_scans.max_age);
    return options;
}

std::unique_ptr<Dataset> OpenDatasetOf(const OptionValues& values, DatasetOptions base) {
    return OpenDataset(TextOf(values, "dataset"), TextOf(values, "dataroot"),
                       DatasetOptionsOf(values, std::move(base)));
}

}  // namespace frustum3d
