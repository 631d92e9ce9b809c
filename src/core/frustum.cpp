#include "frustum3d/core/frustum.hpp"

#include <limits>

namespace frustum3d {
namespace {

constexpr int kBoxEdges[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                                  {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};

}  // namespace

void ProjectPoints(const Points& points_lidar, const PinholeCamera& camera, ProjectedPoints* out) {
    const Eigen::Index n = points_lidar.cols();
    out->u.resize(n);
    out->v.resize(n);
    out->depth.resize(n);
    // One 3x4 matrix K [R | t] in single precision; the camera-frame depth is row 2 of [R | t].
    const Eigen::Matrix<double, 3, 4> rt = camera.T_cam_lidar.matrix().topRows<3>();
    const Eigen::Matrix<float, 3, 4> projection = (camera.K * rt).cast<float>();
    const Eigen::Matrix<float, 1, 4> depth_row = rt.row(2).cast<float>();
    for (Eigen::Index i = 0; i < n; ++i) {
        const Eigen::Vector4f p(points_lidar(0, i), points_lidar(1, i), points_lidar(2, i), 1.0f);
        const Eigen::Vector3f uvw = projection * p;
        const float depth = depth_row.dot(p);
        out->depth[i] = depth;
        // Points behind the camera keep a finite placeholder; CropFrustum rejects them by depth.
        const float inv_w = uvw.z() != 0.0f ? 1.0f / uvw.z() : 0.0f;
        out->u[i] = uvw.x() * inv_w;
        out->v[i] = uvw.y() * inv_w;
    }
}

std::optional<Box2D> ProjectBoxUnclipped(const Box3D& box_lidar, const PinholeCamera& camera,
                                         const FrustumConfig& config) {
    const auto corners = BoxCorners(box_lidar);
    std::array<Eigen::Vector3d, 8> cam;
    for (int i = 0; i < 8; ++i) cam[i] = camera.T_cam_lidar * corners[i];

    // The box clipped to the half-space z >= near_plane is a convex polyhedron whose vertices are
    // the corners in front of the plane and the points where edges cross it; its image is the
    // convex hull of their projections, so their bounding rectangle is the box's 2D box.
    double x1 = std::numeric_limits<double>::infinity(), y1 = x1;
    double x2 = -std::numeric_limits<double>::infinity(), y2 = x2;
    int vertices = 0;
    auto add = [&](const Eigen::Vector3d& p) {
        const Eigen::Vector2d uv = ProjectCameraPoint(camera.K, p);
        x1 = std::min(x1, uv.x());
        y1 = std::min(y1, uv.y());
        x2 = std::max(x2, uv.x());
        y2 = std::max(y2, uv.y());
        ++vertices;
    };
    const double near = config.near_plane;
    for (const auto& p : cam) {
        if (p.z() >= near) add(p);
    }
    for (const auto& edge : kBoxEdges) {
        const Eigen::Vector3d& a = cam[edge[0]];
        const Eigen::Vector3d& b = cam[edge[1]];
        if ((a.z() >= near) != (b.z() >= near)) {
            const double t = (near - a.z()) / (b.z() - a.z());
            add(a + t * (b - a));
        }
    }
    if (vertices == 0) return std::nullopt;
    return Box2D{x1, y1, x2, y2};
}

std::optional<Box2D> ProjectBoxToImage(const Box3D& box_lidar, const PinholeCamera& camera,
                                       const FrustumConfig& config) {
    const auto full = ProjectBoxUnclipped(box_lidar, camera, config);
    if (!full) return std::nullopt;
    const Box2D visible = Intersect(*full, camera.ImageBox());
    if (visible.Empty()) return std::nullopt;
    return visible;
}

Box2D CropRegionOf(const Box2D& box, int image_width, int image_height,
                   const FrustumConfig& config) {
    Box2D region = box;
    if (config.truncated_extension <= 0.0) return region;
    const double sideways = config.truncated_extension * box.Height();
    const double vertical = 0.5 * sideways;
    if (box.x1 <= kImageBorderMargin) region.x1 -= sideways;
    if (box.x2 >= image_width - kImageBorderMargin) region.x2 += sideways;
    if (box.y1 <= kImageBorderMargin) region.y1 -= vertical;
    if (box.y2 >= image_height - kImageBorderMargin) region.y2 += vertical;
    return region;
}

void CropFrustum(const ProjectedPoints& projected, const Box2D& box, const FrustumConfig& config,
                 std::vector<int>* indices) {
    indices->clear();
    const float min_depth = float(config.min_depth);
    const float x1 = float(box.x1), y1 = float(box.y1), x2 = float(box.x2), y2 = float(box.y2);
    const size_t n = projected.depth.size();
    for (size_t i = 0; i < n; ++i) {
        const float u = projected.u[i];
        const float v = projected.v[i];
        if (projected.depth[i] >= min_depth && u >= x1 && u <= x2 && v >= y1 && v <= y2) {
            indices->push_back(int(i));
        }
    }
}

}  // namespace frustum3d
