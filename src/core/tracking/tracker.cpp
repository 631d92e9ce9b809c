#include "frustum3d/core/tracking/tracker.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <tuple>

namespace frustum3d {

ClassMotion DefaultClassMotion(const std::string& detection_class) {
    if (detection_class == "pedestrian") return {1.0, 3.0, 1.5, 0.1, 0};
    if (detection_class == "motorcycle" || detection_class == "bicycle") {
        return {1.5, 15.0, 3.0, 0.3, 0};
    }
    if (detection_class == "barrier" || detection_class == "traffic_cone") {
        return {1.0, 0.0, 0.0, 0.2, 0};
    }
    return {};  // vehicles
}

Tracker::Tracker(TrackerConfig config) : config_(std::move(config)) {
    auto finite_non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
    if (!(config_.max_gap > 0.0) || !(config_.velocity_window > 0.0) ||
        !finite_non_negative(config_.min_velocity_span) ||
        !finite_non_negative(config_.still_significance) ||
        !finite_non_negative(config_.measured_still_speed)) {
        throw std::invalid_argument(
            "tracker: max_gap and velocity_window must be > 0, min_velocity_span, "
            "still_significance and measured_still_speed finite and >= 0");
    }
    for (const auto& [name, motion] : config_.motion) {
        if (!(finite_non_negative(motion.centre_noise) && finite_non_negative(motion.max_speed) &&
              finite_non_negative(motion.velocity_error) &&
              finite_non_negative(motion.centre_sigma) && motion.sparse_points >= 0)) {
            throw std::invalid_argument("tracker: the motion of '" + name +
                                        "' has a negative or non-finite value");
        }
    }
}

ClassMotion MotionOfClass(const TrackerConfig& config, const std::string& detection_class) {
    for (const auto& [name, motion] : config.motion) {
        if (name == detection_class) return motion;
    }
    return DefaultClassMotion(detection_class);
}

ClassMotion Tracker::MotionOf(const std::string& detection_class) const {
    return MotionOfClass(config_, detection_class);
}

// Adds an observation and refits the velocity: the least-squares slope of x(t) and y(t) over the
// observations within velocity_window of this one (time centred, so the fit is well conditioned).
// A velocity measured with this observation, or failing a slope one measured within the window,
// is taken instead.
void Tracker::Observe(Track* track, double time, const TrackInput& input) const {
    FitSlope(track, time, input.position);
    bool measured_lately = time - track->measured_time <= config_.velocity_window;
    const bool measured = input.measured_velocity.allFinite();
    // A sparse box stands for a measured zero, unless a real measurement is recent.
    const bool sparse = !measured && input.points >= 0 &&
                        input.points < MotionOf(input.detection_class).sparse_points &&
                        (!measured_lately || track->measured_sparse);
    const bool measured_now = measured || sparse;
    if (measured_now) {
        track->measured = measured ? input.measured_velocity : Eigen::Vector2d::Zero();
        track->measured_time = time;
        track->measured_sparse = sparse;
        measured_lately = true;
    }
    if (measured_now || (!track->velocity_known && measured_lately)) {
        track->velocity = track->measured;
        track->velocity_known = true;
        track->still = track->measured.norm() < config_.measured_still_speed;
    }
}

void Tracker::FitSlope(Track* track, double time, const Eigen::Vector2d& position) const {
    // Sample times come from whole microsecond stamps, which a double in seconds near 1.5e9
    // holds to 2.4e-7 s: half a microsecond keeps 0.3 s from reading as 0.2999998.
    constexpr double kTimeTolerance = 0.5e-6;
    track->history.push_back({time, position});
    while (track->history.front().time < time - config_.velocity_window - kTimeTolerance) {
        track->history.pop_front();
    }
    ++track->observations;
    const auto& h = track->history;
    const double span = h.back().time - h.front().time;
    track->velocity_known =
        h.size() >= 2 && span + kTimeTolerance >= config_.min_velocity_span && span > 0.0;
    track->still = false;
    if (!track->velocity_known) {
        track->velocity.setZero();
        return;
    }
    double mean_t = 0.0;
    Eigen::Vector2d mean_p = Eigen::Vector2d::Zero();
    for (const Observation& o : h) {
        mean_t += o.time;
        mean_p += o.position;
    }
    mean_t /= double(h.size());
    mean_p /= double(h.size());
    double stt = 0.0;
    Eigen::Vector2d stp = Eigen::Vector2d::Zero();
    for (const Observation& o : h) {
        const double dt = o.time - mean_t;
        stt += dt * dt;
        stp += dt * (o.position - mean_p);
    }
    track->velocity = stp / stt;
    // The slope's standard error along each axis is sigma / sqrt(stt): sigma the class's, or the
    // centres' own scatter about the fitted line where they scatter more (a sparse LiDAR's boxes
    // of a parked car wander by metres between keyframes 0.5 s apart).
    double sigma = MotionOf(track->detection_class).centre_sigma;
    if (h.size() >= 3) {
        double residual = 0.0;
        for (const Observation& o : h) {
            residual += (o.position - mean_p - (o.time - mean_t) * track->velocity).squaredNorm();
        }
        sigma = std::max(sigma, std::sqrt(residual / (2.0 * double(h.size() - 2))));
    }
    const double standard_error = sigma / std::sqrt(stt);
    track->still = track->velocity.norm() < config_.still_significance * standard_error;
}

std::vector<TrackOutput> Tracker::Update(double time, const std::vector<TrackInput>& detections) {
    if (!std::isfinite(time) || (started_ && !(time > last_time_))) {
        throw std::invalid_argument("tracker: sample time " + std::to_string(time) +
                                    " s does not follow the previous " +
                                    std::to_string(last_time_) + " s");
    }
    started_ = true;
    last_time_ = time;

    // Every (track, detection) pair of one class within the track's gate, nearest first (higher
    // scores first among equal distances, then input order: deterministic).
    std::vector<std::tuple<double, double, size_t, size_t>> pairs;
    for (size_t t = 0; t < tracks_.size(); ++t) {
        const Track& track = tracks_[t];
        const ClassMotion motion = MotionOf(track.detection_class);
        const double since = time - track.history.back().time;
        const Eigen::Vector2d predicted = track.history.back().position + track.Motion() * since;
        const double gate =
            motion.centre_noise +
            (track.velocity_known ? motion.velocity_error : motion.max_speed) * since;
        for (size_t d = 0; d < detections.size(); ++d) {
            const TrackInput& input = detections[d];
            if (input.detection_class != track.detection_class || !input.position.allFinite()) {
                continue;
            }
            const double distance = (input.position - predicted).norm();
            if (distance <= gate) pairs.emplace_back(distance, -input.score, t, d);
        }
    }
    std::sort(pairs.begin(), pairs.end());
    std::vector<TrackOutput> out(detections.size());
    std::vector<bool> track_taken(tracks_.size(), false), detection_taken(detections.size(), false);
    auto report = [&](const Track& track, size_t d) {
        out[d] = {track.id, track.Motion(), track.velocity_known, track.still, track.observations};
    };
    for (const auto& [distance, negative_score, t, d] : pairs) {
        if (track_taken[t] || detection_taken[d]) continue;
        track_taken[t] = detection_taken[d] = true;
        Observe(&tracks_[t], time, detections[d]);
        report(tracks_[t], d);
    }
    // Tracks not seen for longer than max_gap end; unmatched detections start tracks.
    std::vector<Track> alive;
    for (size_t t = 0; t < tracks_.size(); ++t) {
        if (track_taken[t] || time - tracks_[t].history.back().time <= config_.max_gap) {
            alive.push_back(std::move(tracks_[t]));
        }
    }
    tracks_ = std::move(alive);
    for (size_t d = 0; d < detections.size(); ++d) {
        if (detection_taken[d] || !detections[d].position.allFinite()) continue;
        Track track;
        track.id = next_id_++;
        track.detection_class = detections[d].detection_class;
        Observe(&track, time, detections[d]);
        report(track, d);
        tracks_.push_back(std::move(track));
    }
    return out;
}

}  // namespace frustum3d
