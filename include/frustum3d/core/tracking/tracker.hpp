#pragma once
// Step 5 (beyond the paper): the same object across consecutive samples of a scene. Detections
// are associated with tracks greedily by BEV centre distance to each track's constant-velocity
// prediction, within a class-wise gate, and each track's velocity is the least-squares slope of
// its recent centres over time; a slope within the jitter of the centres reads as still. Online: an
// update uses only the current and earlier samples, so `detect` stays causal. The association also
// gives track ids (the nuScenes tracking format).

#include <deque>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "frustum3d/core/base/types.hpp"

namespace frustum3d {

/// How far a class's objects move: the association gate of a track is
/// centre_noise + (velocity known ? velocity_error : max_speed) x dt. Start from
/// DefaultClassMotion(name) when changing one value: a brace list of the first fields leaves the
/// rest at the vehicles' values.
struct ClassMotion {
    double centre_noise = 2.0;  ///< box centre error between two samples [m]
    /// Fastest plausible object of the class [m/s]: a track whose velocity is unknown (seen over
    /// less than min_velocity_span) takes a detection this fast at most.
    double max_speed = 30.0;
    double velocity_error = 3.0;  ///< speed change or velocity error a known track allows [m/s]
    /// A box centre's error along each axis, taken as independent between samples [m]: with the
    /// observation times it gives the velocity's standard error. A setting chosen on validation
    /// data (the still test's false alarms against slow movers), not a measured deviation.
    double centre_sigma = 0.5;
    /// A detection with fewer points than this (TrackInput::points, when known) and no velocity
    /// of its own stands for a measured zero, unless its track has a real measurement within
    /// velocity_window: a box fitted to a few points wanders by a metre between samples, so its
    /// slope is noise, and most such boxes are far parked cars (docs/ACCURACY.md). Its track is
    /// then still, predicted at its last centre with a known velocity's gate, so a fast far car
    /// seen this sparse at 2 Hz may start a new track each sample. 0 = off.
    int sparse_points = 5;
};

/// The motion of a detection class: vehicles 2 m / 30 m/s, centres 0.5 m, still under 5 points;
/// motorcycle, bicycle 1.5 m / 15 m/s, 0.3 m; pedestrian 1 m / 3 m/s (1.5 m/s of error), 0.1 m;
/// barrier, traffic_cone 1 m / 0 m/s (static), 0.2 m; other names the vehicle values. Only
/// vehicles read sparse boxes as still: a sparse walker or cyclist moves more often than not.
ClassMotion DefaultClassMotion(const std::string& detection_class);

struct TrackerConfig {
    /// A track that an update leaves unmatched more than this after it was last seen ends [s]
    /// (an occluded object keeps its id across gaps up to it). The gap is counted at updates:
    /// until one has left it unmatched, a track may still be matched, however long ago the
    /// previous update was.
    double max_gap = 1.5;
    /// The velocity is the slope over the track's centres of this recent span [s].
    double velocity_window = 1.5;
    /// Observations must span at least this long before a velocity is reported [s]; a shorter
    /// track reports zero velocity, marked unknown. 0.4 s was chosen on PandaSet validation with
    /// detector proposals; at 2 Hz the second keyframe passes either.
    double min_velocity_span = 0.4;
    /// A known velocity whose norm is smaller than this many of its per-axis standard errors
    /// (ClassMotion::centre_sigma, or from three centres on the centres' own scatter about the
    /// fitted line where that is wider, over the spread of the observation times) is reported as
    /// zero, the track as still: a parked car's centre wanders by half a metre between views, which
    /// two samples 0.5 s apart would read as 1 m/s. For centres that jitter exactly as centre_sigma
    /// says, a still object reads as moving in exp(-k^2 / 2) of the reports (4.4 % at 2.5); there
    /// is no hysteresis, so a track can pass between still and moving, and its velocity jumps
    /// from 0 to at least k standard errors. A still track's prediction is its last centre.
    /// 0 = off.
    double still_significance = 2.5;
    /// A measured velocity (TrackInput::measured_velocity) slower than this reads as still, and
    /// is reported as zero [m/s]: above the past-scan velocities of parked PandaSet cars, under
    /// the error of moving ones.
    double measured_still_speed = 0.2;
    /// Per-class motion; a class not listed gets DefaultClassMotion.
    std::vector<std::pair<std::string, ClassMotion>> motion;
};

/// The motion of a class under `config`: its entry in config.motion, else DefaultClassMotion.
ClassMotion MotionOfClass(const TrackerConfig& config, const std::string& detection_class);

/// A detection of one sample: its BEV centre in a fixed (global) frame.
struct TrackInput {
    Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< [m]
    std::string detection_class;
    double score = 1.0;  ///< higher scores are associated first among equal distances
    /// The detection's velocity measured on its own (from past LiDAR scans, ScanMotion) in the
    /// same frame [m/s]; NaN when not measured. A measured velocity is the track's, in place of
    /// the slope of its centres, from the track's first sample on.
    Eigen::Vector2d measured_velocity{std::numeric_limits<double>::quiet_NaN(),
                                      std::numeric_limits<double>::quiet_NaN()};
    /// The detection's points as step 5a counts them (ScanVelocity::points), -1 when unknown:
    /// fewer than its class's ClassMotion::sparse_points report still (ClassMotion).
    int points = -1;
};

/// What the tracker says about one detection.
struct TrackOutput {
    int track_id = -1;  ///< -1 for a detection with a non-finite position
    Eigen::Vector2d velocity = Eigen::Vector2d::Zero();  ///< [m/s], zero while unknown or still
    bool velocity_known = false;
    /// The velocity is known and within TrackerConfig::still_significance standard errors of
    /// zero (reported as zero).
    bool still = false;
    int observations = 0;  ///< samples the track has been seen in, this one included
};

/// Tracks of one scene. Not thread-safe; one per scene.
class Tracker {
  public:
    /// Throws std::invalid_argument for a non-positive gap or window, a negative or non-finite
    /// min_velocity_span, still_significance or measured_still_speed, and a negative or
    /// non-finite motion value.
    explicit Tracker(TrackerConfig config = {});

