#pragma once
// The interface every dataset implements, and the factory the CLI uses.

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "frustum3d/datasets/frame.hpp"
#include "frustum3d/datasets/plausibility.hpp"

namespace frustum3d {

/// A part of every scene in time, the time protocol's rule (SplitByTime of experiment --protocol
/// time): of a scene's n samples in time order the first floor(train_fraction n) are "train", the
/// next `gap` are dropped and the rest are "test"; "val-train" and "val-test" split the train part
/// again by the same rule (the validation split). Empty: every sample.
struct TimePart {
    std::string part;  ///< "", "train", "test", "val-train" or "val-test"
    double train_fraction = 0.8;
    int gap = 5;
    /// Also keep the samples before the part (from the scene's start), e.g. as a tracker's
    /// history.
    bool from_scene_start = false;
};

/// The names TimePart::part accepts ("" excluded).
const std::vector<std::string>& TimePartNames();

/// The samples [begin, end) of a scene of `samples` samples (in time order) that `time` keeps.
/// Throws std::invalid_argument for an unknown part or a fraction outside (0, 1), gap < 0.
std::pair<size_t, size_t> TimePartRange(size_t samples, const TimePart& time);

/// Which earlier LiDAR scans a frame carries (Frame::past_scans): nuScenes follows the LIDAR_TOP
/// sample_data's `prev` chain, as the devkit's multi-sweep loader does, through sweeps and earlier
/// keyframes alike; the chain ends at a scan whose file is absent (keyframe-only copies of
/// nuScenes have no sweep files). KITTI frames have none.
struct PastScanOptions {
    int max_scans = 0;  ///< at most this many (0: none, and the sweeps are not kept)
    /// None older than this before the frame [s]: five scans at 10 Hz, ten at 20 Hz, with room for
    /// the stamps' jitter.
    double max_age = 0.55;
};

struct DatasetOptions {
    std::string version = "v1.0-mini";  ///< nuScenes version folder; ignored for KITTI
    std::string split;                  ///< official or splits.json split; KITTI: training|testing
    std::vector<std::string> scenes;    ///< explicit scene names (nuScenes); overrides split
    TimePart time;                      ///< nuScenes: a time part of each scene (KITTI: refused)
    AnnotationFilter filter;            ///< which annotations frames carry
    PastScanOptions past_scans;         ///< earlier LiDAR scans with each frame (nuScenes)
    /// Values that parse but cannot be real: errors or skipped annotations (plausibility.hpp).
    PlausibilityLimits plausibility;
};

class Dataset {
  public:
    virtual ~Dataset() = default;
    /// "kitti" or "nuscenes".
    virtual std::string Name() const = 0;
    /// The selected scenes, in order.
    virtual std::vector<std::string> SceneNames() const = 0;
    /// Number of selected frames (keyframe samples for nuScenes).
    virtual size_t NumFrames() const = 0;
    /// Frame `index` with cameras and filtered annotations; reads the point cloud when
    /// `with_points`. Thread-safe. Throws DatasetError for a missing or damaged file.
    virtual Frame LoadFrame(size_t index, bool with_points = true) const = 0;
    /// The annotations skipped for impossible values (PlausibilityLimits) so far: nuScenes finds
    /// them all when it is opened, KITTI as LoadFrame reads each label file. Each is also noted
    /// in ProcessSkipLog().
    virtual const SkipLog& Skipped() const;
};

/// Opens "kitti" or "nuscenes" at `dataroot`. Throws DatasetError for a bad dataroot or
/// std::invalid_argument for an unknown dataset name.
std::unique_ptr<Dataset> OpenDataset(const std::string& name, const std::string& dataroot,
                                     const DatasetOptions& options);

}  // namespace frustum3d
