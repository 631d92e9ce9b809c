// Velocity from past scans: cars, walls and ground sampled as a LiDAR would, moved by known
// velocities; the estimate against the truth, still objects, look-alike neighbours, and the
// degenerate inputs (no past scan, too few points, a static class, NaN points, bad settings).
// On real scans (PandaSet's past keyframes): tests/workflows/test_detect.cpp.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "frustum3d/core/tracking/scan_motion.hpp"
#include "scan_scenes.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

using testing::CarBox;
using testing::RoofRingScan;
using testing::ToPoints;

/// Points on the visible faces of an upright box (x0..x1 along x, y0..y1, z0..z1) at a random
/// spacing of about `step`: what a scan of a car-sized block holds, sampled anew each scan.
void AddBlock(double x0, double x1, double y0, double y1, double z0, double z1, double step,
              std::mt19937* rng, std::vector<Eigen::Vector3f>* out) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const auto face = [&](int n, auto point) {
        for (int i = 0; i < n; ++i) out->push_back(point(u(*rng), u(*rng)).template cast<float>());
    };
    const int nx = int((x1 - x0) / step) + 1, ny = int((y1 - y0) / step) + 1;
    const int nz = int((z1 - z0) / step) + 1;
    // The side facing the sensor (y0), the near end (x0) and the top.
    face(nx * nz, [&](double a, double b) {
        return Eigen::Vector3d(x0 + a * (x1 - x0), y0, z0 + b * (z1 - z0));
    });
    face(ny * nz, [&](double a, double b) {
        return Eigen::Vector3d(x0, y0 + a * (y1 - y0), z0 + b * (z1 - z0));
    });
    face(nx * ny, [&](double a, double b) {
        return Eigen::Vector3d(x0 + a * (x1 - x0), y0 + b * (y1 - y0), z1);
    });
}

/// A car of 4.5 x 1.8 x 1.5 m whose centre is at (cx, cy) on ground z = -1.8.
void AddCar(double cx, double cy, double step, std::mt19937* rng,
            std::vector<Eigen::Vector3f>* out) {
    AddBlock(cx - 2.25, cx + 2.25, cy - 0.9, cy + 0.9, -1.6, -0.3, step, rng, out);
}

/// Ground (z = -1.8) and a wall along y = 12, both still.
void AddWorld(std::mt19937* rng, std::vector<Eigen::Vector3f>* out) {
    std::uniform_real_distribution<double> x(-30.0, 30.0), y(-15.0, 15.0), z(-1.8, 1.0);
    for (int i = 0; i < 20000; ++i) out->emplace_back(float(x(*rng)), float(y(*rng)), -1.8f);
    for (int i = 0; i < 4000; ++i) out->emplace_back(float(x(*rng)), 12.0f, float(z(*rng)));
}

/// One scan `age` seconds ago (0: now) with cars at their starts moved by velocity x (-age).
Points Scan(const std::vector<Eigen::Vector2d>& starts, const std::vector<Eigen::Vector2d>& vel,
            double age, uint32_t seed) {
    std::mt19937 rng(seed);
    std::vector<Eigen::Vector3f> points;
    AddWorld(&rng, &points);
    for (size_t i = 0; i < starts.size(); ++i) {
        const Eigen::Vector2d c = starts[i] - age * vel[i];
        AddCar(c.x(), c.y(), 0.12, &rng, &points);
    }
    return ToPoints(points);
}

std::vector<IndexedCloud> PastScans(const std::vector<Eigen::Vector2d>& starts,
                                    const std::vector<Eigen::Vector2d>& vel,
                                    const std::vector<double>& ages) {
    std::vector<IndexedCloud> past;
    for (size_t k = 0; k < ages.size(); ++k) {
        past.emplace_back(Scan(starts, vel, ages[k], uint32_t(100 + k)), ages[k]);
    }
    return past;
}

