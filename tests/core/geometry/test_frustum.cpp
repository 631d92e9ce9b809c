// Frustum stage: ground-truth 2D boxes (near-plane clipping, image intersection) and frustum crops,
// checked against brute force.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "frustum3d/core/geometry/frustum.hpp"
#include "frustum3d/core/geometry/transform.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

using testing::ForwardCamera;  // 1600x900, f = 1000, at the origin

Box3D MakeBox(double x, double y, double z, double w, double l, double h, double yaw) {
    Box3D box;
    box.center = {x, y, z};
    box.w = w;
    box.l = l;
    box.h = h;
    box.yaw = yaw;
    return box;
}

// Dense samples of a box (faces and interior).
std::vector<Eigen::Vector3d> SampleBox(const Box3D& box, int n, std::mt19937_64* rng) {
    std::uniform_real_distribution<double> unit(-0.5, 0.5);
    std::vector<Eigen::Vector3d> out;
    const double c = std::cos(box.yaw), s = std::sin(box.yaw);
    for (int i = 0; i < n; ++i) {
        const double lx = unit(*rng) * box.l, ly = unit(*rng) * box.w, lz = unit(*rng) * box.h;
        out.push_back(box.center + Eigen::Vector3d(c * lx - s * ly, s * lx + c * ly, lz));
    }
    for (const auto& corner : BoxCorners(box)) out.push_back(corner);
    return out;
}

TEST(Frustum, BoxInFrontProjectsToItsCornersRectangle) {
    const PinholeCamera camera = ForwardCamera();
    // A 2 x 4 x 2 box 10 m ahead, axis aligned: the near face is at x = 8 (l along x).
    const Box3D box = MakeBox(10, 0, 0, 2, 4, 2, 0.0);
    const auto rect = ProjectBoxToImage(box, camera);
    ASSERT_TRUE(rect.has_value());
    // Extremes come from the near face: u = 800 +- 1000 * 1 / 8, v = 450 +- 1000 * 1 / 8.
    EXPECT_NEAR(rect->x1, 675.0, 1e-9);
    EXPECT_NEAR(rect->x2, 925.0, 1e-9);
    EXPECT_NEAR(rect->y1, 325.0, 1e-9);
    EXPECT_NEAR(rect->y2, 575.0, 1e-9);
}

TEST(Frustum, BoxBehindOrOutsideIsDropped) {
    const PinholeCamera camera = ForwardCamera();
    EXPECT_FALSE(ProjectBoxToImage(MakeBox(-10, 0, 0, 2, 4, 2, 0.3), camera).has_value());
    // Ahead but far to the side: the projection misses the image.
    EXPECT_FALSE(ProjectBoxToImage(MakeBox(5, 40, 0, 2, 4, 2, 0.0), camera).has_value());
    // Degenerate camera is rejected by validation.
    PinholeCamera broken = camera;
    broken.K.setZero();
    EXPECT_THROW(ValidateCamera(broken, "test"), std::invalid_argument);
    broken = camera;
    broken.width = 0;
    EXPECT_THROW(ValidateCamera(broken, "test"), std::invalid_argument);
    // Finite but absurd: a focal length of 1e308 px projects everything to infinity.
    broken = camera;
    broken.K(0, 0) = 1e308;
    EXPECT_THROW(ValidateCamera(broken, "test"), std::invalid_argument);
    EXPECT_NO_THROW(ValidateCamera(camera, "test"));
}

TEST(Frustum, CropOfABoxFarBeyondTheImageNeitherCrashesNorLosesPoints) {
    const PinholeCamera camera = ForwardCamera();
    Points points(3, 3);
    points << 10.0, 10.0, 10.0,  //
        -1.0, 0.0, 1.0,          //
        0.0, 0.0, 0.0;
    ProjectedPoints projected;
    ProjectPoints(points, camera, &projected);
    std::vector<int> all, huge_right, huge_left;
    CropFrustum(projected, {0.0, 0.0, double(camera.width), double(camera.height)}, {}, &all);
    ASSERT_EQ(all.size(), 3u);
    // Coordinates whose column does not fit an int: the same points as the image's own box.
    CropFrustum(projected, {0.0, 0.0, 1e13, double(camera.height)}, {}, &huge_right);
    EXPECT_EQ(huge_right, all);
    CropFrustum(projected, {-1e13, 0.0, 1e12, double(camera.height)}, {}, &huge_left);
    EXPECT_EQ(huge_left, all);
    std::vector<int> beyond;
    CropFrustum(projected, {1e12, 0.0, 1e13, double(camera.height)}, {}, &beyond);
    EXPECT_TRUE(beyond.empty());
}

