#pragma once
// Detection over a dataset: proposals from any source, all four steps of the method per frame
// (frames in parallel), and one box per object where several cameras (or proposals) saw it.

#include <functional>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "frustum3d/core/detector/detector.hpp"
#include "frustum3d/core/segmentation/ground.hpp"
#include "frustum3d/core/tracking/scan_motion.hpp"
#include "frustum3d/core/tracking/tracker.hpp"
#include "frustum3d/datasets/dataset.hpp"
#include "frustum3d/proposals/proposal.hpp"
#include "frustum3d/workflows/workflows.hpp"

namespace frustum3d {

/// One scored 3D box and where it came from.
struct DetectedObject {
    std::string detection_class;  ///< of the 2D proposal
    int camera_index = -1;        ///< into Frame::cameras
    std::string camera_name;
    Box2D box2d;                ///< the proposal [px]
    double score_2d = 1.0;      ///< the proposal's score
    int annotation_index = -1;  ///< matched ground truth, -1 when none
    Detection detection;        ///< box in the LiDAR frame, score, fallback flags, times
    /// Step 5 (TrackObjects): the track through the scene's samples, -1 when not tracked.
    int track_id = -1;
    Eigen::Vector2d velocity_global = Eigen::Vector2d::Zero();  ///< [m/s], zero when unknown
    bool velocity_known = false;
    /// Step 5a (MeasureScanVelocities): what the box's points show against the frame's past
    /// scans, global [m/s]; NaN when not measured (no past scans, a static class, too few points
    /// or no match). The tracker takes it as the box's velocity.
    Eigen::Vector2d scan_velocity_global{std::numeric_limits<double>::quiet_NaN(),
                                         std::numeric_limits<double>::quiet_NaN()};
    double scan_match = 0.0;  ///< ScanMotion::match (0 when not measured)
    int scan_points = -1;     ///< ScanVelocity::points (the tracker's TrackInput::points)
};

/// The detections of one frame.
struct FrameDetections {
    size_t frame_index = 0;
    std::string token;  ///< nuScenes sample token; KITTI frame id
    std::string scene;
    int64_t timestamp = 0;  ///< [us]
    Transform T_global_lidar = Transform::Identity();
    std::vector<DetectedObject> objects;
    int proposals = 0;  ///< proposals formed
    int merged = 0;     ///< boxes dropped as duplicates of a better-scored box
    StageTimes times;   ///< this frame's stage times
    /// Proposals of classes the (per-class) detector has no trained model of, per class: not
    /// counted in `proposals`.
    std::map<std::string, int> unserved;
};

struct DuplicateConfig {
    bool enabled = true;
    /// Two boxes of one class from two cameras are one object when their BEV centres are this
    /// close [m] ...
    double max_centre_distance = 1.0;
    /// ... or their BEV IoU reaches this.
    double min_bev_iou = 0.1;
};

struct DetectRunConfig {
    int threads = 0;  ///< frames in parallel (0 = all cores)
    DuplicateConfig duplicates;
    bool track = true;      ///< TrackObjects after detection (velocities, attributes, track ids)
    TrackerConfig tracker;  ///< its settings
    /// A tracked box moving faster than this takes its heading from its motion's direction [m/s]
    /// (0 = off; never a static class's). Cars look much alike from the front and the back; the
    /// way they move does not, and the motion's direction is surer than the regressed axis too.
    /// 2 m/s is several times the velocity's error on a 1.5 s window.
    double heading_min_speed = 2.0;
    /// The same for pedestrians [m/s] (0 = off): they walk at 1-1.5 m/s, under the vehicles'
    /// threshold, and their velocity from past scans is good to about 0.2 m/s, so a slower
    /// motion still stands above its error (docs/ACCURACY.md).
    double pedestrian_heading_min_speed = 0.5;
    /// A tracked box (not a pedestrian's) takes the end its track's boxes have voted for so far,
    /// each vote weighted by the front check's margin (Detection::front_margin), a box turned by
    /// its motion counting as a sure vote. A parked car seen first end-on and then from the side
    /// keeps the side view's answer. Off by default: without the front check's margins the votes
    /// only count boxes, which lost on PandaSet (docs/ACCURACY.md).
    bool heading_votes = false;
    /// Step 5a: each box's velocity from the frame's past LiDAR scans (when the dataset was
    /// opened with DatasetOptions::past_scans), searched up to its class's max_speed of
    /// `tracker`.
    bool scan_velocity = true;
    ScanMotionConfig scan_motion;
};

/// How TrackObjects may set boxes' headings (all off by default).
struct TrackHeadingConfig {
    double min_speed = 0.0;             ///< DetectRunConfig::heading_min_speed (0 = off)
    double pedestrian_min_speed = 0.0;  ///< DetectRunConfig::pedestrian_heading_min_speed
    bool votes = false;                 ///< DetectRunConfig::heading_votes
};

struct DetectRunResult {
    std::vector<FrameDetections> frames;  ///< in dataset order
    StageTimes times;                     ///< summed over frames
    int proposals = 0;
    int detections = 0;  ///< after merging
    int merged = 0;
    std::map<std::string, int> unserved;  ///< summed over frames (FrameDetections::unserved)
    double seconds = 0.0;                 ///< wall time including loading
};

/// Keeps, per class, the best-scored box of every group of duplicates (greedy, in descending
/// score; ties keep the earlier object). Only boxes from different cameras can be duplicates:
/// one camera's proposals are distinct objects. Returns the number dropped.
int MergeDuplicates(const DuplicateConfig& config, std::vector<DetectedObject>* objects);

/// The frame's past scans moved into its LiDAR frame (ego motion removed: the world stands
/// still), each with its age before the frame [s], for EstimateScanMotion; only their points
/// within `band` once moved (ScanHeightBand of the boxes to measure: the rest is never read).
std::vector<IndexedCloud> PastClouds(const Frame& frame, const HeightBand& band = {});

/// What step 5a measured for one box.
struct ScanVelocity {
    /// Global [m/s]; NaN when not measured.
    Eigen::Vector2d velocity_global{std::numeric_limits<double>::quiet_NaN(),
                                    std::numeric_limits<double>::quiet_NaN()};
    double match = 0.0;  ///< ScanMotion::match
    /// ScanMotion::points: how many of the box's points were compared with the past scans (those
    /// in the box grown by box_margin, from ground_clearance above the ground, for a vehicle whose
    /// top lies below the sensor up to top_clearance under its top, one per BEV voxel, at most
    /// max_points; 0 is a count); -1 when none could be (no past scan young enough, a
    /// static class, a box that is not finite). The tracker's TrackInput::points.
    int points = -1;
};

/// Step 5a for `boxes` (LiDAR frame) of `frame`, one class each: their velocities from the frame's
/// past scans, the search bounded by each class's max_speed under `tracker`
/// (MotionOfClass; static classes are not measured). The ground under each box is the frame's
/// plane fitted with `ground` (step 2's settings: DetectorConfig::ground), within its fit
/// range; no plane is fitted when no box's class moves. All unmeasured without past scans.
/// Throws std::invalid_argument unless there is one class per box.
std::vector<ScanVelocity> ScanVelocitiesOf(const Frame& frame, const std::vector<Box3D>& boxes,
                                           const std::vector<std::string>& classes,
                                           const TrackerConfig& tracker = {},
                                           const ScanMotionConfig& config = {},
                                           const GroundConfig& ground = {});

/// Step 5a: fills scan_velocity_global, scan_match and scan_points of every object of
/// `detections` (boxes of `frame`) by ScanVelocitiesOf; adds the time (the plane fit included)
/// to detections->times.motion_ms. Nothing happens for a frame without past scans.
void MeasureScanVelocities(const Frame& frame, const TrackerConfig& tracker,
                           const ScanMotionConfig& config, const GroundConfig& ground,
                           FrameDetections* detections);

/// Step 5: runs a Tracker through each scene's frames in time order on the boxes' global BEV
/// centres, filling track_id, velocity_global and velocity_known; a track id is unique in the
/// run. Online: a box's velocity uses only its own and earlier samples. Scenes whose timestamps
/// do not increase strictly (KITTI's unrelated frames, all stamped 0) are left untracked. With
/// heading_min_speed > 0, a box whose known velocity is faster than that takes the velocity's
/// direction as its heading; pedestrians' boxes do with pedestrian_min_speed instead, and static
/// classes (max_speed 0) never do. With votes, every other box then takes its track's voted end
/// (only when its axis is within 45 degrees of the track's; online: the votes of this and earlier
/// samples). All off by default here; DetectDataset passes DetectRunConfig's. Returns the number
/// of scenes tracked.
int TrackObjects(const TrackerConfig& config, DetectRunResult* run,
                 const TrackHeadingConfig& heading = {});

/// Keeps the frames whose token is in `tokens` (in order) and recounts proposals, detections,
/// merged duplicates and stage times over them; `seconds` stays the whole run's wall time. Returns
/// the number of frames dropped.
int KeepFrames(const std::set<std::string>& tokens, DetectRunResult* run);

/// The detector's inputs of proposals (camera, 2D box, score, class), in order.
std::vector<Proposal2D> DetectorInputs(const std::vector<Proposal>& proposals);

/// The frame's cameras as the detector takes them.
std::vector<PinholeCamera> CamerasOf(const Frame& frame);

/// All four steps on one loaded frame (`frame_index` in its dataset) with the proposals of
/// `propose` that the detector serves, then MergeDuplicates; no tracking. DetectDataset runs it on
/// every frame.
FrameDetections DetectFrame(const Frame& frame, size_t frame_index, const Detector& detector,
                            const ProposalFunction& propose, const DuplicateConfig& duplicates);

/// Runs `detector` on every frame of `dataset` with the proposals of `propose`.
DetectRunResult DetectDataset(const Dataset& dataset, const Detector& detector,
                              const ProposalFunction& propose, const DetectRunConfig& config,
                              const std::function<void(size_t, size_t)>& progress = {});

}  // namespace frustum3d