TEST(ScanMotion, RecoversKnownVelocitiesFromTenHertzScans) {
    const std::vector<Eigen::Vector2d> starts = {{8.0, -4.0}, {-10.0, 4.0}, {15.0, 5.0}};
    const std::vector<Eigen::Vector2d> vel = {{12.0, 0.0}, {-1.5, 0.8}, {0.0, 0.0}};
    const IndexedCloud now(Scan(starts, vel, 0.0, 7));
    const std::vector<IndexedCloud> past = PastScans(starts, vel, {0.1, 0.2, 0.3, 0.4, 0.5});
    for (size_t i = 0; i < starts.size(); ++i) {
        const ScanMotion m =
            EstimateScanMotion(now, CarBox(starts[i].x(), starts[i].y()), past, 30.0);
        ASSERT_TRUE(m.known) << "car " << i << ", match " << m.match;
        EXPECT_NEAR(m.velocity.x(), vel[i].x(), 0.1) << "car " << i;
        EXPECT_NEAR(m.velocity.y(), vel[i].y(), 0.1) << "car " << i;
        EXPECT_GT(m.match, 0.7);
        EXPECT_EQ(m.scans, 5);
        // The band stops 0.3 m under the roof (top_clearance), and still holds many points.
        EXPECT_GE(m.points, 3 * ScanMotionConfig{}.min_points);
        EXPECT_LE(m.points, ScanMotionConfig{}.max_points);
    }
}

TEST(ScanMotion, PastScansCutToTheBoxesHeightBandGiveTheSameVelocities) {
    const std::vector<Eigen::Vector2d> starts = {{8.0, -4.0}, {-10.0, 4.0}, {15.0, 5.0}};
    const std::vector<Eigen::Vector2d> vel = {{12.0, 0.0}, {-1.5, 0.8}, {0.0, 0.0}};
    const std::vector<double> ages = {0.1, 0.2, 0.3};
    const IndexedCloud now(Scan(starts, vel, 0.0, 7));
    std::vector<Box3D> boxes;
    for (const Eigen::Vector2d& s : starts) boxes.push_back(CarBox(s.x(), s.y()));
    // A box sunk 0.4 m into the road, whose band the ground under it lifts.
    boxes[1].center.z() -= 0.4;
    const std::vector<double> road(boxes.size(), -1.8);
    const HeightBand band = ScanHeightBand(boxes, road);
    EXPECT_GT(band.z0, -1.8) << "the road is outside every box's band";
    // Without the ground's heights the sunk box's band reaches below the road.
    EXPECT_LT(ScanHeightBand(boxes).z0, -1.8);
    EXPECT_THROW(ScanHeightBand(boxes, {-1.8}), std::invalid_argument);
    EXPECT_LT(band.z1, 1.0);
    std::vector<IndexedCloud> whole = PastScans(starts, vel, ages), cut;
    for (const IndexedCloud& scan : whole) {
        Points kept(3, 0);
        for (Eigen::Index i = 0; i < scan.points().cols(); ++i) {
            const double z = scan.points()(2, i);
            if (z < band.z0 || z > band.z1) continue;
            kept.conservativeResize(3, kept.cols() + 1);
            kept.col(kept.cols() - 1) = scan.points().col(i);
        }
        EXPECT_LT(kept.cols(), scan.points().cols() / 2) << "most of a scan is road";
        cut.emplace_back(kept, scan.age());
    }
    for (size_t i = 0; i < boxes.size(); ++i) {
        const ScanMotion a = EstimateScanMotion(now, boxes[i], whole, 30.0, {}, -1.8);
        const ScanMotion b = EstimateScanMotion(now, boxes[i], cut, 30.0, {}, -1.8);
        EXPECT_TRUE(a.known) << "car " << i;
        EXPECT_EQ(a.known, b.known) << "car " << i;
        EXPECT_EQ(a.velocity, b.velocity) << "car " << i;
        EXPECT_EQ(a.match, b.match) << "car " << i;
        EXPECT_EQ(a.still_match, b.still_match) << "car " << i;
        EXPECT_EQ(a.points, b.points) << "car " << i;
    }
    // No finite box: an empty band.
    Box3D bad = boxes[0];
    bad.center.z() = std::numeric_limits<double>::quiet_NaN();
    const HeightBand none = ScanHeightBand({bad});
    EXPECT_GT(none.z0, none.z1);
}