TEST(Frustum, ClippedBoxMatchesBruteForceOverItsVisiblePart) {
    const PinholeCamera camera = ForwardCamera();
    FrustumConfig config;
    config.near_plane = 0.1;
    std::mt19937_64 rng(11);
    // Boxes that straddle the near plane (a car beside and slightly ahead of the camera).
    for (const Box3D& box :
         {MakeBox(1.0, 1.5, 0, 2, 4.5, 1.6, 0.2), MakeBox(0.5, -2.0, -0.5, 2, 5, 2, -0.4),
          MakeBox(3.0, 0, 0, 2, 8, 2, 1.2)}) {
        const auto rect = ProjectBoxUnclipped(box, camera, config);
        ASSERT_TRUE(rect.has_value());
        double x1 = 1e18, y1 = 1e18, x2 = -1e18, y2 = -1e18;
        for (const auto& p : SampleBox(box, 200000, &rng)) {
            const Eigen::Vector3d pc = camera.T_cam_lidar * p;
            if (pc.z() < config.near_plane) continue;
            const Eigen::Vector2d uv = ProjectCameraPoint(camera.K, pc);
            // Every visible point lies inside the rectangle ...
            EXPECT_GE(uv.x(), rect->x1 - 1e-6);
            EXPECT_LE(uv.x(), rect->x2 + 1e-6);
            EXPECT_GE(uv.y(), rect->y1 - 1e-6);
            EXPECT_LE(uv.y(), rect->y2 + 1e-6);
            x1 = std::min(x1, uv.x()), y1 = std::min(y1, uv.y());
            x2 = std::max(x2, uv.x()), y2 = std::max(y2, uv.y());
        }
        // ... and, within the image, the rectangle is tight: random samples come close to every
        // side (outside the image the projection of points near the plane grows like 1 / depth,
        // so samples cannot be expected to reach the unclipped extremes).
        const auto visible = ProjectBoxToImage(box, camera, config);
        ASSERT_TRUE(visible.has_value());
        const Box2D sampled = Intersect({x1, y1, x2, y2}, camera.ImageBox());
        const double tolerance = 0.02 * std::max(visible->Width(), visible->Height());
        EXPECT_NEAR(sampled.x1, visible->x1, tolerance);
        EXPECT_NEAR(sampled.x2, visible->x2, tolerance);
        EXPECT_NEAR(sampled.y1, visible->y1, tolerance);
        EXPECT_NEAR(sampled.y2, visible->y2, tolerance);
        EXPECT_GE(visible->x1, 0.0);
        EXPECT_LE(visible->x2, 1600.0);
    }
}

// Uniform points in [-extent, extent]^2 x [-extent / 10, extent / 10].
Points RandomCloud(Eigen::Index n, float extent, std::mt19937_64* rng) {
    std::uniform_real_distribution<float> coord(-extent, extent);
    Points points(3, n);
    for (Eigen::Index i = 0; i < n; ++i) {
        points.col(i) << coord(*rng), coord(*rng), coord(*rng) / 10.0f;
    }
    return points;
}

TEST(Frustum, CropMatchesBruteForce) {
    const PinholeCamera camera = ForwardCamera();
    std::mt19937_64 rng(5);
    const Points points = RandomCloud(20000, 30.0f, &rng);
    ProjectedPoints projected;
    ProjectPoints(points, camera, &projected);
    const Box2D box{600, 300, 1000, 600};
    FrustumConfig config;
    config.min_depth = 1.0;
    std::vector<int> indices;
    CropFrustum(projected, box, config, &indices);
    std::vector<int> expected;
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
        const Eigen::Vector3d pc = camera.T_cam_lidar * points.col(i).cast<double>();
        if (pc.z() < 1.0) continue;
        const Eigen::Vector2d uv = ProjectCameraPoint(camera.K, pc);
        if (box.Contains(uv.x(), uv.y())) expected.push_back(int(i));
    }
    ASSERT_FALSE(expected.empty());
    // Single-precision projection may flip points within a hair of the border.
    int differences = 0;
    for (int i : expected) differences += !std::binary_search(indices.begin(), indices.end(), i);
    EXPECT_LE(differences, 2);
    EXPECT_NEAR(double(indices.size()), double(expected.size()), 2.0);
}

