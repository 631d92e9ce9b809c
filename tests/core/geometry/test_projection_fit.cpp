// The 2D-3D box constraint: a box moved along its ray to where it projects onto its 2D box,
// against a brute-force search over depths and the known answer of a projected true box.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "frustum3d/core/geometry/box3d.hpp"
#include "frustum3d/core/geometry/camera.hpp"
#include "frustum3d/core/geometry/frustum.hpp"
#include "frustum3d/core/geometry/projection_fit.hpp"

namespace frustum3d {
namespace {

// A camera 1.5 m above the object frame's origin looking along +x, as nuScenes' CAM_FRONT does
// (x right, y down, z forward), with a 1600 x 900 image.
PinholeCamera FrontCamera() {
    PinholeCamera camera;
    camera.K << 1260.0, 0.0, 800.0, 0.0, 1260.0, 450.0, 0.0, 0.0, 1.0;
    camera.width = 1600;
    camera.height = 900;
    Eigen::Matrix3d R;
    R << 0, -1, 0, 0, 0, -1, 1, 0, 0;  // object x forward -> camera z
    camera.T_cam_lidar.linear() = R;
    camera.T_cam_lidar.translation() = -R * Eigen::Vector3d(0.3, 0.0, 1.5);
    return camera;
}

// The view of a true box's projected 2D box (pixels -> normalised coordinates), the image's
// border cutting it where it reaches it.
ProposalView ViewOf(const Box3D& truth, const PinholeCamera& camera) {
    const auto box = ProjectBoxToImage(truth, camera, FrustumConfig{});
    EXPECT_TRUE(box.has_value());
    ProposalView view;
    view.T_cam_object = camera.T_cam_lidar;
    const double fx = camera.K(0, 0), cx = camera.K(0, 2), cy = camera.K(1, 2);
    view.box = {(box->x1 - cx) / fx, (box->y1 - cy) / fx, (box->x2 - cx) / fx, (box->y2 - cy) / fx};
    view.cut_left = box->x1 <= kImageBorderMargin;
    view.cut_right = box->x2 >= camera.width - kImageBorderMargin;
    view.cut_top = box->y1 <= kImageBorderMargin;
    view.cut_bottom = box->y2 >= camera.height - kImageBorderMargin;
    view.valid = true;
    return view;
}

Box3D Car(double x, double y, double yaw) {
    Box3D box;
    box.center = {x, y, 0.8};
    box.l = 4.5;
    box.w = 1.9;
    box.h = 1.6;
    box.yaw = yaw;
    return box;
}

TEST(ProjectionFit, TheTrueBoxMovedAlongItsRayReturnsToItsDepth) {
    const PinholeCamera camera = FrontCamera();
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> depth(8.0, 45.0), lateral(-0.25, 0.25), yaw(-3.1, 3.1),
        shift(-5.0, 5.0);
    int cases = 0;
    for (int k = 0; k < 60; ++k) {
        const double x = depth(rng);
        const Box3D truth = Car(x, lateral(rng) * x, yaw(rng));
        const ProposalView view = ViewOf(truth, camera);
        EXPECT_NEAR(ProjectionMismatch(truth, view), 0.0, 1e-12);
        // Displaced along its own ray, by up to 5 m.
        Box3D start = truth;
        const Eigen::Vector2d ray = truth.center.head<2>().normalized();
        start.center.head<2>() += shift(rng) * ray;
        if (start.center.head<2>().norm() < 4.0) continue;
        const Box3D fitted = FitBoxToProposal(start, view, ProjectionFitConfig{});
        EXPECT_LT((fitted.center - truth.center).norm(), 0.02) << k;
        EXPECT_EQ(fitted.yaw, truth.yaw);
        EXPECT_EQ(fitted.center.z(), truth.center.z());
        ++cases;
    }
    EXPECT_GT(cases, 50);
}

TEST(ProjectionFit, EqualsABruteForceSearchOverDepths) {
    const PinholeCamera camera = FrontCamera();
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> depth(10.0, 40.0), yaw(-3.1, 3.1), size(0.8, 1.2);
    ProjectionFitConfig config;
    config.search = 4.0;
    config.step = 0.05;
    for (int k = 0; k < 25; ++k) {
        const double x = depth(rng);
        const Box3D truth = Car(x, 0.1 * x, yaw(rng));
        const ProposalView view = ViewOf(truth, camera);
        // A learned box of another size and heading: the least mismatch is not at zero.
        Box3D learned = truth;
        learned.l *= size(rng);
        learned.w *= size(rng);
        learned.yaw += 0.2;
        learned.center.head<2>() *= 1.05;
        const Box3D fitted = FitBoxToProposal(learned, view, config);
        const double range = learned.center.head<2>().norm();
        const Eigen::Vector2d ray = learned.center.head<2>() / range;
        // The reference: every millimetre of the searched interval.
        double best = std::numeric_limits<double>::infinity(), best_shift = 0.0;
        for (double s = -config.search; s <= config.search; s += 0.001) {
            Box3D moved = learned;
            moved.center.head<2>() = learned.center.head<2>() + s * ray;
            const double cost = ProjectionMismatch(moved, view);
            if (cost < best) {
                best = cost;
                best_shift = s;
            }
        }
        const double shift = (fitted.center - learned.center).head<2>().dot(ray);
        EXPECT_LE(ProjectionMismatch(fitted, view), best * (1.0 + 1e-3) + 1e-12) << k;
        // Within the refinement's resolution (a tenth of the step) of the reference's shift, or
        // at a cost as low where the minimum is flat.
        EXPECT_NEAR(shift, best_shift, 0.05) << k;
    }
}

TEST(ProjectionFit, CutSidesAreLeftOutAndBadViewsChangeNothing) {
    const PinholeCamera camera = FrontCamera();
    // A car beside the ego, cut by the image's left border.
    const Box3D truth = Car(6.0, 5.0, 0.0);
    const ProposalView view = ViewOf(truth, camera);
    ASSERT_TRUE(view.cut_left);
    Box3D start = truth;
    start.center.head<2>() *= 1.3;
    const Box3D fitted = FitBoxToProposal(start, view, ProjectionFitConfig{});
    EXPECT_LT((fitted.center - truth.center).norm(), 0.05);
    // Every side cut: nothing to fit.
    ProposalView all_cut = view;
    all_cut.cut_left = all_cut.cut_right = all_cut.cut_top = all_cut.cut_bottom = true;
    EXPECT_TRUE(std::isinf(ProjectionMismatch(truth, all_cut)));
    EXPECT_EQ(FitBoxToProposal(start, all_cut, ProjectionFitConfig{}).center, start.center);
    // No camera, or a box on the sensor: unchanged.
    ProposalView invalid = view;
    invalid.valid = false;
    EXPECT_EQ(FitBoxToProposal(start, invalid, ProjectionFitConfig{}).center, start.center);
    Box3D on_sensor = truth;
    on_sensor.center.head<2>().setZero();
    EXPECT_EQ(FitBoxToProposal(on_sensor, view, ProjectionFitConfig{}).center, on_sensor.center);
    // A box behind the camera does not project.
    Box3D behind = truth;
    behind.center.x() = -10.0;
    EXPECT_TRUE(std::isinf(ProjectionMismatch(behind, view)));
}

TEST(ProjectionFit, ConfigChecks) {
    EXPECT_NO_THROW(CheckProjectionFitConfig(ProjectionFitConfig{}));
    ProjectionFitConfig c;
    c.max_points = -1;
    EXPECT_THROW(CheckProjectionFitConfig(c), std::invalid_argument);
    c = {};
    c.step = 0.0;
    EXPECT_THROW(CheckProjectionFitConfig(c), std::invalid_argument);
    c = {};
    c.search = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(CheckProjectionFitConfig(c), std::invalid_argument);
    c = {};
    c.search = 1e4;
    c.step = 1e-3;  // 10^7 steps
    EXPECT_THROW(CheckProjectionFitConfig(c), std::invalid_argument);
}

}  // namespace
}  // namespace frustum3d
