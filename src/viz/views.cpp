#include "frustum3d/viz/views.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace frustum3d {
namespace {

const cv::Scalar kTruthColor(60, 200, 60);      // green
const cv::Scalar kPredictedColor(40, 40, 230);  // red
const cv::Scalar kProposalColor(0, 210, 255);   // amber
const cv::Scalar kGroundColor(150, 150, 150);   // frustum points removed as ground

constexpr std::array<std::array<int, 2>, 12> kEdges = {{{0, 1},
                                                        {1, 2},
                                                        {2, 3},
                                                        {3, 0},
                                                        {4, 5},
                                                        {5, 6},
                                                        {6, 7},
                                                        {7, 4},
                                                        {0, 4},
                                                        {1, 5},
                                                        {2, 6},
                                                        {3, 7}}};

cv::Point2d Project(const PinholeCamera& camera, const Eigen::Vector3d& p_cam) {
    const Eigen::Vector3d uvw = camera.K * p_cam;
    return {uvw.x() / uvw.z(), uvw.y() / uvw.z()};
}

// A 3D segment (LiDAR frame) clipped to the camera's near plane and drawn; nothing when it lies
// wholly behind.
void DrawSegment(cv::Mat* canvas, const PinholeCamera& camera, const Eigen::Vector3d& a_lidar,
                 const Eigen::Vector3d& b_lidar, double near, const cv::Scalar& color, int px) {
    Eigen::Vector3d a = camera.T_cam_lidar * a_lidar, b = camera.T_cam_lidar * b_lidar;
    if (a.z() < near && b.z() < near) return;
    if (a.z() < near) a = a + (b - a) * ((near - a.z()) / (b.z() - a.z()));
    if (b.z() < near) b = b + (a - b) * ((near - b.z()) / (a.z() - b.z()));
    cv::line(*canvas, Project(camera, a), Project(camera, b), color, px, cv::LINE_AA);
}

Eigen::Vector3d FrontCentre(const Box3D& box) {
    return box.center + 0.5 * box.l * Eigen::Vector3d(std::cos(box.yaw), std::sin(box.yaw), 0.0);
}

void DrawBox3D(cv::Mat* canvas, const PinholeCamera& camera, const Box3D& box, double near,
               const cv::Scalar& color, int px) {
    const auto corners = BoxCorners(box);
    for (const auto& edge : kEdges) {
        DrawSegment(canvas, camera, corners[edge[0]], corners[edge[1]], near, color, px);
    }
    DrawSegment(canvas, camera, box.center, FrontCentre(box), near, color, px);
}

void DrawTextWithBackground(cv::Mat* canvas, const std::string& text, cv::Point origin,
                            double scale, const cv::Scalar& color) {
    int baseline = 0;
    const cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline);
    origin.y = std::max(origin.y, size.height + 2);
    cv::rectangle(*canvas, origin + cv::Point(-2, baseline),
                  origin + cv::Point(size.width + 2, -size.height - 2), cv::Scalar(0, 0, 0),
                  cv::FILLED);
    cv::putText(*canvas, text, origin, cv::FONT_HERSHEY_SIMPLEX, scale, color, 1, cv::LINE_AA);
}

}  // namespace

cv::Scalar ClusterColor(int label) {
    if (label < 0) return {70, 70, 70};
    static const std::array<cv::Scalar, 8> palette = {
        cv::Scalar(255, 160, 40),  cv::Scalar(255, 60, 200),  cv::Scalar(40, 220, 255),
        cv::Scalar(180, 255, 80),  cv::Scalar(120, 120, 255), cv::Scalar(255, 255, 60),
        cv::Scalar(200, 130, 255), cv::Scalar(90, 200, 160)};
    return palette[size_t(label) % palette.size()];
}

