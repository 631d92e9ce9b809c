#include "frustum3d/workflows/detect.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <numeric>
#include <stdexcept>

#include "frustum3d/core/base/parallel.hpp"
#include "frustum3d/core/base/timer.hpp"
#include "frustum3d/core/detector/class_settings.hpp"
#include "frustum3d/core/geometry/transform.hpp"
#include "frustum3d/core/segmentation/ground.hpp"

namespace frustum3d {

int MergeDuplicates(const DuplicateConfig& config, std::vector<DetectedObject>* objects) {
    if (!config.enabled || objects->size() < 2) return 0;
    std::vector<size_t> order(objects->size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
        return (*objects)[a].detection.score > (*objects)[b].detection.score;
    });
    const double max_d2 = config.max_centre_distance * config.max_centre_distance;
    std::vector<size_t> kept;
    for (const size_t i : order) {
        const DetectedObject& candidate = (*objects)[i];
        const bool duplicate = std::any_of(kept.begin(), kept.end(), [&](size_t k) {
            const DetectedObject& better = (*objects)[k];
            // Within one camera the proposals are distinct objects (a 2D detector's NMS has run);
            // only another camera's view of the same object is a duplicate.
            if (better.detection_class != candidate.detection_class ||
                better.camera_index == candidate.camera_index) {
                return false;
            }
            const Box3D& a = better.detection.box;
            const Box3D& b = candidate.detection.box;
            const double d2 = (a.center.head<2>() - b.center.head<2>()).squaredNorm();
            return d2 <= max_d2 || BevIou(a, b) >= config.min_bev_iou;
        });
        if (!duplicate) kept.push_back(i);
    }
    std::sort(kept.begin(), kept.end());  // back to proposal order
    std::vector<DetectedObject> result;
    result.reserve(kept.size());
    for (const size_t k : kept) result.push_back(std::move((*objects)[k]));
    const int dropped = int(objects->size() - result.size());
    *objects = std::move(result);
    return dropped;
}

std::vector<Proposal2D> DetectorInputs(const std::vector<Proposal>& proposals) {
    std::vector<Proposal2D> inputs;
    inputs.reserve(proposals.size());
    for (const Proposal& p : proposals)
        inputs.push_back({p.camera_index, p.box2d, p.score, p.detection_class});
    return inputs;
}

std::vector<PinholeCamera> CamerasOf(const Frame& frame) {
    std::vector<PinholeCamera> cameras;
    for (const CameraView& view : frame.cameras) cameras.push_back(view.camera);
    return cameras;
}

FrameDetections DetectFrame(const Frame& frame, size_t frame_index, const Detector& detector,
                            const ProposalFunction& propose, const DuplicateConfig& duplicates) {
    std::vector<Proposal> proposals = propose(frame);
    FrameDetections out;
    // A per-class detector answers only for the classes it has a model of.
    const auto served = std::stable_partition(
        proposals.begin(), proposals.end(),
        [&](const Proposal& p) { return detector.Serves(p.detection_class); });
    for (auto p = served; p != proposals.end(); ++p) ++out.unserved[p->detection_class];
    proposals.erase(served, proposals.end());
    std::vector<Detection> detections =
        detector.Detect(frame.points, CamerasOf(frame), DetectorInputs(proposals), &out.times,
                        DetectorContextOf(frame));
    out.frame_index = frame_index;
    out.token = frame.token;
    out.scene = frame.scene;
    out.timestamp = frame.timestamp;
    out.T_global_lidar = frame.T_global_lidar;
    out.proposals = int(proposals.size());
    for (size_t i = 0; i < proposals.size(); ++i) {
        DetectedObject object;
        object.detection_class = proposals[i].detection_class;
        object.camera_index = proposals[i].camera_index;
        object.camera_name = proposals[i].camera_name;
        object.box2d = proposals[i].box2d;
        object.score_2d = proposals[i].score;
        object.annotation_index = proposals[i].annotation_index;
        object.detection = std::move(detections[i]);
        out.objects.push_back(std::move(object));
    }
    out.merged = MergeDuplicates(duplicates, &out.objects);
    return out;
}

