#include "frustum3d/core/frustum.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace frustum3d {
namespace {

constexpr int kBoxEdges[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                                  {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};

}  // namespace

double CropWindowMargin(const PinholeCamera& camera, const FrustumConfig& config) {
    return kCropWindowMargin + std::max(0.0, config.truncated_extension) * double(camera.height);
}

void ProjectPoints(const Points& points_lidar, const PinholeCamera& camera, ProjectedPoints* out,
                   double margin) {
    const size_t n = size_t(points_lidar.cols());
    out->u.resize(n);
    out->v.resize(n);
    out->depth.resize(n);
    // One 3x4 matrix K [R | t] in single precision; the camera-frame depth is row 2 of [R | t].
    const Eigen::Matrix<double, 3, 4> rt = camera.T_cam_lidar.matrix().topRows<3>();
    const Eigen::Matrix<float, 3, 4> P = (camera.K * rt).cast<float>();
    const Eigen::Matrix<float, 1, 4> D = rt.row(2).cast<float>();
    // The crop window, cut into columns of kIndexColumnWidth pixels.
    margin = std::max(0.0, margin);
    out->window =
        Box2D{-margin, -margin, double(camera.width) + margin, double(camera.height) + margin};
    const float wx1 = float(out->window.x1), wy1 = float(out->window.y1);
    const float wx2 = float(out->window.x2), wy2 = float(out->window.y2);
    const float per_column = 1.0f / kIndexColumnWidth;  // a power of two: exact
    const int columns = int(std::ceil((out->window.x2 - out->window.x1) * per_column)) + 1;
    // Scratch of the counting sort, reused by every call on this thread.
    thread_local std::vector<int> column_scratch, inside_scratch, fill_scratch;
    column_scratch.resize(n);
    const float* __restrict xyz = points_lidar.data();
    float* __restrict u = out->u.data();
    float* __restrict v = out->v.data();
    float* __restrict depth = out->depth.data();
    int* __restrict column = column_scratch.data();
    const float p00 = P(0, 0), p01 = P(0, 1), p02 = P(0, 2), p03 = P(0, 3);
    const float p10 = P(1, 0), p11 = P(1, 1), p12 = P(1, 2), p13 = P(1, 3);
    const float p20 = P(2, 0), p21 = P(2, 1), p22 = P(2, 2), p23 = P(2, 3);
    const float d0 = D(0), d1 = D(1), d2 = D(2), d3 = D(3);
    // Branch-free loops (random points would defeat the branch predictor); points behind the
    // camera keep a finite placeholder and are not indexed.
    for (size_t i = 0; i < n; ++i) {
        const float x = xyz[3 * i], y = xyz[3 * i + 1], z = xyz[3 * i + 2];
        const float pw = p20 * x + p21 * y + p22 * z + p23;
        // A point on the camera plane gets an infinite or NaN placeholder (depth 0: never
        // indexed); no test here keeps the loop free of control flow, so it vectorizes.
        const float inv_w = 1.0f / pw;
        u[i] = (p00 * x + p01 * y + p02 * z + p03) * inv_w;
        v[i] = (p10 * x + p11 * y + p12 * z + p13) * inv_w;
        depth[i] = d0 * x + d1 * y + d2 * z + d3;
    }
    // The points inside the window with their columns, compacted without a branch (the store
    // always happens; only an inside point advances the count).
    const float last_column = float(columns - 1);
    inside_scratch.resize(n);
    int* __restrict inside_points = inside_scratch.data();
    size_t inside_count = 0;
    for (size_t i = 0; i < n; ++i) {
        const bool inside =
            (depth[i] > 0.0f) & (u[i] >= wx1) & (u[i] <= wx2) & (v[i] >= wy1) & (v[i] <= wy2);
        inside_points[inside_count] = int(i);
        column[inside_count] =
            int(std::min(last_column, std::max(0.0f, (u[i] - wx1) * per_column)));
        inside_count += size_t(inside);
    }
    // The column index: a counting sort (stable, so point order holds within a column).
    std::vector<int>& start = out->column_start;
    start.assign(size_t(columns) + 1, 0);
    for (size_t k = 0; k < inside_count; ++k) ++start[size_t(column[k]) + 1];
    for (int c = 0; c < columns; ++c) start[size_t(c) + 1] += start[size_t(c)];
    out->by_column.resize(inside_count);
    fill_scratch.assign(start.begin(), start.end() - 1);
    int* __restrict fill = fill_scratch.data();
    int* __restrict by_column = out->by_column.data();
    for (size_t k = 0; k < inside_count; ++k) by_column[fill[column[k]]++] = inside_points[k];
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
    if (projected.column_start.size() < 2) return;
    const float min_depth = float(config.min_depth);
    const float x1 = float(box.x1), y1 = float(box.y1), x2 = float(box.x2), y2 = float(box.y2);
    if (!(x2 >= x1 && y2 >= y1)) return;
    // The columns the box covers: the same float rule as the index, so none is missed.
    const float left = float(projected.window.x1);
    const float per_column = 1.0f / kIndexColumnWidth;
    const int last = int(projected.column_start.size()) - 2;
    const int c1 = x1 <= left ? 0 : std::min(last, int((x1 - left) * per_column));
    const int c2 = x2 < left ? -1 : std::min(last, int((x2 - left) * per_column));
    if (c2 < c1) return;
    const int* entries = projected.by_column.data();
    for (int e = projected.column_start[size_t(c1)]; e < projected.column_start[size_t(c2) + 1];
         ++e) {
        const size_t i = size_t(entries[e]);
        const float u = projected.u[i];
        const float v = projected.v[i];
        if (projected.depth[i] >= min_depth && u >= x1 && u <= x2 && v >= y1 && v <= y2) {
            indices->push_back(int(i));
        }
    }
    std::sort(indices->begin(), indices->end());
}

}  // namespace frustum3d