TEST(ScanMotion, TheBoundedWideSearchFindsWhatTheExhaustiveOneFinds) {
    // Moving cars among parked look-alikes: the wide search's landscape has many near-equal
    // peaks, where a bound that prunes a winner would change the answer.
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> speed(-14.0, 14.0), place(-20.0, 20.0);
    std::vector<Eigen::Vector2d> starts, vel;
    for (int i = 0; i < 12; ++i) {
        starts.emplace_back(place(rng), place(rng) / 2.0);
        vel.emplace_back(i % 3 == 0 ? Eigen::Vector2d::Zero()
                                    : Eigen::Vector2d(speed(rng), speed(rng) / 4.0));
    }
    const IndexedCloud now(Scan(starts, vel, 0.0, 7));
    ScanMotionConfig exhaustive;
    exhaustive.exhaustive_wide_search = true;
    for (const std::vector<double>& ages :
         {std::vector<double>{0.1, 0.2, 0.3}, std::vector<double>{0.2}}) {
        const std::vector<IndexedCloud> past = PastScans(starts, vel, ages);
        for (size_t i = 0; i < starts.size(); ++i) {
            const Box3D box = CarBox(starts[i].x(), starts[i].y());
            for (const int candidates : {1, 2, 4}) {
                ScanMotionConfig bounded;
                bounded.candidates = exhaustive.candidates = candidates;
                const ScanMotion a = EstimateScanMotion(now, box, past, 30.0, bounded);
                const ScanMotion b = EstimateScanMotion(now, box, past, 30.0, exhaustive);
                EXPECT_EQ(a.known, b.known) << "car " << i;
                EXPECT_EQ(a.velocity, b.velocity) << "car " << i << ", " << candidates;
                EXPECT_EQ(a.match, b.match) << "car " << i << ", " << candidates;
            }
        }
    }
}

TEST(ScanMotion, OneScanOrTwentyHertzSweepsAlsoGiveTheVelocity) {
    const std::vector<Eigen::Vector2d> starts = {{6.0, -5.0}};
    const std::vector<Eigen::Vector2d> vel = {{-9.0, 0.5}};
    const IndexedCloud now(Scan(starts, vel, 0.0, 7));
    for (const std::vector<double>& ages :
         {std::vector<double>{0.2}, std::vector<double>{0.05, 0.1, 0.15, 0.2}}) {
        const ScanMotion m =
            EstimateScanMotion(now, CarBox(6.0, -5.0), PastScans(starts, vel, ages), 30.0);
        ASSERT_TRUE(m.known) << ages.size() << " scans";
        EXPECT_NEAR(m.velocity.x(), -9.0, 0.25) << ages.size() << " scans";
        EXPECT_NEAR(m.velocity.y(), 0.5, 0.25) << ages.size() << " scans";
    }
}

TEST(ScanMotion, ACarInAQueueOfLookAlikesIsNotTakenForItsNeighbour) {
    // Three identical cars 6.5 m apart at 13 m/s: in a scan 0.5 s old each car's place holds its
    // follower, which a single old scan cannot tell from a still queue; the newer scans can.
    std::vector<Eigen::Vector2d> starts, vel;
    for (int i = 0; i < 3; ++i) starts.emplace_back(-6.5 * i, -4.0), vel.emplace_back(13.0, 0.0);
    const IndexedCloud now(Scan(starts, vel, 0.0, 7));
    const ScanMotion m = EstimateScanMotion(
        now, CarBox(-6.5, -4.0), PastScans(starts, vel, {0.1, 0.2, 0.3, 0.4, 0.5}), 30.0);
    ASSERT_TRUE(m.known);
    EXPECT_NEAR(m.velocity.x(), 13.0, 0.2);
}

