#pragma once
// The nuScenes detection submission format (nuscenes-devkit eval/detection/README, "Results
// format"): {"meta": {...}, "results": {sample_token: [sample_result, ...]}}, every box in the
// global frame. Reading validates as the devkit does (and names the file and the problem);
// writing goes through a temporary file and a rename.

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "frustum3d/core/base/types.hpp"
#include "frustum3d/core/geometry/box3d.hpp"

namespace frustum3d {

/// One box of the detection evaluation in the global frame: a submission's sample_result or a
/// ground-truth annotation (the devkit's DetectionBox).
struct NuScenesBox {
    std::string sample_token;
    Eigen::Vector3d translation = Eigen::Vector3d::Zero();  ///< box centre, global [m]
    Eigen::Vector3d size = Eigen::Vector3d::Ones();         ///< w, l, h [m]
    std::array<double, 4> rotation = {1.0, 0.0, 0.0, 0.0};  ///< global quaternion (w, x, y, z)
    Eigen::Vector2d velocity = Eigen::Vector2d::Zero();     ///< global (vx, vy) [m/s]; NaN unknown
    std::string detection_name;                             ///< one of kDetectionClasses
    double detection_score = -1.0;                          ///< ground truth: -1
    std::string attribute_name;                             ///< "" when none
    int num_pts = -1;  ///< ground truth: num_lidar_pts + num_radar_pts; predictions: -1
};

/// The boxes of one sample.
struct NuScenesSampleBoxes {
    std::string sample_token;
    std::vector<NuScenesBox> boxes;
};

/// The "meta" record: which inputs the method used.
struct NuScenesSubmissionMeta {
    bool use_camera = false;
    bool use_lidar = false;
    bool use_radar = false;
    bool use_map = false;
    bool use_external = false;
};

struct NuScenesSubmission {
    NuScenesSubmissionMeta meta;
    std::vector<NuScenesSampleBoxes> results;  ///< in file order
};

/// What ReadNuScenesSubmission checks beyond the format.
struct NuScenesSubmissionCheck {
    /// The samples of the evaluated split: the results must hold exactly these (an empty list
    /// skips the check). The devkit also refuses missing and extra samples.
    std::vector<std::string> sample_tokens;
    int max_boxes_per_sample = 500;  ///< the devkit's limit
};

/// The eight attribute names of nuScenes.
inline constexpr std::array<std::string_view, 8> kNuScenesAttributes = {
    "cycle.with_rider",    "cycle.without_rider",
    "pedestrian.moving",   "pedestrian.sitting_lying_down",
    "pedestrian.standing", "vehicle.moving",
    "vehicle.parked",      "vehicle.stopped"};

/// The attributes a detection class can have (devkit detection_name_to_rel_attributes): vehicles
/// vehicle.{moving, parked, stopped}, bicycle/motorcycle cycle.{with_rider, without_rider},
/// pedestrian pedestrian.{moving, sitting_lying_down, standing}, barrier and traffic_cone none.
/// Throws std::invalid_argument for an unknown class.
std::vector<std::string> NuScenesClassAttributes(std::string_view detection_class);

/// The usual attribute of a class when a method does not estimate one: car, truck, trailer,
/// construction_vehicle "vehicle.parked"; bus "vehicle.moving"; pedestrian "pedestrian.moving";
/// motorcycle, bicycle "cycle.without_rider"; barrier, traffic_cone "". Throws
/// std::invalid_argument for an unknown class.
std::string DefaultAttribute(std::string_view detection_class);

/// Speeds above which an object counts as moving [m/s]: well above the ~0.3 m/s that a tracked
/// parked car's centre noise gives (Tracker), below a walking pedestrian.
inline constexpr double kVehicleMovingSpeed = 1.0;
inline constexpr double kCycleRiddenSpeed = 1.0;
inline constexpr double kPedestrianMovingSpeed = 0.5;

/// The attribute of a detection from its class and estimated global speed: vehicles
/// vehicle.moving above kVehicleMovingSpeed, else vehicle.parked (bus: vehicle.stopped); bicycle,
/// motorcycle cycle.with_rider above kCycleRiddenSpeed, else cycle.without_rider; pedestrian
/// pedestrian.moving above kPedestrianMovingSpeed, else pedestrian.standing; barrier,
/// traffic_cone "". DefaultAttribute when the speed is not known. Throws std::invalid_argument
/// for an unknown class.
std::string AttributeFromSpeed(std::string_view detection_class, double speed, bool known);

/// Whether a submitted attribute is acceptable for the class: "" always (the devkit then counts
/// it as wrong wherever the ground truth has one); else a nuScenes attribute that the class can
/// have, or any nuScenes attribute for barrier and traffic_cone (ignored there).
bool IsValidAttributeFor(std::string_view detection_class, std::string_view attribute);

/// A LiDAR-frame box as a global submission box. The centre goes through T_global_lidar; the
/// heading vector goes through its full rotation (the LiDAR is tilted by 1-2 degrees) and the
/// rotation is the yaw-only quaternion about global z of its horizontal direction, as nuScenes
/// boxes are yaw-only in the global frame. Size is (w, l, h); no attribute means
/// DefaultAttribute(detection_class). Throws std::invalid_argument for an
/// invalid box, an unknown class, a non-finite score or velocity, or an attribute the class cannot
/// have.
NuScenesBox SubmissionBoxFromLidar(const Box3D& box_lidar, const Transform& T_global_lidar,
                                   const std::string& sample_token,
                                   const std::string& detection_class, double score,
                                   const Eigen::Vector2d& velocity_global = Eigen::Vector2d::Zero(),
                                   const std::optional<std::string>& attribute = std::nullopt);

/// The largest submission read [bytes]: 1 GiB. The devkit's cap of 500 boxes a sample over the
/// 6008 samples of v1.0-test is 3 M boxes, ~0.8 GiB of JSON at ~270 bytes a box; 10^5 samples of 10
/// boxes are ~0.25 GiB. Reading takes the text, simdjson's DOM and the boxes, about 5 bytes a
/// byte of JSON (1.26 GiB peak RSS measured for those 10^5 samples), so ~5 GiB at the limit.
inline constexpr size_t kMaxSubmissionBytes = size_t(1) << 30;

/// Reads a submission file with simdjson and validates it: an object with "meta" (an object;
/// its use_* fields must be booleans where present) and "results" (an object of sample token ->
/// list of boxes); every box has sample_token (equal to its key), translation [3], size [3] > 0,
/// rotation [4] (a quaternion w, x, y, z of unit norm within 1e-3), velocity [2], all finite
/// numbers, a known detection_name, a detection_score in [0, 1] (-1: ground truth), and an
/// attribute_name valid for the class (IsValidAttributeFor); num_pts is optional (an integer);
/// other fields are ignored. No sample appears twice, no sample has more than
/// `check.max_boxes_per_sample` boxes, and the samples are exactly `check.sample_tokens` (when
/// given). Throws DatasetError naming the file, the sample and box, and the problem, and for a file
/// larger than kMaxSubmissionBytes.
NuScenesSubmission ReadNuScenesSubmission(const std::string& path,
                                          const NuScenesSubmissionCheck& check = {});

/// The same from text in memory; `name` stands for the file in error messages.
NuScenesSubmission ParseNuScenesSubmission(const std::string& json, const std::string& name,
                                           const NuScenesSubmissionCheck& check = {});

/// The submission as JSON text in the official format (samples and boxes in order; numbers with
/// full precision). Throws std::invalid_argument for a non-finite number (JSON has no NaN: a
/// method that does not estimate velocity writes 0), an unknown class or a bad attribute.
std::string NuScenesSubmissionToJson(const NuScenesSubmission& submission);

/// Writes NuScenesSubmissionToJson atomically (WriteFileAtomic).
void WriteNuScenesSubmission(const std::string& path, const NuScenesSubmission& submission);

}  // namespace frustum3d
