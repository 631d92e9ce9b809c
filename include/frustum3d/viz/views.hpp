#pragma once
// Pictures of what the detector saw: the camera image with the proposal, the frustum's points
// coloured by cluster and the projected 3D boxes; and a bird's-eye view of the sweep with the
// frustums as wedges. Ground truth is drawn green, predictions red; a line marks the heading.

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "frustum3d/core/detector/detector.hpp"
#include "frustum3d/core/geometry/box3d.hpp"
#include "frustum3d/core/geometry/camera.hpp"

namespace frustum3d {

/// One object to draw.
struct ViewObject {
    int camera = 0;                      ///< index into the cameras passed along
    Box2D box2d;                         ///< the proposal [px]
    std::optional<Box3D> truth;          ///< LiDAR frame
    std::optional<Box3D> predicted;      ///< LiDAR frame
    const ObjectTrace* trace = nullptr;  ///< frustum / cluster point sets (may be null)
    std::string caption;                 ///< drawn above the 2D box
};

struct CameraViewStyle {
    int point_radius_px = 2;  ///< frustum points; the chosen cluster's are one pixel larger
    int line_px = 2;          ///< box edges
    double near_m = 0.1;      ///< 3D box edges are clipped to this camera depth [m]
};

/// The image (or a grey canvas of the camera's size when `image` is empty) with every object of
/// `camera_index` drawn on it. `points` are the frame's LiDAR points (the traces index them).
cv::Mat DrawCameraView(const cv::Mat& image, const std::vector<PinholeCamera>& cameras,
                       int camera_index, const Points& points,
                       const std::vector<ViewObject>& objects, const CameraViewStyle& style = {});

struct BevStyle {
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();  ///< LiDAR x, y at the picture's centre [m]
    double half_extent_m = 40.0;   ///< the picture shows centre +- this in x and y [m]
    int size_px = 800;             ///< square picture side [px]
    double grid_m = 10.0;          ///< metric grid spacing [m]
    double wedge_length_m = 60.0;  ///< how far the frustum wedges are drawn [m]
};

/// Bird's-eye view (LiDAR x up, y left): every point by height, the objects' frustum wedges,
/// their clusters, ground truth and predicted boxes, a metric grid with labels.
cv::Mat DrawBev(const Points& points, const std::vector<PinholeCamera>& cameras,
                const std::vector<ViewObject>& objects, const BevStyle& style = {});

/// A distinct colour per cluster label (BGR); noise is dark grey.
cv::Scalar ClusterColor(int label);

}  // namespace frustum3d