TEST(ScanMotion, DegenerateInputsGiveNoVelocity) {
    const std::vector<Eigen::Vector2d> starts = {{8.0, -4.0}};
    const std::vector<Eigen::Vector2d> vel = {{5.0, 0.0}};
    const IndexedCloud now(Scan(starts, vel, 0.0, 7));
    const std::vector<IndexedCloud> past = PastScans(starts, vel, {0.1, 0.2});
    // No past scan, or only ones of no age.
    EXPECT_FALSE(EstimateScanMotion(now, CarBox(8.0, -4.0), {}, 30.0).known);
    std::vector<IndexedCloud> ageless;
    ageless.emplace_back(Scan(starts, vel, 0.0, 3), 0.0);
    EXPECT_FALSE(EstimateScanMotion(now, CarBox(8.0, -4.0), ageless, 30.0).known);
    // Only scans older than max_newest_age (0.2 s): a keyframe 0.5 s before is too old.
    EXPECT_FALSE(
        EstimateScanMotion(now, CarBox(8.0, -4.0), PastScans(starts, vel, {0.5}), 30.0).known);
    ScanMotionConfig old_ok;
    old_ok.max_newest_age = 0.6;
    const ScanMotion old =
        EstimateScanMotion(now, CarBox(8.0, -4.0), PastScans(starts, vel, {0.5}), 30.0, old_ok);
    ASSERT_TRUE(old.known);
    EXPECT_NEAR(old.velocity.x(), 5.0, 0.2);
    // A damaged chain's scan a microsecond old is left out (it would ask for a search of km/s),
    // and the others still give the velocity.
    std::vector<IndexedCloud> with_fresh = PastScans(starts, vel, {0.1, 0.2});
    with_fresh.emplace_back(Scan(starts, vel, 1e-6, 5), 1e-6);
    const ScanMotion fresh = EstimateScanMotion(now, CarBox(8.0, -4.0), with_fresh, 30.0);
    ASSERT_TRUE(fresh.known);
    EXPECT_EQ(fresh.scans, 2);
    EXPECT_NEAR(fresh.velocity.x(), 5.0, 0.15);
    // A box that is not finite.
    Box3D nan_box = CarBox(8.0, -4.0);
    nan_box.yaw = std::nan("");
    EXPECT_FALSE(EstimateScanMotion(now, nan_box, past, 30.0).known);
    // A static class is not searched.
    EXPECT_FALSE(EstimateScanMotion(now, CarBox(8.0, -4.0), past, 0.0).known);
    // A box over nothing but ground: no object points.
    const ScanMotion empty = EstimateScanMotion(now, CarBox(-20.0, -10.0), past, 30.0);
    EXPECT_FALSE(empty.known);
    EXPECT_EQ(empty.points, 0);
    // An empty current cloud and an empty past one.
    EXPECT_FALSE(EstimateScanMotion(IndexedCloud(), CarBox(8.0, -4.0), past, 30.0).known);
    std::vector<IndexedCloud> blank;
    blank.emplace_back(Points(3, 0), 0.1);
    const ScanMotion none = EstimateScanMotion(now, CarBox(8.0, -4.0), blank, 30.0);
    EXPECT_FALSE(none.known);
    EXPECT_EQ(none.match, 0.0);
}

/// A scan from a sensor at (sensor_x, 0) 1.8 m above the road: the road as a LiDAR's rings see
/// it (circles around the sensor, 0.02 rad apart in elevation, 0.2 deg in azimuth) and a parked
/// car at (8, -5), sampled anew.
Points RingScan(double sensor_x, uint32_t seed) {
    std::mt19937 rng(seed);
    std::vector<Eigen::Vector3f> points;
    for (double r = 2.5; r < 25.0; r += r * r * 0.02 / 1.8) {
        for (double a = 0.0; a < 2.0 * std::numbers::pi; a += std::numbers::pi / 900.0) {
            points.emplace_back(float(sensor_x + r * std::cos(a)), float(r * std::sin(a)), -1.8f);
        }
    }
    AddCar(8.0, -5.0, 0.12, &rng, &points);
    return ToPoints(points);
}

