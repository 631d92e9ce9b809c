#include "frustum3d/core/geometry/frustum.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace frustum3d {
namespace {

constexpr int kBoxEdges[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                                  {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};

// The bounds of each block of points `stride` floats apart; kStride > 0 fixes the stride at
// compile time (packed points), so that the loop keeps its constant offsets.
template <size_t kStride>
void BlockBounds(const float* xyz, size_t stride, size_t n, float* bounds) {
    if constexpr (kStride != 0) stride = kStride;
    constexpr float kInf = std::numeric_limits<float>::infinity();
    const size_t count = (n + kPointBlockSize - 1) / kPointBlockSize;
    for (size_t b = 0; b < count; ++b) {
        float lo[3] = {kInf, kInf, kInf};
        float hi[3] = {-kInf, -kInf, -kInf};
        const size_t end = std::min(n, (b + 1) * kPointBlockSize);
        for (size_t i = b * kPointBlockSize; i < end; ++i) {
            for (int a = 0; a < 3; ++a) {
                const float c = xyz[stride * i + size_t(a)];
                // A NaN compares false and changes neither bound; an infinity widens them, which
                // keeps the block (the point itself is then not indexed, as without blocks).
                lo[a] = c < lo[a] ? c : lo[a];
                hi[a] = c > hi[a] ? c : hi[a];
            }
        }
        float* out = &bounds[6 * b];
        for (int a = 0; a < 3; ++a) {
            out[a] = lo[a];
            out[3 + a] = hi[a];
        }
    }
}

}  // namespace

void ComputePointBlocks(const PointsView& points, PointBlocks* blocks) {
    const size_t n = size_t(points.cols());
    blocks->points = n;
    blocks->bounds.resize(6 * ((n + kPointBlockSize - 1) / kPointBlockSize));
    const size_t stride = size_t(points.outerStride());  // 3 for Points, more for wider rows
    if (stride == 3) {
        BlockBounds<3>(points.data(), stride, n, blocks->bounds.data());
    } else {
        BlockBounds<0>(points.data(), stride, n, blocks->bounds.data());
    }
}

namespace {

// The five half-spaces (in the LiDAR frame, homogeneous [x, y, z, 1]) that hold every point in
// front of the camera projecting into a window: a point is in front and inside exactly when each
// plane gives >= 0. Built for the window grown by 2 px and 1 mm behind the camera, so that
// a point the float projection puts inside is inside these too.
struct WindowPlanes {
    Eigen::Matrix<double, 5, 4> planes;

    WindowPlanes(const Eigen::Matrix<double, 3, 4>& P, const Eigen::Matrix<double, 1, 4>& D,
                 const Box2D& window) {
        constexpr double kSparePixels = 2.0, kSpareDepth = 1e-3;
        const double x1 = window.x1 - kSparePixels, x2 = window.x2 + kSparePixels;
        const double y1 = window.y1 - kSparePixels, y2 = window.y2 + kSparePixels;
        planes.row(0) = P.row(0) - x1 * P.row(2);  // u >= x1 (w > 0)
        planes.row(1) = x2 * P.row(2) - P.row(0);  // u <= x2
        planes.row(2) = P.row(1) - y1 * P.row(2);  // v >= y1
        planes.row(3) = y2 * P.row(2) - P.row(1);  // v <= y2
        planes.row(4) = D;
        planes(4, 3) += kSpareDepth;  // depth > -1 mm
    }

