// ScanVelocitiesOf on a frame, as detect measures it (the scenes: tests/support/scan_scenes; the
// estimate itself on bare scans: tests/core/tracking/test_scan_motion.cpp).

#include <gtest/gtest.h>

#include <cmath>

#include "frustum3d/workflows/detect.hpp"
#include "scan_scenes.hpp"

namespace frustum3d {
namespace {

using testing::CarBox;
using testing::RoofRingScan;

// The same through ScanVelocitiesOf, as detect measures a frame: the clearance is a vehicle's.
// A bicycle box (fast enough to follow the ego, not a vehicle) keeps its whole band and so
// reads the rings' motion, where the same box as a car stands still.
TEST(ScanMotion, OnlyVehiclesLeaveTheirRoofOut) {
    const double ego_speed = 6.0;
    Frame frame;
    frame.timestamp = 1'000'000;
    frame.points = RoofRingScan(0.0, 7);
    for (const double age : {0.05, 0.1, 0.15, 0.2}) {
        PastScan scan;
        scan.timestamp = frame.timestamp - int64_t(std::llround(age * 1e6));
        const double sensor_x = -ego_speed * age;
        scan.T_global_lidar = Transform::Identity();
        scan.T_global_lidar.translation() = Eigen::Vector3d(sensor_x, 0.0, 0.0);
        scan.points = RoofRingScan(sensor_x, uint32_t(100 + 1000 * age));
        scan.points.row(0).array() -= float(sensor_x);  // into that scan's own LiDAR frame
        frame.past_scans.push_back(scan);
    }
    Box3D box = CarBox(2.0, -3.4);
    box.center.z() = -1.8 + 0.75;
    const std::vector<ScanVelocity> v = ScanVelocitiesOf(frame, {box, box}, {"car", "bicycle"});
    ASSERT_EQ(v.size(), 2u);
    ASSERT_TRUE(v[0].velocity_global.allFinite());
    EXPECT_LT(v[0].velocity_global.norm(), 0.3);
    ASSERT_TRUE(v[1].velocity_global.allFinite());
    EXPECT_GT(v[1].velocity_global.norm(), 3.0);
    EXPECT_GT(v[1].points, v[0].points);
}

}  // namespace
}  // namespace frustum3d
