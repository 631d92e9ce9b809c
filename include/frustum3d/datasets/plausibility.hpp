#pragma once
// Values that parse but cannot be real: the limits a dataset checks when it is opened or a frame
// is loaded, and the log of the annotations skipped for them (docs/RELIABILITY.md).
//
// Impossible calibration or motion (a principal point far outside the image, an ego pose that
// jumps faster than any car drives, samples of a scene at the same time) is an error naming the
// file and the record: every frame it touches would be wrong. (KITTI, whose image size comes
// from another file than its calibration, notes a principal point outside the image instead.) An
// impossible annotation (a box 80 m long, a box 2 km from the sensor) is skipped, counted and named
// in SkipLog: one label does not spoil the rest of its frame.

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "frustum3d/core/base/types.hpp"
#include "frustum3d/core/geometry/box3d.hpp"

namespace frustum3d {

/// The plausibility limits (DatasetOptions::plausibility). The defaults are far beyond real road
/// users and sensors; each is in the units its comment says.
struct PlausibilityLimits {
    /// A box's width or length [m]: road users are at most ~25 m (an articulated bus 18.75 m,
    /// a semi-trailer truck ~ 20 m; nuScenes' largest trailer boxes ~ 17 m). Larger: skipped.
    double max_box_side = 30.0;
    /// A box's height [m]: at most ~ 5 m for road users (PandaSet's tallest box is 7.5 m).
    /// Higher: skipped.
    double max_box_height = 12.0;
    /// A box centre's bird's-eye distance from the LiDAR [m]: beyond any automotive LiDAR's
    /// range (~ 250 m); real labels stop near 100 m. Farther: skipped.
    double max_range = 500.0;
    /// The ego vehicle's speed between two poses [m/s] (70 m/s = 252 km/h). Faster between two
    /// LIDAR_TOP keyframes of a scene, or between a sample's LIDAR_TOP and camera poses: error.
    double max_ego_speed = 70.0;
    /// Added to max_ego_speed x dt [m]: the poses' jitter, and poses at (nearly) the same time.
    double ego_pose_slack = 1.0;
    /// The principal point (cx, cy) must lie within [-m W, (1 + m) W] x [-m H, (1 + m) H] for an
    /// image of W x H pixels (m = this fraction): a cropped image moves it off-centre, never half
    /// an image beyond its border. Outside: error.
    double principal_point_margin = 0.5;
};

/// Throws std::invalid_argument when a limit is not a positive finite number.
void CheckPlausibilityLimits(const PlausibilityLimits& limits);

/// Why an annotation is skipped.
enum class ImplausibleKind {
    kNone = 0,
    kBoxSize,
    kRange,
    /// KITTI only: a principal point far outside the frame's image (noted, the frame is kept).
    kCalibration,
};

/// What is impossible about `box` (in the LiDAR frame, so its centre's distance is its range),
/// e.g. "box 2 x 80 x 3 m (w x l x h): a side over 30 m (max_box_side)"; empty when nothing is.
/// `kind` (optional) says which limit it broke.
std::string ImplausibleBoxProblem(const Box3D& box, const PlausibilityLimits& limits,
                                  ImplausibleKind* kind = nullptr);

/// What is impossible about the principal point of `K` for a `width` x `height` image, e.g.
/// "principal point (5000.0, 450.0) px is far outside the 1600 x 900 image (...)"; empty when it
/// lies within the margin.
std::string PrincipalPointProblem(const Eigen::Matrix3d& K, int width, int height,
                                  const PlausibilityLimits& limits);

/// Throws DatasetError(path, record + ": " + PrincipalPointProblem) when there is a problem.
void CheckPrincipalPoint(const Eigen::Matrix3d& K, int width, int height,
                         const PlausibilityLimits& limits, const std::string& path,
                         const std::string& record);

/// The problem when the ego moved from `from` (at `from_us`) to `to` (at `to_us`, [us]) faster
/// than the limits allow, e.g. "the ego moves 1000.0 m in 0.500 s (2000 m/s; max_ego_speed 70
/// m/s)"; empty when it did not.
std::string EgoJumpProblem(const Eigen::Vector3d& from, int64_t from_us, const Eigen::Vector3d& to,
                           int64_t to_us, const PlausibilityLimits& limits);

/// The annotations a dataset skipped for impossible values, by file and record. Thread-safe. A
/// record noted twice (a frame loaded again) counts once.
class SkipLog {
  public:
    /// Notes that `record` of `file` was skipped for `problem` (of `kind`).
    void Note(const std::string& file, const std::string& record, ImplausibleKind kind,
              const std::string& problem);
    /// How many records were skipped (of `kind`; kNone: all).
    size_t Count(ImplausibleKind kind = ImplausibleKind::kNone) const;
    /// One line per file: "impossible values in 3 records of FILE: 2 box size (max_box_side,
    /// max_box_height) skipped, 1 range (max_range) skipped; e.g. RECORD: PROBLEM; ..." naming
    /// at most kNamed records.
    std::vector<std::string> Summary() const;

    static constexpr size_t kNamed = 5;

  private:
    struct Entry {
        ImplausibleKind kind;
        std::string problem;
    };
    mutable std::mutex mutex_;
    std::map<std::string, std::map<std::string, Entry>> skipped_;  // file -> record -> why
};

/// Every dataset's skips in this process, so that a command can say them once at its end
/// (the CLI does, on stderr) whichever datasets it opened.
SkipLog& ProcessSkipLog();

}  // namespace frustum3d
