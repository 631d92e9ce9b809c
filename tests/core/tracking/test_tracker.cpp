// The tracker: association and velocity on hand-built tracks with known speeds, noise, occlusion
// gaps, crossing objects and class gating.

#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "frustum3d/core/tracking/tracker.hpp"

namespace frustum3d {
namespace {

TrackInput Car(double x, double y, double score = 1.0) { return {{x, y}, "car", score}; }

TEST(Tracker, ConstantSpeedsGiveExactVelocitiesAndStableIds) {
    TrackerConfig config;
    config.min_velocity_span = 0.05;  // a velocity from the second sample on
    config.still_significance = 0.0;  // exact centres: no jitter to test against
    Tracker tracker(config);
    int moving_id = -1, parked_id = -1;
    for (int k = 0; k < 20; ++k) {
        const double t = 0.1 * k;
        // 10 m/s along x from (0, 0), 1.5 m/s along -y from (0, 20), a parked car at (5, -8).
        const auto out =
            tracker.Update(t, {Car(10.0 * t, 0.0), Car(0.0, 20.0 - 1.5 * t), Car(5.0, -8.0)});
        ASSERT_EQ(out.size(), 3u);
        if (k == 0) {
            EXPECT_FALSE(out[0].velocity_known);  // one observation: no velocity yet
            EXPECT_EQ(out[0].velocity, Eigen::Vector2d::Zero());
            moving_id = out[0].track_id;
            parked_id = out[2].track_id;
            continue;
        }
        EXPECT_EQ(out[0].track_id, moving_id);
        EXPECT_EQ(out[2].track_id, parked_id);
        EXPECT_TRUE(out[0].velocity_known);
        EXPECT_NEAR(out[0].velocity.x(), 10.0, 1e-9);
        EXPECT_NEAR(out[0].velocity.y(), 0.0, 1e-9);
        EXPECT_NEAR(out[1].velocity.y(), -1.5, 1e-9);
        EXPECT_NEAR(out[2].velocity.norm(), 0.0, 1e-9);
        EXPECT_EQ(out[0].observations, k + 1);
    }
    EXPECT_NE(moving_id, parked_id);
    EXPECT_EQ(tracker.NumTracks(), 3u);
}

TEST(Tracker, VelocityWaitsForMinVelocitySpan) {
    Tracker tracker;  // 0.4 s by default: five samples at 10 Hz
    for (int k = 0; k < 7; ++k) {
        const auto out = tracker.Update(1.0 + 0.1 * k, {Car(1.0 * k, 0.0)});
        EXPECT_EQ(out[0].velocity_known, k >= 4) << "sample " << k;
    }
    // Times as detect passes them: microsecond stamps of today's epoch in seconds, which a double
    // holds to ~2.4e-7 s. The span of five samples still reads as 0.4 s, whatever the start.
    for (int64_t start = 1533110400000000; start < 1533110400000000 + 2000; start += 97) {
        Tracker stamped;
        for (int k = 0; k < 6; ++k) {
            const double t = 1e-6 * double(start + 100000 * int64_t(k));
            const auto out = stamped.Update(t, {Car(1.0 * k, 0.0)});
            ASSERT_EQ(out[0].velocity_known, k >= 4) << "start " << start << ", sample " << k;
        }
    }
}

TEST(Tracker, NoisyCentresAverageOutOverTheWindow) {
    std::mt19937_64 rng(3);
    std::normal_distribution<double> noise(0.0, 0.3);  // our box centres' typical error [m]
    Tracker tracker;
    Eigen::Vector2d last = Eigen::Vector2d::Zero();
    int id = -1;
    for (int k = 0; k < 30; ++k) {
        const double t = 0.1 * k;
        const auto out = tracker.Update(t, {Car(8.0 * t + noise(rng), 3.0 - 4.0 * t + noise(rng))});
        if (k == 0) id = out[0].track_id;
        EXPECT_EQ(out[0].track_id, id) << "sample " << k;
        last = out[0].velocity;
    }
    // Differencing two samples 0.1 s apart would be off by ~4 m/s; a 1.5 s fit by ~0.3.
    EXPECT_NEAR(last.x(), 8.0, 0.6);
    EXPECT_NEAR(last.y(), -4.0, 0.6);
}

TEST(Tracker, StillObjectsReportZeroNotTheirCentresJitter) {
    // Keyframes 0.5 s apart (nuScenes), a parked car whose box centre wanders by sigma = 0.35 m
    // per axis, and a car passing at 8 m/s with the same jitter.
    std::mt19937_64 rng(7);
    std::normal_distribution<double> jitter(0.0, 0.35);
    TrackerConfig off;
    off.still_significance = 0.0;
    Tracker tracker, unfiltered(off);
    int still_reports = 0, moving_reports = 0, jitter_reports = 0;
    for (int k = 0; k < 8; ++k) {
        const double t = 0.5 * k;
        const std::vector<TrackInput> cars = {
            Car(10.0 + jitter(rng), 5.0 + jitter(rng)),
            Car(-30.0 + 8.0 * t + jitter(rng), -4.0 + jitter(rng))};
        const auto out = tracker.Update(t, cars);
        const auto raw = unfiltered.Update(t, cars);
        if (k == 0) continue;
        ASSERT_TRUE(out[0].velocity_known && out[1].velocity_known) << "sample " << k;
        // The parked car: the fitted slope is the jitter over the span; written as zero.
        if (out[0].still) {
            ++still_reports;
            EXPECT_EQ(out[0].velocity, Eigen::Vector2d::Zero());
        }
        if (raw[0].velocity.norm() > 0.3) ++jitter_reports;
        EXPECT_FALSE(raw[0].still);
        // The passing car stands far above its standard error from the second sample on.
        EXPECT_FALSE(out[1].still) << "sample " << k;
        EXPECT_NEAR(out[1].velocity.x(), 8.0, 2.0) << "sample " << k;
        moving_reports += out[1].velocity.norm() > 5.0;
        EXPECT_EQ(out[1].velocity, raw[1].velocity);
    }
    EXPECT_EQ(still_reports, 7);
    EXPECT_GE(jitter_reports, 5);  // without the test the parked car reads as moving
    EXPECT_EQ(moving_reports, 7);
}

// A sparse LiDAR's boxes of a parked car wander by metres between keyframes (nuScenes' 32 beams):
// the still test then reads the centres' own scatter about the fitted line where it is wider than
// the class's sigma. Three keyframes 0.5 s apart, the parked car's x off by -1.2, +1.2, +0.9 m:
// the slope is 2.1 m/s; with the class's sigma of 0.5 m its standard error is 0.71 m/s (2.1 >
// 2.5 x 0.71: moving), with the scatter's 0.78 m it is 1.10 m/s (2.1 < 2.5 x 1.10: still). A car
// driving at 8 m/s with the same scatter reads 10.1 m/s, far above either.
TEST(Tracker, CentresScatteringMoreThanTheClassSigmaWidenTheStillTest) {
    Tracker tracker;
    const double offsets[] = {-1.2, 1.2, 0.9};
    std::vector<TrackOutput> out;
    for (int k = 0; k < 3; ++k) {
        const double t = 0.5 * k;
        out = tracker.Update(
            t, {Car(12.0 + offsets[k], 4.0), Car(-40.0 + 8.0 * t + offsets[k], -6.0)});
    }
    ASSERT_EQ(out.size(), 2u);
    ASSERT_TRUE(out[0].velocity_known);
    EXPECT_TRUE(out[0].still);
    EXPECT_EQ(out[0].velocity, Eigen::Vector2d::Zero());
    EXPECT_FALSE(out[1].still);
    EXPECT_NEAR(out[1].velocity.x(), 10.1, 1e-9);
    // Two centres show no scatter: the class's sigma decides (2.4 m in 0.5 s: moving).
    Tracker two;
    two.Update(0.0, {Car(12.0 - 1.2, 4.0)});
    const auto second = two.Update(0.5, {Car(12.0 + 1.2, 4.0)});
    ASSERT_TRUE(second[0].velocity_known);
    EXPECT_FALSE(second[0].still);
    EXPECT_NEAR(second[0].velocity.x(), 4.8, 1e-9);
}

TEST(Tracker, SlowMotionShowsOnceTheSpanOutgrowsTheJitter) {
    // A pedestrian walking 1.2 m/s along y, sampled at 10 Hz with exact centres, its velocity
    // reported from the second sample: the threshold 2.5 x 0.1 m / sqrt(sum (t - mean t)^2) is
    // 3.54, 1.77 and 1.12 m/s on samples 1, 2 and 3, so the walk reads still twice, then moving.
    TrackerConfig config;
    config.min_velocity_span = 0.05;
    Tracker tracker(config);
    for (int k = 0; k < 16; ++k) {
        const double t = 0.1 * k;
        const auto out = tracker.Update(t, {{{0.0, 1.2 * t}, "pedestrian", 1.0}});
        ASSERT_EQ(out[0].velocity_known, k >= 1) << "sample " << k;
        if (k == 0) continue;
        EXPECT_EQ(out[0].still, k <= 2) << "sample " << k;
        EXPECT_NEAR(out[0].velocity.y(), k <= 2 ? 0.0 : 1.2, 1e-9) << "sample " << k;
    }
}

TEST(Tracker, AStillTrackIsPredictedWhereItWasLastSeen) {
    // A cone whose two centres 0.5 s apart jitter by 0.5 m reads still; 1 s later it is seen at
    // its first place again. Predicted with the jitter's slope (1 m/s) it would lie 1.5 m from
    // the prediction, outside the cone's 1 m gate; predicted still it is 0.5 m away.
    Tracker tracker;
    const TrackInput a{{3.0, 4.0}, "traffic_cone", 1.0}, b{{3.5, 4.0}, "traffic_cone", 1.0};
    const int id = tracker.Update(0.0, {a})[0].track_id;
    const auto second = tracker.Update(0.5, {b});
    ASSERT_TRUE(second[0].velocity_known);
    EXPECT_TRUE(second[0].still);
    EXPECT_EQ(tracker.Update(1.5, {a})[0].track_id, id);
}

TEST(Tracker, ANewTrackTakesNothingFasterThanTheClassCouldGo) {
    // 2 Hz keyframes: a parked car seen once, then gone from view, while another car comes into
    // view along the road. The gate is 2 m + 30 m/s x 0.5 s = 17 m: 17.5 m away is a new track.
    Tracker tracker;
    const auto first = tracker.Update(0.0, {Car(0.0, 0.0)});
    const auto second = tracker.Update(0.5, {Car(17.5, 0.0)});
    EXPECT_NE(second[0].track_id, first[0].track_id);
    EXPECT_FALSE(second[0].velocity_known);
    // A car at 28 m/s (within reach) is followed, and its velocity known from the second sample.
    Tracker fast;
    const auto a = fast.Update(0.0, {Car(0.0, 5.0)});
    const auto b = fast.Update(0.5, {Car(14.0, 5.0)});
    EXPECT_EQ(b[0].track_id, a[0].track_id);
    EXPECT_NEAR(b[0].velocity.x(), 28.0, 1e-9);
}

TEST(Tracker, OcclusionGapsKeepTheIdUpToMaxGap) {
    TrackerConfig config;
    config.max_gap = 1.0;
    Tracker tracker(config);
    int id = -1;
    double t = 0.0;
    for (int k = 0; k < 5; ++k, t += 0.5) {  // 2 Hz, 12 m/s
        const auto out = tracker.Update(t, {Car(12.0 * t, 0.0)});
        if (k == 0) id = out[0].track_id;
        EXPECT_EQ(out[0].track_id, id);
    }
    // Hidden for two samples (1.0 s, within max_gap): predicted at constant velocity, same id.
    tracker.Update(t, {});
    tracker.Update(t + 0.5, {});
    t += 1.0;
    auto out = tracker.Update(t, {Car(12.0 * t, 0.0)});
    EXPECT_EQ(out[0].track_id, id);
    EXPECT_NEAR(out[0].velocity.x(), 12.0, 1e-9);
    // Hidden for longer than max_gap: the track has ended, the car starts a new one.
    tracker.Update(t + 0.5, {});
    tracker.Update(t + 1.0, {});
    tracker.Update(t + 1.5, {});
    t += 2.0;
    out = tracker.Update(t, {Car(12.0 * t, 0.0)});
    EXPECT_NE(out[0].track_id, id);
    EXPECT_FALSE(out[0].velocity_known);
}

TEST(Tracker, CrossingObjectsKeepTheirIdsThroughTheCrossing) {
    Tracker tracker;
    // One car eastbound, one northbound, both through (0, 0) at t = 1 s, 10 m/s, 10 Hz: at the
    // crossing they are one point; the predictions tell them apart afterwards.
    int east = -1, north = -1;
    for (int k = 0; k <= 20; ++k) {
        const double t = 0.1 * k;
        const auto out =
            tracker.Update(t, {Car(10.0 * (t - 1.0), 0.0), Car(0.0, 10.0 * (t - 1.0))});
        if (k == 0) {
            east = out[0].track_id;
            north = out[1].track_id;
            continue;
        }
        if (k == 10) continue;  // the crossing itself is ambiguous
        EXPECT_EQ(out[0].track_id, east) << "sample " << k;
        EXPECT_EQ(out[1].track_id, north) << "sample " << k;
    }
}

TEST(Tracker, ClassesDoNotShareTracks) {
    Tracker tracker;
    const auto first = tracker.Update(0.0, {Car(0.0, 0.0), {{0.5, 0.0}, "pedestrian", 0.9}});
    // Swapped positions: a class-blind nearest match would swap the ids.
    const auto second = tracker.Update(0.5, {{{0.0, 0.0}, "pedestrian", 0.9}, Car(0.5, 0.0)});
    EXPECT_EQ(second[0].track_id, first[1].track_id);
    EXPECT_EQ(second[1].track_id, first[0].track_id);
    // A pedestrian 3 m away after 0.5 s (6 m/s) is beyond its class's gate: a new track.
    const auto third = tracker.Update(1.0, {{{3.0, 0.0}, "pedestrian", 0.9}});
    EXPECT_NE(third[0].track_id, first[1].track_id);
}

TEST(Tracker, BadInputIsRefusedOrSkipped) {
    Tracker tracker;
    tracker.Update(1.0, {Car(0.0, 0.0)});
    EXPECT_THROW(tracker.Update(1.0, {}), std::invalid_argument);  // time must increase
    EXPECT_THROW(tracker.Update(0.5, {}), std::invalid_argument);
    EXPECT_THROW(tracker.Update(std::nan(""), {}), std::invalid_argument);
    const auto out = tracker.Update(2.0, {Car(std::nan(""), 0.0)});
    EXPECT_EQ(out[0].track_id, -1);
    EXPECT_EQ(out[0].velocity, Eigen::Vector2d::Zero());
    TrackerConfig bad;
    bad.max_gap = 0.0;
    EXPECT_THROW(Tracker{bad}, std::invalid_argument);
    TrackerConfig negative;
    negative.motion = {{"car", ClassMotion{-1.0, 30.0, 3.0}}};
    EXPECT_THROW(Tracker{negative}, std::invalid_argument);
    TrackerConfig bad_sigma;
    bad_sigma.motion = {{"car", ClassMotion{2.0, 30.0, 3.0, std::nan("")}}};
    EXPECT_THROW(Tracker{bad_sigma}, std::invalid_argument);
    TrackerConfig bad_significance;
    bad_significance.still_significance = -1.0;
    EXPECT_THROW(Tracker{bad_significance}, std::invalid_argument);
    TrackerConfig bad_still_speed;
    bad_still_speed.measured_still_speed = std::nan("");
    EXPECT_THROW(Tracker{bad_still_speed}, std::invalid_argument);
    EXPECT_EQ(Tracker().Update(0.0, {}).size(), 0u);
}

// A far parked car's box of 3 points drifts by a metre per sample: its slope would read 2 m/s. With
// its point count known it reads as still; unknown, the slope stands; a measured velocity still
// wins; a sparse walker keeps its slope.
TEST(Tracker, ASparseVehicleBoxReadsAsStill) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const std::vector<double> wander = {0.0, 1.0, 2.0, 3.0};  // drifting 1 m per 0.5 s
    TrackerConfig exact;  // no still test of the slopes: only the point count reads as still
    exact.still_significance = 0.0;
    Tracker tracker(exact);
    for (size_t k = 0; k < wander.size(); ++k) {
        const double t = 0.5 * double(k);
        std::vector<TrackInput> inputs = {
            {{30.0 + wander[k], 5.0}, "car", 1.0, {nan, nan}, 3},
            {{-30.0 + wander[k], 5.0}, "car", 1.0, {nan, nan}, -1},
            {{0.0 + wander[k], 40.0}, "car", 1.0, {2.0, 0.0}, 3},
            {{0.0 + wander[k], -40.0}, "pedestrian", 1.0, {nan, nan}, 3},
            {{50.0 + wander[k], 5.0}, "car", 1.0, {nan, nan}, 5}};
        const auto out = tracker.Update(t, inputs);
        EXPECT_TRUE(out[0].velocity_known) << k;
        EXPECT_TRUE(out[0].still) << k;
        EXPECT_EQ(out[0].velocity, Eigen::Vector2d::Zero()) << k;
        EXPECT_EQ(out[1].velocity_known, k >= 1) << k;
        if (k >= 1) {
            EXPECT_NEAR(out[1].velocity.x(), 2.0, 1e-9) << k;
        }
        EXPECT_NEAR(out[2].velocity.x(), 2.0, 1e-9) << k;
        if (k >= 1) {
            EXPECT_NEAR(out[3].velocity.x(), 2.0, 1e-9) << k;
        }
        // Five points are not sparse (the vehicles' sparse_points).
        if (k >= 1) {
            EXPECT_NEAR(out[4].velocity.x(), 2.0, 1e-9) << k;
        }
    }
    TrackerConfig off = exact;
    off.motion = {{"car", DefaultClassMotion("car")}};
    off.motion[0].second.sparse_points = 0;
    Tracker slope(off);
    for (size_t k = 0; k < wander.size(); ++k) {
        const auto out =
            slope.Update(0.5 * double(k), {{{30.0 + wander[k], 5.0}, "car", 1.0, {nan, nan}, 3}});
        if (k >= 1) {
            EXPECT_NEAR(out[0].velocity.x(), 2.0, 1e-9) << k;
        }
    }
    // A real measurement outlives sparse boxes within the window: a car measured at 20 m/s
    // (dense at first) keeps it and its track. A car as fast seen with 3 points throughout is
    // still to the tracker, whose gate then drops the next box 10 m on: a new track each
    // sample (the cost of the rule, ClassMotion::sparse_points).
    Tracker fast(exact);
    for (int k = 0; k < 4; ++k) {
        const Eigen::Vector2d measured =
            k == 0 ? Eigen::Vector2d(20.0, 0.0) : Eigen::Vector2d(nan, nan);
        const auto out = fast.Update(
            0.5 * k, {{{-40.0 + 10.0 * k, 20.0}, "car", 1.0, {nan, nan}, 3},
                      {{-40.0 + 10.0 * k, -20.0}, "car", 1.0, measured, k == 0 ? 60 : 3}});
        EXPECT_EQ(out[0].velocity, Eigen::Vector2d::Zero()) << k;
        EXPECT_TRUE(out[0].still) << k;
        EXPECT_NEAR(out[1].velocity.x(), 20.0, 1e-9) << k;
        EXPECT_EQ(out[1].track_id, 1) << k;
        if (k > 0) {
            EXPECT_GT(out[0].track_id, 1) << k;
        }
    }
    TrackerConfig negative;
    negative.motion = {{"car", DefaultClassMotion("car")}};
    negative.motion[0].second.sparse_points = -1;
    EXPECT_THROW(Tracker{negative}, std::invalid_argument);
}

TEST(Tracker, AMeasuredVelocityIsTheTracksFromItsFirstSample) {
    Tracker tracker;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    // 2 Hz: a car at 12 m/s, measured from its first sample; a parked car measured at 0.1 m/s;
    // a car not measured.
    for (int k = 0; k < 4; ++k) {
        const double t = 0.5 * k;
        std::vector<TrackInput> inputs = {{{12.0 * t, 0.0}, "car", 1.0, {12.0, 0.0}},
                                          {{5.0, -8.0}, "car", 1.0, {0.1, 0.0}},
                                          {{-20.0 + 6.0 * t, 10.0}, "car", 1.0, {nan, nan}}};
        // The measurement misses at the third sample: a slope of the centres is known by then.
        if (k == 2) inputs[0].measured_velocity = {nan, nan};
        const auto out = tracker.Update(t, inputs);
        EXPECT_TRUE(out[0].velocity_known) << k;
        EXPECT_NEAR(out[0].velocity.x(), 12.0, 1e-9) << k;  // the slope is 12 m/s too
        EXPECT_TRUE(out[1].still) << k;
        EXPECT_EQ(out[1].velocity, Eigen::Vector2d::Zero()) << k;
        EXPECT_EQ(out[2].velocity_known, k >= 1) << k;  // the slope, from a 0.5 s span
        EXPECT_EQ(out[0].track_id, 0);
        EXPECT_EQ(out[1].track_id, 1);
    }
    // At 10 Hz a missed measurement comes before the slope (0.4 s): the track keeps the last
    // measured velocity, 11 m/s although its centres move at 12.
    Tracker fast;
    for (int k = 0; k < 4; ++k) {
        const Eigen::Vector2d measured =
            k == 0 ? Eigen::Vector2d(11.0, 0.0) : Eigen::Vector2d(nan, nan);
        const auto out = fast.Update(0.1 * k, {{{1.2 * k, 0.0}, "car", 1.0, measured}});
        EXPECT_TRUE(out[0].velocity_known) << k;
        EXPECT_NEAR(out[0].velocity.x(), 11.0, 1e-9) << k;
    }
    EXPECT_NEAR(fast.Update(0.4, {{{4.8, 0.0}, "car", 1.0, {nan, nan}}})[0].velocity.x(), 12.0,
                1e-9);  // from 0.4 s the slope
    // A measured track's gate is the known velocity's: 2 m + 3 m/s x dt around its prediction,
    // so a car 3 m beyond it after 0.5 s starts a new track (an unknown one would take it).
    Tracker gated;
    gated.Update(0.0, {{{0.0, 0.0}, "car", 1.0, {10.0, 0.0}}});
    const auto out = gated.Update(0.5, {{{5.0 + 3.6, 0.0}, "car", 1.0, {nan, nan}}});
    EXPECT_EQ(out[0].track_id, 1);
    Tracker unknown;
    unknown.Update(0.0, {{{0.0, 0.0}, "car", 1.0, {nan, nan}}});
    EXPECT_EQ(unknown.Update(0.5, {{{5.0 + 3.6, 0.0}, "car", 1.0, {nan, nan}}})[0].track_id, 0);
}

}  // namespace
}  // namespace frustum3d