TEST(ScanMotion, ABoxBelowTheRoadDoesNotReadTheRingsMotion) {
    // The ego drives at 10 m/s along x past a parked car. Its road rings move with it, so a box
    // whose bottom lies 0.4 m below the road takes in ring points that match best moving at the
    // ego's velocity; with the road's height the band starts above them and the car stands.
    const double ego_speed = 10.0;
    const IndexedCloud now(RingScan(0.0, 7));
    std::vector<IndexedCloud> past;
    for (const double age : {0.05, 0.1, 0.15, 0.2, 0.5}) {
        past.emplace_back(RingScan(-ego_speed * age, uint32_t(100 + 1000 * age)), age);
    }
    Box3D low = CarBox(8.0, -5.0);
    low.center.z() -= 0.4;
    const ScanMotion with_road = EstimateScanMotion(now, low, past, 30.0, {}, -1.8);
    ASSERT_TRUE(with_road.known);
    EXPECT_LT(with_road.velocity.norm(), 0.3);
    // Without it, the rings win: the failure this guards against.
    const ScanMotion without = EstimateScanMotion(now, low, past, 30.0);
    EXPECT_GT(without.velocity.norm(), 5.0);
    // A road below the box's bottom changes nothing: the box's bottom stands.
    const ScanMotion deep = EstimateScanMotion(now, CarBox(8.0, -5.0), past, 30.0, {}, -2.5);
    const ScanMotion plain = EstimateScanMotion(now, CarBox(8.0, -5.0), past, 30.0);
    EXPECT_EQ(deep.points, plain.points);
    EXPECT_EQ(deep.velocity, plain.velocity);
    // An infinite road is unknown; a road above the box's top (a poor plane) lifts the band by
    // max_ground_lift only, and the car keeps its points.
    const ScanMotion infinite = EstimateScanMotion(now, CarBox(8.0, -5.0), past, 30.0, {},
                                                   std::numeric_limits<double>::infinity());
    EXPECT_EQ(infinite.points, plain.points);
    const ScanMotion high = EstimateScanMotion(now, CarBox(8.0, -5.0), past, 30.0, {}, 5.0);
    EXPECT_GE(high.points, 20);
    ASSERT_TRUE(high.known);
    EXPECT_LT(high.velocity.norm(), 0.3);
    ScanMotionConfig no_lift;
    no_lift.max_ground_lift = 0.0;
    EXPECT_EQ(EstimateScanMotion(now, low, past, 30.0, no_lift, -1.8).points, without.points);
}

TEST(ScanMotion, ARoofUnderTheSensorDoesNotReadTheRingsMotion) {
    // The ego drives at 6 m/s along x past a parked car. The rings on the car's roof move with
    // the sensor; the car's near side is a line that matches at any shift along it. With the
    // whole box the rings win; without its top 0.3 m the car's ends hold it still.
    const double ego_speed = 6.0;
    const IndexedCloud now(RoofRingScan(0.0, 7));
    std::vector<IndexedCloud> past;
    for (const double age : {0.05, 0.1, 0.15, 0.2}) {
        past.emplace_back(RoofRingScan(-ego_speed * age, uint32_t(100 + 1000 * age)), age);
    }
    Box3D car = CarBox(2.0, -3.4);
    car.center.z() = -1.8 + 0.75;  // on the road, top 0.3 m under the sensor
    const ScanMotion clear = EstimateScanMotion(now, car, past, 30.0);
    ASSERT_TRUE(clear.known);
    EXPECT_LT(clear.velocity.norm(), 0.3);
    ScanMotionConfig off;
    off.top_clearance = 0.0;
    const ScanMotion rings = EstimateScanMotion(now, car, past, 30.0, off);
    ASSERT_TRUE(rings.known);
    EXPECT_GT(rings.velocity.norm(), 3.0);  // the failure this guards against
    EXPECT_GT(rings.points, clear.points);
    // A top above the sensor is not seen from above: the band reaches over it as without.
    Box3D tall = car;
    tall.h = 3.0;
    tall.center.z() = -1.8 + 1.5;
    EXPECT_EQ(EstimateScanMotion(now, tall, past, 30.0).points,
              EstimateScanMotion(now, tall, past, 30.0, off).points);
    // A clearance taller than the box keeps the band kMinScanBand tall.
    ScanMotionConfig deep;
    deep.top_clearance = 5.0;
    EXPECT_GT(EstimateScanMotion(now, car, past, 30.0, deep).points, 0);
}

// The same through ScanVelocitiesOf on a frame, as detect measures it (the clearance is a
// vehicle's): tests/workflows/test_scan_velocity.cpp.

TEST(ScanMotion, NonFinitePointsAreLeftOut) {
    const std::vector<Eigen::Vector2d> starts = {{8.0, -4.0}};
    const std::vector<Eigen::Vector2d> vel = {{5.0, 0.0}};
    Points now_points = Scan(starts, vel, 0.0, 7);
    Points with_nan(3, now_points.cols() + 2);
    with_nan << now_points, Eigen::Matrix<float, 3, 2>::Constant(std::nanf(""));
    with_nan(0, 5) = std::numeric_limits<float>::infinity();
    const ScanMotion m = EstimateScanMotion(IndexedCloud(with_nan), CarBox(8.0, -4.0),
                                            PastScans(starts, vel, {0.1, 0.2}), 30.0);
    ASSERT_TRUE(m.known);
    EXPECT_NEAR(m.velocity.x(), 5.0, 0.15);
}