// Every point projected with ProjectPoints' own float arithmetic (K [R | t] in single
// precision), with no block skipped: the reference of the crop index.
struct Scan {
    std::vector<float> u, v, depth;
};
Scan ScanEveryPoint(const Points& points, const PinholeCamera& camera) {
    const Eigen::Matrix<double, 3, 4> rt = camera.T_cam_lidar.matrix().topRows<3>();
    const Eigen::Matrix<float, 3, 4> P = (camera.K * rt).cast<float>();
    const Eigen::Matrix<float, 1, 4> D = rt.row(2).cast<float>();
    Scan scan;
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
        const float x = points(0, i), y = points(1, i), z = points(2, i);
        const float inv_w = 1.0f / (P(2, 0) * x + P(2, 1) * y + P(2, 2) * z + P(2, 3));
        scan.u.push_back((P(0, 0) * x + P(0, 1) * y + P(0, 2) * z + P(0, 3)) * inv_w);
        scan.v.push_back((P(1, 0) * x + P(1, 1) * y + P(1, 2) * z + P(1, 3)) * inv_w);
        scan.depth.push_back(D(0) * x + D(1) * y + D(2) * z + D(3));
    }
    return scan;
}

// The crop of random boxes inside, across and beyond the image, down to boxes of one pixel
// column, against a scan of every point: the same indices in the same order. Returns the number
// of boxes that held points.
size_t ExpectCropsEqualTheScan(const Points& points, const PinholeCamera& camera, double margin,
                               std::mt19937_64* rng) {
    ProjectedPoints projected;
    PointBlocks blocks;
    ComputePointBlocks(points, &blocks);
    ProjectPoints(points, camera, &projected, margin, &blocks);
    EXPECT_EQ(projected.column_start.back(), int(projected.by_column.size()));
    const Scan scan = ScanEveryPoint(points, camera);
    FrustumConfig config;
    config.min_depth = 0.5;
    std::uniform_real_distribution<double> x(-margin, camera.width + margin);
    std::uniform_real_distribution<double> y(-margin, camera.height + margin);
    std::uniform_real_distribution<double> size(0.0, 500.0);
    std::vector<int> indices;
    size_t nonempty = 0;
    for (int trial = 0; trial < 300; ++trial) {
        const double x1 = x(*rng), y1 = y(*rng);
        Box2D box{x1, y1, x1 + size(*rng), y1 + size(*rng)};
        if (trial % 50 == 0) box.x2 = box.x1;  // one column
        if (trial % 50 == 1)
            box = Box2D{-margin, -margin, camera.width + margin,
                        camera.height + margin};  // the whole window
        // Boxes reaching past the window only see the window's part.
        const Box2D seen = Intersect(box, projected.window);
        std::vector<int> expected;
        for (size_t i = 0; i < scan.depth.size(); ++i) {
            const float u = scan.u[i], v = scan.v[i];
            if (scan.depth[i] >= float(config.min_depth) && u >= float(seen.x1) &&
                u <= float(seen.x2) && v >= float(seen.y1) && v <= float(seen.y2)) {
                expected.push_back(int(i));
            }
        }
        CropFrustum(projected, box, config, &indices);
        EXPECT_EQ(indices, expected) << "trial " << trial;
        if (indices != expected) break;
        nonempty += !expected.empty();
    }
    return nonempty;
}

TEST(Frustum, IndexedCropEqualsAScanOfEveryPoint) {
    const PinholeCamera camera = ForwardCamera();
    std::mt19937_64 rng(8);
    // Random order: no block can be skipped.
    const Points points = RandomCloud(30000, 40.0f, &rng);
    EXPECT_GT(ExpectCropsEqualTheScan(points, camera, 100.0, &rng), 100u);
}