    /// Associates the detections of the sample at `time` [s] with the tracks and returns one
    /// output per detection (same order). Throws std::invalid_argument unless time is finite and
    /// greater than the previous update's.
    std::vector<TrackOutput> Update(double time, const std::vector<TrackInput>& detections);

    /// Tracks alive after the last update.
    size_t NumTracks() const { return tracks_.size(); }

  private:
    struct Observation {
        double time;
        Eigen::Vector2d position;
    };
    struct Track {
        int id;
        std::string detection_class;
        std::deque<Observation> history;  ///< within velocity_window of the last observation
        Eigen::Vector2d velocity = Eigen::Vector2d::Zero();  ///< the fitted slope [m/s]
        bool velocity_known = false;
        bool still = false;  ///< the slope is within the centres' jitter
        int observations = 0;
        /// The last measured velocity and when it was measured (NaN time: never).
        Eigen::Vector2d measured = Eigen::Vector2d::Zero();
        double measured_time = std::numeric_limits<double>::quiet_NaN();
        bool measured_sparse = false;  ///< that measurement was a sparse box's zero
        /// The velocity it reports and predicts with: zero while still.
        Eigen::Vector2d Motion() const { return still ? Eigen::Vector2d::Zero() : velocity; }
    };
    ClassMotion MotionOf(const std::string& detection_class) const;
    void Observe(Track* track, double time, const TrackInput& input) const;
    void FitSlope(Track* track, double time, const Eigen::Vector2d& position) const;

    TrackerConfig config_;
    std::vector<Track> tracks_;
    double last_time_ = 0.0;
    bool started_ = false;
    int next_id_ = 0;
};

}  // namespace frustum3d
