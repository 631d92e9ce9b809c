#pragma once
// Class-aware settings for a per-class detector: a pedestrian or a traffic cone is not segmented
// like a bus. Each class's model starts from the detector's settings and changes only what the
// object's size makes different: the DBSCAN radius and core-point count, and the size prior.

#include <string_view>

#include "frustum3d/core/detector/detector_config.hpp"

namespace frustum3d {

/// A class's typical size [m]: w across, l along the heading, h up. Rounded means of the nuScenes
/// training annotations (the values detectors commonly use as anchors); a class this table does
/// not know gets a car's.
struct ClassSize {
    double w = 1.95, l = 4.6, h = 1.73;
};
ClassSize TypicalSize(std::string_view detection_class);

/// The segmentation of one class [m, points]: the DBSCAN radius and the core-point count at the
/// range adaptation's reference depth. Vehicles keep the detector's own (dbscan.eps,
/// dbscan.min_samples); smaller objects get a radius below their size (neighbours in a crowd or a
/// row of cones stay apart) and fewer points (a pedestrian at 20 m returns a few dozen).
struct ClassSegmentation {
    bool vehicle = true;  ///< car, truck, bus, trailer, construction_vehicle: the detector's own
    double eps = 1.75;
    int min_samples = 20;
};
ClassSegmentation SegmentationOf(std::string_view detection_class);

/// The settings of one class's model: `base` (without its class list) with, when
/// base.class_settings is on and the class is not a car (the base settings were chosen on cars),
/// the class's segmentation and its typical size as the amodal anchor, and for a class that is not
/// a vehicle no front check.
DetectorConfig ClassConfig(const DetectorConfig& base, std::string_view detection_class);

}  // namespace frustum3d