cv::Mat DrawCameraView(const cv::Mat& image, const std::vector<PinholeCamera>& cameras,
                       int camera_index, const Points& points,
                       const std::vector<ViewObject>& objects, const CameraViewStyle& style) {
    if (camera_index < 0 || size_t(camera_index) >= cameras.size()) {
        throw std::invalid_argument("DrawCameraView: camera index out of range");
    }
    const PinholeCamera& camera = cameras[camera_index];
    cv::Mat canvas;
    if (image.empty()) {
        canvas = cv::Mat(camera.height, camera.width, CV_8UC3, cv::Scalar(90, 90, 90));
    } else if (image.channels() == 1) {
        cv::cvtColor(image, canvas, cv::COLOR_GRAY2BGR);
    } else {
        canvas = image.clone();
    }
    auto draw_point = [&](int index, const cv::Scalar& color, int radius) {
        const Eigen::Vector3d p = camera.T_cam_lidar * points.col(index).cast<double>();
        if (p.z() < style.near_m) return;
        cv::circle(canvas, Project(camera, p), radius, color, cv::FILLED, cv::LINE_AA);
    };
    for (const ViewObject& object : objects) {
        if (object.camera != camera_index) continue;
        if (object.trace != nullptr) {
            const ObjectTrace& t = *object.trace;
            // Ground first (small, grey), then the clusters, then the chosen points on top.
            std::vector<int> object_sorted = t.object;
            std::sort(object_sorted.begin(), object_sorted.end());
            for (const int i : t.frustum) {
                if (!std::binary_search(object_sorted.begin(), object_sorted.end(), i))
                    draw_point(i, kGroundColor, 1);
            }
            for (size_t k = 0; k < t.object.size() && k < t.labels.size(); ++k) {
                if (t.labels[k] != t.chosen_label || t.chosen_label < 0)
                    draw_point(t.object[k], ClusterColor(t.labels[k]), style.point_radius_px);
            }
            for (const int i : t.chosen) draw_point(i, {255, 255, 255}, style.point_radius_px + 1);
        }
        cv::rectangle(canvas, cv::Point2d(object.box2d.x1, object.box2d.y1),
                      cv::Point2d(object.box2d.x2, object.box2d.y2), kProposalColor, style.line_px);
        if (object.truth) {
            DrawBox3D(&canvas, camera, *object.truth, style.near_m, kTruthColor, style.line_px);
        }
        if (object.predicted) {
            DrawBox3D(&canvas, camera, *object.predicted, style.near_m, kPredictedColor,
                      style.line_px);
        }
        if (!object.caption.empty()) {
            DrawTextWithBackground(&canvas, object.caption,
                                   cv::Point(int(object.box2d.x1), int(object.box2d.y1) - 6), 0.6,
                                   {255, 255, 255});
        }
    }
    DrawTextWithBackground(&canvas, "green: truth  red: prediction  amber: proposal", {8, 24}, 0.6,
                           {255, 255, 255});
    return canvas;
}