std::vector<IndexedCloud> PastClouds(const Frame& frame, const HeightBand& band) {
    const Transform T_lidar_global = frame.T_global_lidar.inverse(Eigen::Isometry);
    std::vector<IndexedCloud> past;
    for (const PastScan& scan : frame.past_scans) {
        const Transform T_lidar_past = T_lidar_global * scan.T_global_lidar;
        Points moved = (T_lidar_past.linear().cast<float>() * scan.points).colwise() +
                       T_lidar_past.translation().cast<float>();
        // Kept in place, in order: NaN points stay (the index leaves them out).
        Eigen::Index kept = 0;
        for (Eigen::Index i = 0; i < moved.cols(); ++i) {
            const double z = moved(2, i);
            if (z < band.z0 || z > band.z1) continue;
            if (kept != i) moved.col(kept) = moved.col(i);
            ++kept;
        }
        moved.conservativeResize(3, kept);
        past.emplace_back(std::move(moved), 1e-6 * double(frame.timestamp - scan.timestamp));
    }
    return past;
}

namespace {

/// The plane's z under `at` [m]; NaN beyond the range the plane was fitted on (farther out a
/// slight tilt is tens of centimetres) or where it has none.
double GroundHeightUnder(const GroundPlane& plane, const GroundConfig& config,
                         const Eigen::Vector3d& at) {
    if (at.head<2>().norm() > config.fit_range) return std::numeric_limits<double>::quiet_NaN();
    return plane.HeightAt(at.x(), at.y());
}

}  // namespace

std::vector<ScanVelocity> ScanVelocitiesOf(const Frame& frame, const std::vector<Box3D>& boxes,
                                           const std::vector<std::string>& classes,
                                           const TrackerConfig& tracker,
                                           const ScanMotionConfig& config,
                                           const GroundConfig& ground_config) {
    if (classes.size() != boxes.size()) {
        throw std::invalid_argument("ScanVelocitiesOf: one class per box");
    }
    std::vector<ScanVelocity> out(boxes.size());
    if (frame.past_scans.empty()) return out;
    std::vector<double> max_speeds;
    for (const std::string& c : classes) max_speeds.push_back(MotionOfClass(tracker, c).max_speed);
    if (std::none_of(max_speeds.begin(), max_speeds.end(), [](double v) { return v > 0.0; })) {
        return out;
    }
    const IndexedCloud current(frame.points);
    // The road under each box: a box's own bottom may lie below it.
    const GroundPlane ground = FitGroundPlane(frame.points, ground_config);
    std::vector<Box3D> moving;
    std::vector<double> grounds(boxes.size()), moving_grounds;
    for (size_t i = 0; i < boxes.size(); ++i) {
        grounds[i] = GroundHeightUnder(ground, ground_config, boxes[i].center);
        if (max_speeds[i] <= 0.0) continue;
        moving.push_back(boxes[i]);
        moving_grounds.push_back(grounds[i]);
    }
    const std::vector<IndexedCloud> past =
        PastClouds(frame, ScanHeightBand(moving, moving_grounds, config));
    const Eigen::Matrix2d R_global_lidar = frame.T_global_lidar.linear().topLeftCorner<2, 2>();
    for (size_t i = 0; i < boxes.size(); ++i) {
        // A walker's or a cycle's top is most of what the sensor sees of it; a vehicle's roof
        // only rings (docs/ACCURACY.md).
        ScanMotionConfig box_config = config;
        if (!SegmentationOf(classes[i]).vehicle) box_config.top_clearance = 0.0;
        const ScanMotion motion =
            EstimateScanMotion(current, boxes[i], past, max_speeds[i], box_config, grounds[i]);
        out[i].match = motion.match;
        out[i].points = motion.scans > 0 ? motion.points : -1;
        if (motion.known) out[i].velocity_global = R_global_lidar * motion.velocity;
    }
    return out;
}