    // False when no point of the box [lo, hi] can be in front and inside: some plane is negative
    // at the box corner where it is largest. NaN bounds keep the block.
    bool MayHold(const float* lo, const float* hi) const {
        for (int k = 0; k < 5; ++k) {
            double best = planes(k, 3);
            for (int a = 0; a < 3; ++a) {
                const double w = planes(k, a);
                best += w * double(w > 0.0 ? hi[a] : lo[a]);
            }
            if (best < 0.0) return false;
        }
        return true;
    }
};

}  // namespace

void ProjectPoints(const PointsView& points_lidar, const PinholeCamera& camera,
                   ProjectedPoints* out, double margin, const PointBlocks* blocks) {
    const size_t n = size_t(points_lidar.cols());
    thread_local PointBlocks own_blocks;
    if (blocks == nullptr) {
        ComputePointBlocks(points_lidar, &own_blocks);
        blocks = &own_blocks;
    } else if (blocks->points != n) {
        throw std::invalid_argument("ProjectPoints: point blocks of " +
                                    std::to_string(blocks->points) + " points for a cloud of " +
                                    std::to_string(n));
    }
    // One 3x4 matrix K [R | t] in single precision; the camera-frame depth is row 2 of [R | t].
    const Eigen::Matrix<double, 3, 4> rt = camera.T_cam_lidar.matrix().topRows<3>();
    const Eigen::Matrix<double, 3, 4> P_double = camera.K * rt;
    out->P = P_double.cast<float>();
    out->D = rt.row(2).cast<float>();
    const Eigen::Matrix<float, 3, 4>& P = out->P;
    const Eigen::Matrix<float, 1, 4>& D = out->D;
    // The crop window, cut into columns of kIndexColumnWidth pixels.
    margin = std::max(0.0, margin);
    out->window =
        Box2D{-margin, -margin, double(camera.width) + margin, double(camera.height) + margin};
    const WindowPlanes planes(P_double, rt.row(2), out->window);
    const float wx1 = float(out->window.x1), wy1 = float(out->window.y1);
    const float wx2 = float(out->window.x2), wy2 = float(out->window.y2);
    const float per_column = 1.0f / kIndexColumnWidth;  // a power of two: exact
    const int columns = int(std::ceil((out->window.x2 - out->window.x1) * per_column)) + 1;
    const float last_column = float(columns - 1);
    // Scratch of the counting sort, reused by every call on this thread: the inside points'
    // indices, columns and projections in point order.
    thread_local std::vector<int> point_scratch, column_scratch, fill_scratch;
    thread_local std::vector<float> u_scratch, v_scratch, depth_scratch;
    for (auto* scratch : {&point_scratch, &column_scratch}) scratch->resize(n);
    for (auto* scratch : {&u_scratch, &v_scratch, &depth_scratch}) scratch->resize(n);
    const float* __restrict xyz = points_lidar.data();
    const size_t stride = size_t(points_lidar.outerStride());
    float packed[3 * kPointBlockSize];
    int* __restrict inside_point = point_scratch.data();
    int* __restrict inside_column = column_scratch.data();
    float* __restrict inside_u = u_scratch.data();
    float* __restrict inside_v = v_scratch.data();
    float* __restrict inside_depth = depth_scratch.data();
    const float p00 = P(0, 0), p01 = P(0, 1), p02 = P(0, 2), p03 = P(0, 3);
    const float p10 = P(1, 0), p11 = P(1, 1), p12 = P(1, 2), p13 = P(1, 3);
    const float p20 = P(2, 0), p21 = P(2, 1), p22 = P(2, 2), p23 = P(2, 3);
    const float d0 = D(0), d1 = D(1), d2 = D(2), d3 = D(3);
    size_t count = 0;
    const size_t block_count = blocks->bounds.size() / 6;
    for (size_t b = 0; b < block_count; ++b) {
        const float* bounds = &blocks->bounds[6 * b];
        if (!planes.MayHold(bounds, bounds + 3)) continue;
        const size_t begin = b * kPointBlockSize;
        const size_t size = std::min(n - begin, size_t(kPointBlockSize));
        // Branch-free loops (random points would defeat the branch predictor). A point on the
        // camera plane gets an infinite or NaN placeholder (depth 0: never indexed); no test
        // here keeps the loop free of control flow, so it vectorizes.
        float u[kPointBlockSize], v[kPointBlockSize], depth[kPointBlockSize];
        const float* block = xyz + stride * begin;
        if (stride != 3) {  // a strided view (e.g. numpy's (N, 4)): packed first, per block
            for (size_t i = 0; i < size; ++i) {
                for (size_t a = 0; a < 3; ++a) packed[3 * i + a] = block[stride * i + a];
            }
            block = packed;
        }
        for (size_t i = 0; i < size; ++i) {
            const float x = block[3 * i], y = block[3 * i + 1], z = block[3 * i + 2];
            const float inv_w = 1.0f / (p20 * x + p21 * y + p22 * z + p23);
            u[i] = (p00 * x + p01 * y + p02 * z + p03) * inv_w;
            v[i] = (p10 * x + p11 * y + p12 * z + p13) * inv_w;
            depth[i] = d0 * x + d1 * y + d2 * z + d3;
        }
        // The points inside the window, compacted without a branch (the stores always happen;
        // only an inside point advances the count).
        for (size_t i = 0; i < size; ++i) {
            const bool inside =
                (depth[i] > 0.0f) & (u[i] >= wx1) & (u[i] <= wx2) & (v[i] >= wy1) & (v[i] <= wy2);
            inside_point[count] = int(begin + i);
            inside_column[count] =
                int(std::min(last_column, std::max(0.0f, (u[i] - wx1) * per_column)));
            inside_u[count] = u[i];
            inside_v[count] = v[i];
            inside_depth[count] = depth[i];
            count += size_t(inside);
        }
    }
    // The column index: a counting sort (stable, so point order holds within a column).
    std::vector<int>& start = out->column_start;
    start.assign(size_t(columns) + 1, 0);
    for (size_t k = 0; k < count; ++k) ++start[size_t(inside_column[k]) + 1];
    for (int c = 0; c < columns; ++c) start[size_t(c) + 1] += start[size_t(c)];
    out->by_column.resize(count);
    out->u.resize(count);
    out->v.resize(count);
    out->depth.resize(count);
    fill_scratch.assign(start.begin(), start.end() - 1);
    int* __restrict fill = fill_scratch.data();
    for (size_t k = 0; k < count; ++k) {
        const int slot = fill[inside_column[k]]++;
        out->by_column[size_t(slot)] = inside_point[k];
        out->u[size_t(slot)] = inside_u[k];
        out->v[size_t(slot)] = inside_v[k];
        out->depth[size_t(slot)] = inside_depth[k];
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
    // Clamped as floats: a coordinate far beyond the image would not convert to an int.
    const auto column = [&](float x) {
        return int(std::min(float(last), (x - left) * per_column));
    };
    const int c1 = x1 <= left ? 0 : column(x1);
    const int c2 = x2 < left ? -1 : column(x2);
    if (c2 < c1) return;
    for (size_t e = size_t(projected.column_start[size_t(c1)]);
         e < size_t(projected.column_start[size_t(c2) + 1]); ++e) {
        const float u = projected.u[e];
        const float v = projected.v[e];
        if (projected.depth[e] >= min_depth && u >= x1 && u <= x2 && v >= y1 && v <= y2) {
            indices->push_back(projected.by_column[e]);
        }
    }
    std::sort(indices->begin(), indices->end());
}

FrustumAxis FrustumAxisOf(const PinholeCamera& camera, const Box2D& box) {
    ValidateCamera(camera, "FrustumAxisOf");
    const Transform T_lidar_cam = camera.T_cam_lidar.inverse();
    const Eigen::Vector3d pixel(0.5 * (box.x1 + box.x2), 0.5 * (box.y1 + box.y2), 1.0);
    const Eigen::Vector3d ray_cam = camera.K.inverse() * pixel;
    FrustumAxis axis;
    axis.origin = T_lidar_cam.translation();
    axis.direction = (T_lidar_cam.linear() * ray_cam).normalized();
    return axis;
}

}  // namespace frustum3d