// In firing order (sorted by azimuth, as a spinning LiDAR stores a sweep) most blocks are
// skipped: the index must not lose a point, also on the window's edges.
TEST(Frustum, SkippedBlocksLoseNoPointOfTheScan) {
    const PinholeCamera camera = ForwardCamera();
    std::mt19937_64 rng(9);
    const Points random = RandomCloud(30000, 40.0f, &rng);
    std::vector<Eigen::Index> order(size_t(random.cols()));
    for (size_t i = 0; i < order.size(); ++i) order[i] = Eigen::Index(i);
    std::sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
        return std::atan2(random(1, a), random(0, a)) < std::atan2(random(1, b), random(0, b));
    });
    Points sweep(3, random.cols());
    for (size_t i = 0; i < order.size(); ++i) sweep.col(Eigen::Index(i)) = random.col(order[i]);
    for (const double margin : {0.0, 64.0, 400.0}) {
        EXPECT_GT(ExpectCropsEqualTheScan(sweep, camera, margin, &rng), 100u);
    }
    // Points exactly on the window's border and on the camera plane.
    Points edge(3, 4 * kPointBlockSize);
    for (Eigen::Index i = 0; i < edge.cols(); ++i) {
        const double depth = i % 2 == 0 ? 10.0 : 0.0;
        // The camera looks along +x (ForwardCamera): u = 800 - 1000 y / x, v = 450 - 1000 z / x.
        edge.col(i) << float(depth), float(-(1600.0 - 800.0) * depth / 1000.0),
            float(i % 3 == 0 ? 0.0 : -450.0 * depth / 1000.0);
    }
    EXPECT_GE(ExpectCropsEqualTheScan(edge, camera, 0.0, &rng), 0u);
}

// A strided view (x, y, z of an (N, 4) row-major array, as numpy hands points in) is read in
// place and gives exactly the index of the packed points, blocks and all.
TEST(Frustum, StridedViewGivesThePackedCloudsIndex) {
    const PinholeCamera camera = ForwardCamera();
    std::mt19937_64 rng(10);
    const Points packed = RandomCloud(5000, 40.0f, &rng);
    Eigen::Matrix4Xf wide = Eigen::Matrix4Xf::Constant(4, packed.cols(), -7.0f);
    wide.topRows<3>() = packed;
    const Eigen::Map<const Points, Eigen::Unaligned, Eigen::OuterStride<>> rows(
        wide.data(), 3, wide.cols(), Eigen::OuterStride<>(4));
    const PointsView view(rows);
    ASSERT_EQ(view.data(), wide.data());  // no copy
    ASSERT_EQ(view.outerStride(), 4);
    PointBlocks packed_blocks, view_blocks;
    ComputePointBlocks(packed, &packed_blocks);
    ComputePointBlocks(view, &view_blocks);
    EXPECT_EQ(view_blocks.bounds, packed_blocks.bounds);
    ProjectedPoints expected, actual;
    ProjectPoints(packed, camera, &expected, 100.0, &packed_blocks);
    ProjectPoints(view, camera, &actual, 100.0, &view_blocks);
    ASSERT_GT(expected.by_column.size(), 100u);
    EXPECT_EQ(actual.by_column, expected.by_column);
    EXPECT_EQ(actual.column_start, expected.column_start);
    EXPECT_EQ(actual.u, expected.u);
    EXPECT_EQ(actual.v, expected.v);
    EXPECT_EQ(actual.depth, expected.depth);
}

TEST(Frustum, PointBlocksOfAnotherCloudAreAnError) {
    const PinholeCamera camera = ForwardCamera();
    std::mt19937_64 rng(10);
    const Points points = RandomCloud(100, 10.0f, &rng);
    PointBlocks blocks;
    ComputePointBlocks(RandomCloud(99, 10.0f, &rng), &blocks);
    ProjectedPoints projected;
    EXPECT_THROW(ProjectPoints(points, camera, &projected, 64.0, &blocks), std::invalid_argument);
    // Non-finite points neither widen nor break the bounds.
    Points nan_points = points;
    nan_points(0, 3) = std::nanf("");
    nan_points(2, 40) = std::numeric_limits<float>::infinity();
    ComputePointBlocks(nan_points, &blocks);
    ASSERT_EQ(blocks.bounds.size(), 6u * 4u);
    EXPECT_TRUE(std::isfinite(blocks.bounds[0]));
    EXPECT_TRUE(std::isinf(blocks.bounds[6 + 5]));
}

TEST(Frustum, EmptyCloudAndEmptyBoxGiveNoPoints) {
    const PinholeCamera camera = ForwardCamera();
    ProjectedPoints projected;
    ProjectPoints(Points(3, 0), camera, &projected);
    std::vector<int> indices = {1, 2, 3};
    CropFrustum(projected, {0, 0, 1600, 900}, {}, &indices);
    EXPECT_TRUE(indices.empty());
    Points one(3, 1);
    one << 10, 0, 0;
    ProjectPoints(one, camera, &projected);
    CropFrustum(projected, {900, 500, 800, 400}, {}, &indices);  // inverted = empty box
    EXPECT_TRUE(indices.empty());
    CropFrustum(projected, {799, 449, 801, 451}, {}, &indices);
    EXPECT_EQ(indices, std::vector<int>{0});
}

}  // namespace
}  // namespace frustum3d