void MeasureScanVelocities(const Frame& frame, const TrackerConfig& tracker,
                           const ScanMotionConfig& config, const GroundConfig& ground,
                           FrameDetections* detections) {
    if (frame.past_scans.empty() || detections->objects.empty()) return;
    const Stopwatch watch;
    std::vector<Box3D> boxes;
    std::vector<std::string> classes;
    for (const DetectedObject& o : detections->objects) {
        boxes.push_back(o.detection.box);
        classes.push_back(o.detection_class);
    }
    const std::vector<ScanVelocity> measured =
        ScanVelocitiesOf(frame, boxes, classes, tracker, config, ground);
    for (size_t i = 0; i < measured.size(); ++i) {
        detections->objects[i].scan_velocity_global = measured[i].velocity_global;
        detections->objects[i].scan_match = measured[i].match;
        detections->objects[i].scan_points = measured[i].points;
    }
    detections->times.motion_ms += watch.Milliseconds();
}

DetectRunResult DetectDataset(const Dataset& dataset, const Detector& detector,
                              const ProposalFunction& propose, const DetectRunConfig& config,
                              const std::function<void(size_t, size_t)>& progress) {
    const Stopwatch watch;
    const size_t n = dataset.NumFrames();
    DetectRunResult result;
    result.frames.resize(n);
    ParallelFor(
        n, config.threads,
        [&](size_t f) {
            const Frame frame = dataset.LoadFrame(f, true);
            result.frames[f] = DetectFrame(frame, f, detector, propose, config.duplicates);
            if (config.scan_velocity) {
                MeasureScanVelocities(frame, config.tracker, config.scan_motion,
                                      detector.config().ground, &result.frames[f]);
            }
        },
        progress);
    for (size_t f = 0; f < n; ++f) {
        result.times.Add(result.frames[f].times);
        result.proposals += result.frames[f].proposals;
        result.merged += result.frames[f].merged;
        result.detections += int(result.frames[f].objects.size());
        for (const auto& [name, count] : result.frames[f].unserved) result.unserved[name] += count;
    }
    if (config.track) {
        TrackObjects(
            config.tracker, &result,
            {config.heading_min_speed, config.pedestrian_heading_min_speed, config.heading_votes});
    }
    result.seconds = watch.Seconds();
    return result;
}

int KeepFrames(const std::set<std::string>& tokens, DetectRunResult* run) {
    const size_t before = run->frames.size();
    std::vector<FrameDetections> kept;
    run->proposals = run->detections = run->merged = 0;
    run->times = StageTimes{};
    run->unserved.clear();
    for (FrameDetections& frame : run->frames) {
        if (!tokens.count(frame.token)) continue;
        run->times.Add(frame.times);
        run->proposals += frame.proposals;
        run->detections += int(frame.objects.size());
        run->merged += frame.merged;
        for (const auto& [name, count] : frame.unserved) run->unserved[name] += count;
        kept.push_back(std::move(frame));
    }
    run->frames = std::move(kept);
    return int(before - run->frames.size());
}

namespace {

Eigen::Vector2d GlobalHeading(const Transform& T_global_lidar, double yaw) {
    return (T_global_lidar.linear() * Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0.0)).head<2>();
}

// The box's heading set to the direction of a motion faster than min_speed; false when the
// motion says nothing. Not only the end: a moving object goes where it faces, and the motion's
// direction is surer than the regressed axis (a walker's box is near square; docs/ACCURACY.md).
bool HeadingFromMotion(const Transform& T_global_lidar, double min_speed, DetectedObject* o) {
    if (!(min_speed > 0.0) || !o->velocity_known) return false;
    if (!(o->velocity_global.norm() > min_speed)) return false;
    o->detection.box.yaw = TransformYaw(T_global_lidar.linear().transpose(),
                                        std::atan2(o->velocity_global.y(), o->velocity_global.x()));
    o->detection.heading_source = HeadingSource::kMotion;
    return true;
}

// A track's running vote on which end of its boxes is the front.
struct HeadingVote {
    Eigen::Vector2d front = Eigen::Vector2d::Zero();  ///< the voted front (global, unit)
    double weight = 0.0;                              ///< the votes' sum for it (>= 0)
};

