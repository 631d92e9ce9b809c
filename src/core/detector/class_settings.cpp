#include "frustum3d/core/detector/class_settings.hpp"

#include <algorithm>
#include <array>

namespace frustum3d {
namespace {

struct ClassRow {
    std::string_view name;
    ClassSize size;
    ClassSegmentation segmentation;
};

// Sizes: nuScenes training means, rounded. Segmentation of the small classes: a radius about half
// the object's smaller horizontal size plus the LiDAR's ring spacing at 10-20 m, and core points
// in proportion to the visible area against a car's (20 at the reference depth).
constexpr std::array<ClassRow, 10> kClasses = {{
    {"car", {1.95, 4.60, 1.73}, {true, 1.75, 20}},
    {"truck", {2.46, 6.74, 2.73}, {true, 1.75, 20}},
    {"bus", {2.94, 10.05, 3.47}, {true, 1.75, 20}},
    {"trailer", {2.87, 12.01, 3.82}, {true, 1.75, 20}},
    {"construction_vehicle", {2.73, 6.38, 3.13}, {true, 1.75, 20}},
    {"pedestrian", {0.66, 0.73, 1.76}, {false, 0.6, 5}},
    {"motorcycle", {0.76, 2.10, 1.44}, {false, 0.8, 6}},
    {"bicycle", {0.60, 1.68, 1.27}, {false, 0.8, 5}},
    {"traffic_cone", {0.40, 0.40, 1.06}, {false, 0.4, 3}},
    {"barrier", {2.49, 0.49, 0.98}, {false, 0.8, 5}},
}};

const ClassRow* Find(std::string_view detection_class) {
    for (const ClassRow& row : kClasses) {
        if (row.name == detection_class) return &row;
    }
    return nullptr;
}

}  // namespace

ClassSize TypicalSize(std::string_view detection_class) {
    const ClassRow* row = Find(detection_class);
    return row != nullptr ? row->size : ClassSize{};
}

ClassSegmentation SegmentationOf(std::string_view detection_class) {
    const ClassRow* row = Find(detection_class);
    return row != nullptr ? row->segmentation : ClassSegmentation{};
}

DetectorConfig ClassConfig(const DetectorConfig& base, std::string_view detection_class) {
    DetectorConfig config = base;
    config.classes.clear();
    // Cars keep the detector's own settings: they were chosen on cars.
    if (!base.class_settings || detection_class == "car") return config;
    const ClassSegmentation segmentation = SegmentationOf(detection_class);
    if (!segmentation.vehicle) {
        // The front check reads a vehicle's cabin; a walker's or a cycle's front it got wrong
        // more often than the learners (docs/ACCURACY.md).
        config.front_choice.min_points = 0;
        config.axis_choice.min_points = 0;  // a walker's box is near square
        config.dbscan.eps = segmentation.eps;
        config.dbscan.min_samples = segmentation.min_samples;
        config.dbscan.min_samples_far =
            std::min(config.dbscan.min_samples_far, segmentation.min_samples);
    }
    // The amodal anchor grows the visible rectangle to the class's size (longer side first).
    const ClassSize size = TypicalSize(detection_class);
    config.anchor_length = std::max(size.l, size.w);
    config.anchor_width = std::min(size.l, size.w);
    return config;
}

}  // namespace frustum3d