TEST(ScanMotion, BadSettingsAreRefused) {
    const IndexedCloud now(Scan({{8.0, -4.0}}, {{5.0, 0.0}}, 0.0, 7));
    EXPECT_THROW(EstimateScanMotion(now, CarBox(8.0, -4.0), {}, -1.0), std::invalid_argument);
    EXPECT_THROW(EstimateScanMotion(now, CarBox(8.0, -4.0), {}, std::nan("")),
                 std::invalid_argument);
    ScanMotionConfig config;
    config.cell = 0.5;  // coarser than the match radius
    EXPECT_THROW(EstimateScanMotion(now, CarBox(8.0, -4.0), {}, 30.0, config),
                 std::invalid_argument);
    config = {};
    config.top_clearance = -0.1;
    EXPECT_THROW(EstimateScanMotion(now, CarBox(8.0, -4.0), {}, 30.0, config),
                 std::invalid_argument);
    config.top_clearance = std::nan("");
    EXPECT_THROW(EstimateScanMotion(now, CarBox(8.0, -4.0), {}, 30.0, config),
                 std::invalid_argument);
    config = {};
    config.max_ground_lift = -0.1;
    EXPECT_THROW(EstimateScanMotion(now, CarBox(8.0, -4.0), {}, 30.0, config),
                 std::invalid_argument);
    config = {};
    config.min_match = 1.5;
    EXPECT_THROW(EstimateScanMotion(now, CarBox(8.0, -4.0), {}, 30.0, config),
                 std::invalid_argument);
    EXPECT_THROW(IndexedCloud(Points(3, 0), 0.0, 0.0), std::invalid_argument);
}

TEST(IndexedCloud, FarAndNonFinitePointsKeepItSmallAndWhole) {
    // A stray point 1e12 m away coarsens the buckets instead of failing to allocate them.
    Points p(3, 4);
    p << 0.0f, 1.0f, 1e12f, 2.0f, 0.0f, 1.0f, -1e12f, 2.0f, 0.0f, 0.0f, 0.0f, 0.0f;
    const IndexedCloud far(p);
    EXPECT_EQ(far.size(), 4u);
    int visited = 0;
    far.ForEachNear(-1e300, -1e300, 1e300, 1e300, [&](uint32_t) { ++visited; });
    EXPECT_EQ(visited, 4);
    // Only non-finite points: nothing is kept.
    const IndexedCloud none(Points::Constant(3, 4, std::nanf("")));
    EXPECT_EQ(none.size(), 0u);
    none.ForEachNear(-1.0, -1.0, 1.0, 1.0, [&](uint32_t) { ADD_FAILURE() << "visited"; });
}

TEST(IndexedCloud, VisitsEveryPointOfAWindow) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-50.0, 50.0);
    Points p(3, 5000);
    for (Eigen::Index i = 0; i < p.cols(); ++i) p.col(i) << float(u(rng)), float(u(rng)), 0.0f;
    p(0, 7) = std::nanf("");  // left out
    const IndexedCloud cloud(p, 0.0, 3.0);
    ASSERT_EQ(cloud.size(), size_t(p.cols() - 1));
    const Points& q = cloud.points();  // the same points, in bucket order
    EXPECT_NEAR(q.cast<double>().row(1).sum(), p.cast<double>().row(1).sum() - p(1, 7), 1e-6);
    for (int trial = 0; trial < 20; ++trial) {
        const double x0 = u(rng), y0 = u(rng), x1 = x0 + 7.0, y1 = y0 + 4.0;
        std::vector<bool> visited(cloud.size(), false);
        cloud.ForEachNear(x0, y0, x1, y1, [&](uint32_t i) { visited[i] = true; });
        for (Eigen::Index i = 0; i < q.cols(); ++i) {
            const bool inside = q(0, i) >= x0 && q(0, i) <= x1 && q(1, i) >= y0 && q(1, i) <= y1;
            ASSERT_TRUE(!inside || visited[size_t(i)]) << "point " << i << " missed";
        }
    }
}

}  // namespace
}  // namespace frustum3d
