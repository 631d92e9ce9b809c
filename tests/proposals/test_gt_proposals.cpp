// Ground-truth proposals on real frames: for every object whose projected 3D box lies wholly
// inside one image, the frustum holds (at least 95 % of) the LiDAR points inside the 3D box.
// Objects in front of the camera and inside the image project inside their 2D box by convexity,
// so anything short of 100 % would be a projection or frame bug.
//
// Labels beside unit (tests/CMakeLists.txt; gtest patterns, ':' between):
// ctest-label real-data: GtProposals.*FrustumsHoldTheBoxPoints

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "frustum3d/datasets/dataset.hpp"
#include "frustum3d/proposals/proposal.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

struct Coverage {
    int objects = 0;      // wholly inside one image, with >= 1 point in the box
    long in_box = 0;      // LiDAR points inside those boxes
    long in_frustum = 0;  // of them, in the object's frustum
    double worst = 1.0;   // smallest per-object fraction
};

void CheckFrame(const Frame& frame, Coverage* coverage) {
    GtProposalConfig config;
    config.all_cameras = true;
    const std::vector<Proposal> proposals = GenerateGtProposals(frame, config);
    for (const Proposal& p : proposals) {
        ASSERT_TRUE(p.gt_box.has_value());
        const CameraView& view = frame.cameras[p.camera_index];
        const auto whole = ProjectBoxUnclipped(*p.gt_box, view.camera, config.frustum);
        if (!whole || whole->x1 < 0 || whole->y1 < 0 || whole->x2 > view.camera.width ||
            whole->y2 > view.camera.height) {
            continue;
        }
        // All corners in front of the camera: nothing was clipped by the near plane.
        bool in_front = true;
        for (const auto& corner : BoxCorners(*p.gt_box)) {
            in_front &= (view.camera.T_cam_lidar * corner).z() > config.frustum.min_depth;
        }
        if (!in_front) continue;
        std::vector<int> frustum = p.frustum_indices;
        std::sort(frustum.begin(), frustum.end());
        long in_box = 0, in_frustum = 0;
        for (Eigen::Index i = 0; i < frame.points.cols(); ++i) {
            if (!BoxContains(*p.gt_box, frame.points.col(i).cast<double>())) continue;
            ++in_box;
            in_frustum += std::binary_search(frustum.begin(), frustum.end(), int(i)) ? 1 : 0;
        }
        if (in_box == 0) continue;
        ++coverage->objects;
        coverage->in_box += in_box;
        coverage->in_frustum += in_frustum;
        const double fraction = double(in_frustum) / double(in_box);
        coverage->worst = std::min(coverage->worst, fraction);
        EXPECT_GE(fraction, 0.95) << frame.token << " " << p.annotation_token << " in "
                                  << p.camera_name;
    }
}

void CheckDataset(const std::string& name, const std::string& dataroot, const std::string& version,
                  size_t max_frames, int min_objects) {
    DatasetOptions options;
    options.version = version;
    const auto dataset = OpenDataset(name, dataroot, options);
    Coverage coverage;
    for (size_t f = 0; f < std::min(max_frames, dataset->NumFrames()); ++f) {
        CheckFrame(dataset->LoadFrame(f, true), &coverage);
    }
    EXPECT_GE(coverage.objects, min_objects);
    EXPECT_EQ(coverage.in_frustum, coverage.in_box);
    std::printf(
        "%s: %d objects wholly inside an image, %ld of %ld box points in their frustum, "
        "worst object %.3f\n",
        dataroot.c_str(), coverage.objects, coverage.in_frustum, coverage.in_box, coverage.worst);
}

TEST(GtProposals, KittiFrustumsHoldTheBoxPoints) {
    FRUSTUM3D_REQUIRE_SHARED("data/kitti");
    CheckDataset("kitti", (testing::SharedDir() / "data/kitti").string(), "", 12, 20);
}

TEST(GtProposals, NuScenesKeyframeFrustumsHoldTheBoxPoints) {
    FRUSTUM3D_REQUIRE_SHARED("data/nuscenes-sample");
    CheckDataset("nuscenes", (testing::SharedDir() / "data/nuscenes-sample").string(),
                 "v1.0-sample", 1, 10);
}

TEST(GtProposals, PandaSetFrustumsHoldTheBoxPoints) {
    FRUSTUM3D_REQUIRE_SHARED("data/nuscenes-pandaset");
    CheckDataset("nuscenes", (testing::SharedDir() / "data/nuscenes-pandaset").string(),
                 "v1.0-pandaset", 5, 100);
}

}  // namespace
}  // namespace frustum3d