cv::Mat DrawBev(const Points& points, const std::vector<PinholeCamera>& cameras,
                const std::vector<ViewObject>& objects, const BevStyle& style) {
    if (!(style.half_extent_m > 0.0) || style.size_px < 16) {
        throw std::invalid_argument("DrawBev: half_extent_m must be > 0 and size_px >= 16");
    }
    const int n = style.size_px;
    const double scale = n / (2.0 * style.half_extent_m);  // px per m
    cv::Mat canvas(n, n, CV_8UC3, cv::Scalar(25, 25, 25));
    // LiDAR x points up, y to the left.
    auto to_px = [&](const Eigen::Vector2d& xy) {
        return cv::Point2d(0.5 * n - (xy.y() - style.centre.y()) * scale,
                           0.5 * n - (xy.x() - style.centre.x()) * scale);
    };

    // Metric grid with labels.
    const double lo_x = style.centre.x() - style.half_extent_m;
    const double lo_y = style.centre.y() - style.half_extent_m;
    const double hi_x = style.centre.x() + style.half_extent_m;
    const double hi_y = style.centre.y() + style.half_extent_m;
    if (style.grid_m > 0.0) {
        for (double x = std::ceil(lo_x / style.grid_m) * style.grid_m; x <= hi_x;
             x += style.grid_m) {
            const cv::Point2d a = to_px({x, lo_y}), b = to_px({x, hi_y});
            cv::line(canvas, a, b, cv::Scalar(60, 60, 60), 1);
            char text[32];
            std::snprintf(text, sizeof text, "x %.0f", x);
            cv::putText(canvas, text, cv::Point2d(4, a.y - 3), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                        cv::Scalar(140, 140, 140), 1, cv::LINE_AA);
        }
        for (double y = std::ceil(lo_y / style.grid_m) * style.grid_m; y <= hi_y;
             y += style.grid_m) {
            const cv::Point2d a = to_px({lo_x, y}), b = to_px({hi_x, y});
            cv::line(canvas, a, b, cv::Scalar(60, 60, 60), 1);
            char text[32];
            std::snprintf(text, sizeof text, "y %.0f", y);
            cv::putText(canvas, text, cv::Point2d(a.x + 3, n - 6), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                        cv::Scalar(140, 140, 140), 1, cv::LINE_AA);
        }
    }

    // Frustum wedges, translucent, under the points.
    cv::Mat overlay = canvas.clone();
    for (const ViewObject& object : objects) {
        if (object.camera < 0 || size_t(object.camera) >= cameras.size()) continue;
        const PinholeCamera& camera = cameras[object.camera];
        const Transform T_lidar_cam = camera.T_cam_lidar.inverse();
        const Eigen::Vector2d origin = T_lidar_cam.translation().head<2>();
        const Eigen::Matrix3d K_inv = camera.K.inverse();
        const double v = 0.5 * (object.box2d.y1 + object.box2d.y2);
        std::vector<cv::Point> wedge = {to_px(origin)};
        for (const double u : {object.box2d.x1, object.box2d.x2}) {
            const Eigen::Vector3d ray = T_lidar_cam.linear() * (K_inv * Eigen::Vector3d(u, v, 1));
            const Eigen::Vector2d dir = ray.head<2>().normalized();
            wedge.push_back(to_px(origin + style.wedge_length_m * dir));
        }
        cv::fillConvexPoly(overlay, wedge, cv::Scalar(90, 70, 30), cv::LINE_AA);
    }
    cv::addWeighted(overlay, 0.5, canvas, 0.5, 0.0, canvas);

    // Points by height: dark low, bright high.
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
        const Eigen::Vector3f p = points.col(i);
        if (!p.allFinite()) continue;
        const cv::Point2d q = to_px(p.head<2>().cast<double>());
        const int col = int(q.x), row = int(q.y);
        if (col < 0 || row < 0 || col >= n || row >= n) continue;
        const double t = std::clamp((p.z() + 2.5) / 4.0, 0.0, 1.0);
        const auto level = uchar(90 + 150 * t);
        canvas.at<cv::Vec3b>(row, col) = cv::Vec3b(level, level, level);
    }
    for (const ViewObject& object : objects) {
        if (object.trace == nullptr) continue;
        const ObjectTrace& t = *object.trace;
        for (size_t k = 0; k < t.object.size() && k < t.labels.size(); ++k) {
            const Eigen::Vector2d xy = points.col(t.object[k]).head<2>().cast<double>();
            cv::circle(canvas, to_px(xy), 1, ClusterColor(t.labels[k]), cv::FILLED);
        }
        for (const int i : t.chosen) {
            cv::circle(canvas, to_px(points.col(i).head<2>().cast<double>()), 2,
                       cv::Scalar(255, 255, 255), cv::FILLED);
        }
    }
    auto draw_box = [&](const Box3D& box, const cv::Scalar& color) {
        std::vector<cv::Point> polygon;
        for (const auto& c : BevCorners(box)) polygon.push_back(to_px(c));
        cv::polylines(canvas, polygon, true, color, 2, cv::LINE_AA);
        cv::line(canvas, to_px(box.center.head<2>()), to_px(FrontCentre(box).head<2>()), color, 2,
                 cv::LINE_AA);
    };
    for (const ViewObject& object : objects) {
        if (object.truth) draw_box(*object.truth, kTruthColor);
        if (object.predicted) draw_box(*object.predicted, kPredictedColor);
    }
    DrawTextWithBackground(&canvas, "BEV (x up, y left): green truth, red prediction", {8, 20}, 0.5,
                           {255, 255, 255});
    return canvas;
}

}  // namespace frustum3d