// A motion-turned box's weight: surer than any margin of the check (at most pi).
constexpr double kMotionVote = 2.0 * std::numbers::pi;
// A box without the check's evidence still counts a little, so that ties go to the majority.
constexpr double kLeastVote = 0.05;

// Adds the box's vote to its track's and turns the box to the voted end. Boxes whose axis is
// more than 45 degrees off the track's neither vote nor turn (a turn, or a wrong axis). A box its
// motion turned sets the front, whatever the votes before it said.
void VoteHeading(const Transform& T_global_lidar, double vote, bool moved, HeadingVote* track,
                 DetectedObject* o) {
    Box3D& box = o->detection.box;
    const Eigen::Vector2d heading = GlobalHeading(T_global_lidar, box.yaw).normalized();
    if (moved) {
        *track = {heading, std::max(track->weight, kMotionVote)};
        return;
    }
    if (track->weight <= 0.0) {
        *track = {heading, vote};
        return;
    }
    const double agreement = heading.dot(track->front);
    if (std::abs(agreement) < std::sqrt(0.5)) return;
    // The vote moves the front towards or away from this box's end, by its weight.
    const double signed_weight = track->weight + (agreement > 0.0 ? vote : -vote);
    const Eigen::Vector2d aligned = agreement > 0.0 ? heading : Eigen::Vector2d(-heading);
    track->front = (signed_weight >= 0.0 ? aligned : Eigen::Vector2d(-aligned));
    track->weight = std::abs(signed_weight);
    if (track->front.dot(heading) < 0.0) box.yaw = WrapAngle(box.yaw + std::numbers::pi);
}

}  // namespace

int TrackObjects(const TrackerConfig& config, DetectRunResult* run,
                 const TrackHeadingConfig& heading) {
    std::map<std::string, std::vector<FrameDetections*>> scenes;
    for (FrameDetections& frame : run->frames) scenes[frame.scene].push_back(&frame);
    int tracked = 0, next_id = 0;
    for (auto& [scene, frames] : scenes) {
        std::stable_sort(frames.begin(), frames.end(),
                         [](const FrameDetections* a, const FrameDetections* b) {
                             return a->timestamp < b->timestamp;
                         });
        bool increasing = true;
        for (size_t k = 1; k < frames.size(); ++k) {
            increasing = increasing && frames[k]->timestamp > frames[k - 1]->timestamp;
        }
        if (!increasing) continue;
        ++tracked;
        Tracker tracker(config);
        std::map<int, HeadingVote> votes;
        int scene_ids = 0;
        for (FrameDetections* frame : frames) {
            std::vector<TrackInput> inputs;
            for (const DetectedObject& o : frame->objects) {
                const Eigen::Vector3d centre = frame->T_global_lidar * o.detection.box.center;
                inputs.push_back({centre.head<2>(), o.detection_class, o.detection.score,
                                  o.scan_velocity_global, o.scan_points});
            }
            const std::vector<TrackOutput> tracks =
                tracker.Update(1e-6 * double(frame->timestamp), inputs);
            for (size_t i = 0; i < tracks.size(); ++i) {
                DetectedObject& o = frame->objects[i];
                o.track_id = tracks[i].track_id < 0 ? -1 : next_id + tracks[i].track_id;
                o.velocity_global = tracks[i].velocity;
                o.velocity_known = tracks[i].velocity_known;
                const bool pedestrian = o.detection_class == "pedestrian";
                // A static class's slope is its boxes' jitter: it never turns.
                const bool moves = MotionOfClass(config, o.detection_class).max_speed > 0.0;
                const bool moved =
                    moves && HeadingFromMotion(
                                 frame->T_global_lidar,
                                 pedestrian ? heading.pedestrian_min_speed : heading.min_speed, &o);
                if (heading.votes && !pedestrian && o.track_id >= 0) {
                    const double vote = std::max(kLeastVote, o.detection.front_margin);
                    VoteHeading(frame->T_global_lidar, vote, moved, &votes[o.track_id], &o);
                }
                scene_ids = std::max(scene_ids, tracks[i].track_id + 1);
            }
        }
        next_id += scene_ids;
    }
    return tracked;
}

}  // namespace frustum3d
