// Flat-shaded rendering of the simulated scenes into palette images, and the PNG encoder.

#include "frustum3d/synth/render.hpp"

#include <libdeflate.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace frustum3d::synth {
namespace {

// Palette layout: families of the ground and sky shaded by distance, then the base colours in
// four face shades.
constexpr int kSky = 0, kSkyLevels = 16;
constexpr int kAsphalt = 16, kTerrainShades = 32, kMarking = 48, kSidewalk = 56;
constexpr int kGroundLevels = 16, kSmallLevels = 8;
constexpr int kShaded = 64, kShades = 4;
constexpr double kShadeFactor[kShades] = {1.0, 0.84, 0.68, 0.52};
constexpr double kNear = 0.1;  // [m]

Rgb Scale(Rgb c, double f) {
    auto s = [f](uint8_t v) { return uint8_t(std::clamp(std::round(v * f), 0.0, 255.0)); };
    return {s(c.r), s(c.g), s(c.b)};
}

Rgb Mix(Rgb a, Rgb b, double f) {
    auto m = [f](uint8_t x, uint8_t y) { return uint8_t(std::round(x + (y - x) * f)); };
    return {m(a.r, b.r), m(a.g, b.g), m(a.b, b.b)};
}

constexpr Rgb kHaze = {186, 196, 206};

/// v clamped to [lo, hi] while still a double, then converted. Converting a double outside int's
/// range is undefined behaviour, and far off-screen vertices or rays grazing the horizon give
/// such values. NaN gives lo.
int ClampToInt(double v, int lo, int hi) {
    return std::isnan(v) ? lo : int(std::clamp(v, double(lo), double(hi)));
}

int DistanceLevel(double t, int levels) {
    // Roughly logarithmic: near ground is darkest, far ground fades into the haze.
    return ClampToInt(std::log2(std::max(t, 2.0) / 2.0) * levels / 7.0, 0, levels - 1);
}

uint8_t GroundIndex(Material material, double t) {
    switch (material) {
        case Material::kLaneMarking:
            return uint8_t(kMarking + DistanceLevel(t, kSmallLevels));
        case Material::kConcrete:
            return uint8_t(kSidewalk + DistanceLevel(t, kSmallLevels));
        case Material::kTerrain:
            return uint8_t(kTerrainShades + DistanceLevel(t, kGroundLevels));
        default:
            return uint8_t(kAsphalt + DistanceLevel(t, kGroundLevels));
    }
}

uint8_t FaceIndex(uint8_t colour, const Eigen::Vector3d& normal) {
    static const Eigen::Vector3d kSun = Eigen::Vector3d(0.35, 0.25, 0.9).normalized();
    const double factor = 0.45 + 0.55 * std::max(0.0, normal.dot(kSun));
    const int shade = std::clamp(int((1.0 - factor) / 0.14), 0, kShades - 1);
    return uint8_t(kShaded + kShades * std::min<int>(colour, kBaseColours - 1) + shade);
}

/// A convex polygon in pixels with its inverse depth as an affine function of (u, v).
struct ScreenPolygon {
    std::array<Eigen::Vector2d, 8> v;
    int n = 0;
    Eigen::Vector3d w;  ///< 1/z = w.x u + w.y v + w.z
};

/// Calls fn(row, first, last) for the pixel centres (u = column, v = row) inside the polygon.
template <class Fn>
void ForEachSpan(const ScreenPolygon& p, int width, int height, Fn&& fn) {
    double vmin = p.v[0].y(), vmax = vmin;
    for (int i = 1; i < p.n; ++i) {
        vmin = std::min(vmin, p.v[i].y());
        vmax = std::max(vmax, p.v[i].y());
    }
    const int r0 = ClampToInt(std::ceil(vmin), 0, height),
              r1 = ClampToInt(std::floor(vmax), -1, height - 1);
    for (int row = r0; row <= r1; ++row) {
        double xl = 1e30, xr = -1e30;
        for (int i = 0; i < p.n; ++i) {
            const Eigen::Vector2d& a = p.v[i];
            const Eigen::Vector2d& b = p.v[(i + 1) % p.n];
            if ((a.y() <= row && row <= b.y()) || (b.y() <= row && row <= a.y())) {
                const double dy = b.y() - a.y();
                const double x =
                    std::abs(dy) < 1e-12 ? a.x() : a.x() + (row - a.y()) * (b.x() - a.x()) / dy;
                if (std::abs(dy) < 1e-12) {
                    xl = std::min({xl, a.x(), b.x()});
                    xr = std::max({xr, a.x(), b.x()});
                } else {
                    xl = std::min(xl, x);
                    xr = std::max(xr, x);
                }
            }
        }
        const int c0 = ClampToInt(std::ceil(xl), 0, width),
                  c1 = ClampToInt(std::floor(xr), -1, width - 1);
        if (c0 <= c1) fn(row, c0, c1);
    }
}

/// Clips a camera-frame polygon to z >= near and projects it; false when nothing is left.
bool ProjectFace(const std::array<Eigen::Vector3d, 4>& corners, const Eigen::Matrix3d& K,
                 ScreenPolygon* out) {
    std::array<Eigen::Vector3d, 8> clipped;
    int n = 0;
    for (int i = 0; i < 4; ++i) {
        const Eigen::Vector3d& a = corners[i];
        const Eigen::Vector3d& b = corners[(i + 1) % 4];
        const bool in_a = a.z() >= kNear, in_b = b.z() >= kNear;
        if (in_a) clipped[n++] = a;
        if (in_a != in_b) clipped[n++] = a + (b - a) * ((kNear - a.z()) / (b.z() - a.z()));
    }
    if (n < 3) return false;
    out->n = n;
    for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d uvw = K * clipped[i];
        out->v[i] = {uvw.x() / uvw.z(), uvw.y() / uvw.z()};
    }
    // The face plane n.X = d in the camera frame gives 1/z affine in the pixel coordinates.
    const Eigen::Vector3d normal = (corners[1] - corners[0]).cross(corners[3] - corners[0]);
    const double d = normal.dot(corners[0]);
    if (std::abs(d) < 1e-12) return false;  // seen edge-on
    out->w = K.inverse().transpose() * normal / d;
    return true;
}

}  // namespace

const std::array<Rgb, kBaseColours>& BaseColours() {
    static const std::array<Rgb, kBaseColours> colours = {{
        {170, 168, 160},                                                     // concrete
        {176, 150, 120}, {140, 140, 150}, {200, 190, 170}, {120, 90, 70},    // buildings
        {160, 170, 180}, {210, 205, 195},                                    //
        {150, 140, 130},                                                     // wall
        {120, 124, 128}, {30, 90, 170},                                      // metal, sign
        {90, 70, 50},    {60, 110, 50},   {80, 130, 60},                     // bark, foliage
        {25, 25, 28},    {40, 55, 70},                                       // tyre, glass
        {200, 200, 205}, {20, 20, 22},    {150, 20, 25},   {30, 50, 120},    // car paints
        {130, 132, 136}, {235, 235, 230}, {60, 80, 60},    {180, 150, 40},   //
        {90, 40, 30},    {70, 100, 140},                                     //
        {210, 210, 210}, {180, 40, 30},   {40, 90, 60},    {220, 170, 30},   // truck paints
        {200, 200, 195}, {120, 110, 100}, {60, 70, 90},                      // cargo
        {220, 60, 40},   {240, 200, 40},  {40, 110, 190},                    // bus paints
        {230, 190, 160}, {190, 140, 100}, {110, 75, 50},                     // skin
        {40, 40, 45},    {30, 50, 100},   {120, 30, 30},   {200, 200, 200},  // cloth
        {90, 90, 60},    {170, 120, 60},  {60, 100, 120},  {140, 80, 140},   //
    }};
    return colours;
}

const std::array<Rgb, 256>& Palette() {
    static const std::array<Rgb, 256> palette = [] {
        std::array<Rgb, 256> p{};
        for (int i = 0; i < kSkyLevels; ++i) {
            p[kSky + i] = Mix(kHaze, Rgb{110, 150, 205}, double(i) / (kSkyLevels - 1));
        }
        for (int i = 0; i < kGroundLevels; ++i) {
            const double f = double(i) / (kGroundLevels - 1);
            p[kAsphalt + i] = Mix(Rgb{62, 62, 66}, kHaze, 0.7 * f);
            p[kTerrainShades + i] = Mix(Rgb{95, 120, 70}, kHaze, 0.7 * f);
        }
        for (int i = 0; i < kSmallLevels; ++i) {
            const double f = double(i) / (kSmallLevels - 1);
            p[kMarking + i] = Mix(Rgb{225, 225, 215}, kHaze, 0.5 * f);
            p[kSidewalk + i] = Mix(Rgb{150, 148, 142}, kHaze, 0.6 * f);
        }
        for (int c = 0; c < kBaseColours; ++c) {
            for (int s = 0; s < kShades; ++s) {
                p[kShaded + kShades * c + s] = Scale(BaseColours()[c], kShadeFactor[s]);
            }
        }
        return p;
    }();
    return palette;
}

namespace {

// ---------------------------------------------------------------------------------------------
// 1. Sky and ground.

/// The camera's rays against the ground plane tangent to the terrain under the camera.
struct GroundRays {
    Eigen::Matrix3d R, Kinv;  ///< road <- camera rotation, inverse intrinsics
    Eigen::Vector3d o;        ///< camera centre in the road frame
    Eigen::Vector3d du;       ///< ray direction step per column (road frame)
    Eigen::Vector3d n;        ///< ground plane normal (not unit)
    double k = 0.0;           ///< n . (ground point under the camera - o)
};

GroundRays MakeGroundRays(const Scene& scene, const CameraModel& camera) {
    GroundRays rays;
    rays.R = camera.T_road_cam.linear();
    rays.o = camera.T_road_cam.translation();
    rays.Kinv = camera.K.inverse();
    const Eigen::Vector3d& o = rays.o;
    const Eigen::Vector2d g = scene.terrain.Gradient(o.x(), o.y());
    rays.n = Eigen::Vector3d(-g.x(), -g.y(), 1.0);
    rays.k = rays.n.dot(Eigen::Vector3d(o.x(), o.y(), scene.terrain.Height(o.x(), o.y())) - o);
    rays.du = rays.R * rays.Kinv.col(0);
    return rays;
}

/// The road-frame y of every boundary between ground materials: painted line edges, kerbs and
/// the backs of the sidewalks.
std::vector<double> GroundBoundaries(const RoadLayout& road) {
    std::vector<double> bounds;
    const double half = road.HalfCarriageway();
    for (const double y : {0.0, half, -half}) {
        bounds.push_back(y - 0.075);
        bounds.push_back(y + 0.075);
    }
    for (int lane = 1; lane < road.lanes_each_way; ++lane) {
        for (const double side : {-1.0, 1.0}) {
            bounds.push_back(side * lane * road.lane_width - 0.075);
            bounds.push_back(side * lane * road.lane_width + 0.075);
        }
    }
    bounds.insert(bounds.end(),
                  {-road.KerbRight(), road.KerbLeft(), -road.KerbRight() - road.sidewalk_width,
                   road.KerbLeft() + road.sidewalk_width});
    return bounds;
}

/// Fills columns g0..g1 of a row whose rays hit the ground: the row is cut where it crosses a
/// material boundary, and each span takes the material and distance shade of its middle.
void FillGroundSpans(const RoadLayout& road, const GroundRays& rays,
                     const std::vector<double>& bounds, const Eigen::Vector3d& d0, double a,
                     double b, int g0, int g1, std::vector<double>* cuts, uint8_t* line) {
    const Eigen::Vector3d& o = rays.o;
    const Eigen::Vector3d& du = rays.du;
    const double k = rays.k;
    cuts->clear();
    cuts->push_back(g0 - 0.5);
    for (const double yb : bounds) {
        const double den = k * du.y() - (yb - o.y()) * b;
        if (std::abs(den) < 1e-15) continue;
        const double u = ((yb - o.y()) * a - k * d0.y()) / den;
        if (u > g0 - 0.5 && u < g1 + 0.5) cuts->push_back(u);
    }
    cuts->push_back(g1 + 0.5);
    std::sort(cuts->begin(), cuts->end());
    for (size_t i = 0; i + 1 < cuts->size(); ++i) {
        // Every cut lies in [g0 - 0.5, g1 + 0.5], so these conversions are in range.
        const int c0 = std::max(g0, int(std::ceil((*cuts)[i]))),
                  c1 = std::min(g1, int(std::ceil((*cuts)[i + 1])) - 1);
        if (c0 > c1) continue;
        // The ground point at the span's middle column.
        const double u = 0.5 * (c0 + c1);
        const double dx = d0.x() + u * du.x(), dy = d0.y() + u * du.y(), dz = d0.z() + u * du.z();
        const double t = k / (a + b * u);
        const Eigen::Vector3d p(o.x() + t * dx, o.y() + t * dy, o.z() + t * dz);
        std::memset(line + c0, GroundIndex(GroundMaterial(road, p.x(), p.y()), (p - o).norm()),
                    size_t(c1 - c0 + 1));
    }
}

/// One image row: sky where the rays rise, ground spans where they descend.
void DrawGroundRow(const RoadLayout& road, const GroundRays& rays,
                   const std::vector<double>& bounds, int row, int width, std::vector<double>* cuts,
                   uint8_t* line) {
    const Eigen::Vector3d& du = rays.du;
    const Eigen::Vector3d d0 = rays.R * (rays.Kinv * Eigen::Vector3d(0.0, row, 1.0));
    const double a = rays.n.dot(d0), b = rays.n.dot(du);
    // Columns whose ray descends towards the ground plane: a + b u < 0.
    double u_lo = 0.0, u_hi = width - 1.0;
    if (std::abs(b) < 1e-15) {
        if (a >= 0.0) u_hi = -1.0;
    } else if (b > 0) {
        u_hi = std::min(u_hi, -a / b - 1e-9);
    } else {
        u_lo = std::max(u_lo, -a / b + 1e-9);
    }
    const double elevation =
        std::clamp(-(d0.z() + du.z() * 0.5 * width) / (d0 + du * 0.5 * width).norm(), -1.0, 1.0);
    const uint8_t sky = uint8_t(kSky + std::clamp(int(-elevation * 40.0), 0, kSkyLevels - 1));
    // u_lo and u_hi are unbounded (-a / b with b near 0): clamp before converting.
    const int g0 = ClampToInt(std::ceil(u_lo), 0, width),
              g1 = ClampToInt(std::floor(u_hi), -1, width - 1);
    if (g0 > g1) {
        std::memset(line, sky, size_t(width));
        return;
    }
    if (g0 > 0) std::memset(line, sky, size_t(g0));
    if (g1 < width - 1) std::memset(line + g1 + 1, sky, size_t(width - 1 - g1));
    FillGroundSpans(road, rays, bounds, d0, a, b, g0, g1, cuts, line);
}

/// Row by row: along a row the ground point's y is a Moebius function of the column, so the
/// boundaries between road, lines, sidewalk and terrain are solved for.
void DrawGroundAndSky(const Scene& scene, const CameraModel& camera, int width, int height,
                      uint8_t* image) {
    const GroundRays rays = MakeGroundRays(scene, camera);
    const std::vector<double> bounds = GroundBoundaries(scene.road);
    std::vector<double> cuts;
    for (int row = 0; row < height; ++row) {
        DrawGroundRow(scene.road, rays, bounds, row, width, &cuts,
                      image + size_t(row) * size_t(width));
    }
}

// ---------------------------------------------------------------------------------------------
// 2. Box faces.

/// The renderer's buffers as the face rasteriser writes them.
struct DepthTarget {
    int width, height;
    std::vector<uint8_t>& image;
    std::vector<float>& inverse_depth;
    std::vector<uint16_t>& id;
    int& dirty_first;  ///< rows written, for the next clear
    int& dirty_last;
};

/// A projected face of an object, kept for its visibility.
struct ObjectPolygon {
    int32_t owner;
    ScreenPolygon polygon;
};

/// A part entirely behind the near plane or clearly left or right of the image.
bool OutsideView(const Eigen::Vector3d& centre, double radius, int width, double fx) {
    if (centre.z() + radius < kNear) return true;
    return std::abs(centre.x()) - radius > (centre.z() + radius) * (0.5 * width + 2) / fx &&
           centre.z() > radius;
}

/// Rasterises a face; the nearest surface wins each pixel.
void FillFace(const ScreenPolygon& polygon, uint8_t index, uint16_t id, DepthTarget* target) {
    const float wu = float(polygon.w.x());
    ForEachSpan(polygon, target->width, target->height, [&](int row, int c0, int c1) {
        target->dirty_first = std::min(target->dirty_first, row);
        target->dirty_last = std::max(target->dirty_last, row);
        const size_t base = size_t(row) * size_t(target->width);
        float w = float(polygon.w.x() * c0 + polygon.w.y() * row + polygon.w.z());
        for (int col = c0; col <= c1; ++col, w += wu) {
            if (w > target->inverse_depth[base + col]) {
                target->inverse_depth[base + col] = w;
                target->image[base + col] = index;
                target->id[base + col] = id;
            }
        }
    });
}

/// The faces of one part that face the camera at `o` (road frame).
void DrawPartFaces(const Part& part, int32_t owner, const CameraModel& camera,
                   const Transform& T_cam_road, const Eigen::Vector3d& o, DepthTarget* target,
                   std::vector<ObjectPolygon>* object_polygons) {
    const double c = std::cos(part.yaw), s = std::sin(part.yaw);
    const Eigen::Vector3d axes[3] = {{c, s, 0.0}, {-s, c, 0.0}, {0.0, 0.0, 1.0}};
    for (int axis = 0; axis < 3; ++axis) {
        for (const double sign : {-1.0, 1.0}) {
            const Eigen::Vector3d normal = sign * axes[axis];
            const Eigen::Vector3d face = part.center + sign * part.half[axis] * axes[axis];
            if (normal.dot(o - face) <= 0.0) continue;  // back face
            const int ua = (axis + 1) % 3, va = (axis + 2) % 3;
            const Eigen::Vector3d eu = part.half[ua] * axes[ua], ev = part.half[va] * axes[va];
            const std::array<Eigen::Vector3d, 4> corners = {
                T_cam_road * (face - eu - ev), T_cam_road * (face + eu - ev),
                T_cam_road * (face + eu + ev), T_cam_road * (face - eu + ev)};
            ScreenPolygon polygon;
            if (!ProjectFace(corners, camera.K, &polygon)) continue;
            const uint16_t id = owner >= 0 ? uint16_t(owner + 1) : uint16_t(0);
            FillFace(polygon, FaceIndex(part.colour, normal), id, target);
            if (owner >= 0 && object_polygons != nullptr) {
                object_polygons->push_back({owner, polygon});
            }
        }
    }
}

/// Every part of the snapshot; the faces of objects go to `object_polygons` unless it is null.
void DrawBoxFaces(const Snapshot& snapshot, const CameraModel& camera, DepthTarget* target,
                  std::vector<ObjectPolygon>* object_polygons) {
    const Eigen::Vector3d o = camera.T_road_cam.translation();
    const Transform T_cam_road = camera.T_road_cam.inverse(Eigen::Isometry);
    const double fx = camera.K(0, 0);
    for (size_t i = 0; i < snapshot.parts.size(); ++i) {
        const Part& part = snapshot.parts[i];
        const Eigen::Vector3d centre = T_cam_road * part.center;
        if (OutsideView(centre, part.half.norm(), target->width, fx)) continue;
        DrawPartFaces(part, snapshot.owner[i], camera, T_cam_road, o, target, object_polygons);
    }
}

// ---------------------------------------------------------------------------------------------
// 3. Visibility.

/// Pixels of the bounding rectangle of polygons [begin, end), clamped to the image.
struct PixelRect {
    int c0, c1, r0, r1;
};

PixelRect Bounds(const ObjectPolygon* begin, const ObjectPolygon* end, int width, int height) {
    double x0 = 1e30, y0 = 1e30, x1 = -1e30, y1 = -1e30;
    for (const ObjectPolygon* it = begin; it != end; ++it) {
        const ScreenPolygon& p = it->polygon;
        for (int i = 0; i < p.n; ++i) {
            x0 = std::min(x0, p.v[i].x()), x1 = std::max(x1, p.v[i].x());
            y0 = std::min(y0, p.v[i].y()), y1 = std::max(y1, p.v[i].y());
        }
    }
    return {ClampToInt(std::floor(x0), 0, width), ClampToInt(std::ceil(x1), -1, width - 1),
            ClampToInt(std::floor(y0), 0, height), ClampToInt(std::ceil(y1), -1, height - 1)};
}

/// One object's faces [begin, end): the union of their pixels against the pixels it won.
void CountObjectPixels(const ObjectPolygon* begin, const ObjectPolygon* end,
                       const std::vector<uint16_t>& ids, int width, int height,
                       std::vector<uint8_t>* mask, ObjectPixels* counts) {
    const PixelRect rect = Bounds(begin, end, width, height);
    if (rect.c0 > rect.c1 || rect.r0 > rect.r1) return;
    const int bw = rect.c1 - rect.c0 + 1;
    mask->assign(size_t(bw) * size_t(rect.r1 - rect.r0 + 1), 0);
    for (const ObjectPolygon* it = begin; it != end; ++it) {
        ForEachSpan(it->polygon, width, height, [&](int row, int a, int b) {
            std::memset(mask->data() + size_t(row - rect.r0) * bw + (a - rect.c0), 1,
                        size_t(b - a + 1));
        });
    }
    const uint16_t id = uint16_t(begin->owner + 1);
    for (int row = rect.r0; row <= rect.r1; ++row) {
        const uint8_t* m = mask->data() + size_t(row - rect.r0) * bw;
        const uint16_t* row_ids = ids.data() + size_t(row) * size_t(width) + rect.c0;
        for (int col = 0; col < bw; ++col) {
            counts->total += m[col];
            counts->visible += m[col] & (row_ids[col] == id);
        }
    }
}

/// Per object (its faces are consecutive), adds its pixel counts to `pixels`.
void MeasureVisibility(const std::vector<ObjectPolygon>& object_polygons,
                       const std::vector<uint16_t>& ids, int width, int height,
                       std::vector<uint8_t>* mask, std::vector<ObjectPixels>* pixels) {
    for (size_t begin = 0; begin < object_polygons.size();) {
        const int32_t owner = object_polygons[begin].owner;
        size_t end = begin;
        while (end < object_polygons.size() && object_polygons[end].owner == owner) ++end;
        if (size_t(owner) < pixels->size()) {
            CountObjectPixels(object_polygons.data() + begin, object_polygons.data() + end, ids,
                              width, height, mask, &(*pixels)[size_t(owner)]);
        }
        begin = end;
    }
}

}  // namespace

Renderer::Renderer(int width, int height)
    : width_(width),
      height_(height),
      image_(size_t(width) * size_t(height)),
      inverse_depth_(image_.size()),
      id_(image_.size()) {
    if (width <= 0 || height <= 0) throw std::invalid_argument("Renderer: image size must be > 0");
}

void Renderer::Render(const Scene& scene, const Snapshot& snapshot, const CameraModel& camera,
                      std::vector<ObjectPixels>* pixels) {
    if (camera.width != width_ || camera.height != height_) {
        throw std::invalid_argument("Renderer: camera size differs from the renderer's");
    }
    // Only the rows the last image's faces wrote to need clearing.
    if (dirty_first_ <= dirty_last_) {
        const size_t begin = size_t(dirty_first_) * size_t(width_);
        const size_t end = size_t(dirty_last_ + 1) * size_t(width_);
        std::fill(inverse_depth_.begin() + begin, inverse_depth_.begin() + end, 0.0f);
        std::fill(id_.begin() + begin, id_.begin() + end, uint16_t(0));
    }
    dirty_first_ = height_;
    dirty_last_ = -1;

    DrawGroundAndSky(scene, camera, width_, height_, image_.data());
    DepthTarget target{width_, height_, image_, inverse_depth_, id_, dirty_first_, dirty_last_};
    std::vector<ObjectPolygon> object_polygons;
    DrawBoxFaces(snapshot, camera, &target, pixels != nullptr ? &object_polygons : nullptr);
    if (pixels != nullptr) {
        MeasureVisibility(object_polygons, id_, width_, height_, &mask_, pixels);
    }
}

namespace {

/// An LSB-first bit stream, as deflate writes it.
class BitWriter {
  public:
    explicit BitWriter(std::string* out) : out_(out) {}
    void Put(uint32_t bits, int count) {
        buffer_ |= uint64_t(bits) << filled_;
        filled_ += count;
        while (filled_ >= 8) {
            out_->push_back(char(buffer_ & 0xFF));
            buffer_ >>= 8;
            filled_ -= 8;
        }
    }
    /// A Huffman code, which deflate stores most significant bit first.
    void PutCode(uint32_t code, int length) {
        uint32_t reversed = 0;
        for (int i = 0; i < length; ++i) reversed |= ((code >> i) & 1u) << (length - 1 - i);
        Put(reversed, length);
    }
    void Flush() {
        if (filled_ > 0) out_->push_back(char(buffer_ & 0xFF));
        buffer_ = 0;
        filled_ = 0;
    }

  private:
    std::string* out_;
    uint64_t buffer_ = 0;
    int filled_ = 0;
};

/// Deflate's fixed Huffman code for a literal/length symbol (RFC 1951, 3.2.6).
void PutLiteralLength(BitWriter* bits, int symbol) {
    if (symbol < 144) {
        bits->PutCode(uint32_t(0x30 + symbol), 8);
    } else if (symbol < 256) {
        bits->PutCode(uint32_t(0x190 + symbol - 144), 9);
    } else if (symbol < 280) {
        bits->PutCode(uint32_t(symbol - 256), 7);
    } else {
        bits->PutCode(uint32_t(0xC0 + symbol - 280), 8);
    }
}

/// A match of `length` (3..258) at distance 1: a run of the previous byte.
void PutRun(BitWriter* bits, int length) {
    static constexpr int kBase[29] = {3,  4,  5,  6,   7,   8,   9,   10,  11, 13,
                                      15, 17, 19, 23,  27,  31,  35,  43,  51, 59,
                                      67, 83, 99, 115, 131, 163, 195, 227, 258};
    static constexpr int kExtra[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                       2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
    int code = 28;
    while (kBase[code] > length) --code;
    PutLiteralLength(bits, 257 + code);
    if (kExtra[code] > 0) bits->Put(uint32_t(length - kBase[code]), kExtra[code]);
    bits->PutCode(0, 5);  // distance code 0: distance 1
}

}  // namespace

std::string EncodePalettePng(const std::vector<uint8_t>& indices, int width, int height,
                             const std::array<Rgb, 256>& palette) {
    if (width <= 0 || height <= 0 || indices.size() != size_t(width) * size_t(height)) {
        throw std::invalid_argument("EncodePalettePng: the pixels do not match the size");
    }
    std::string png("\x89PNG\r\n\x1a\n", 8);
    auto put32 = [](std::string* out, uint32_t v) {
        const char bytes[4] = {char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
        out->append(bytes, 4);
    };
    auto chunk = [&](const char* type, const std::string& data) {
        put32(&png, uint32_t(data.size()));
        const size_t start = png.size();
        png.append(type, 4);
        png += data;
        put32(&png, uint32_t(libdeflate_crc32(0, png.data() + start, png.size() - start)));
    };
    std::string header;
    put32(&header, uint32_t(width));
    put32(&header, uint32_t(height));
    header += std::string("\x08\x03\x00\x00\x00", 5);  // 8 bit palette, deflate, no interlace
    chunk("IHDR", header);
    std::string plte;
    for (const Rgb& c : palette) plte += {char(c.r), char(c.g), char(c.b)};
    chunk("PLTE", plte);

    // Rows with PNG filter 2 ("up": the difference to the row above), so that the flat images
    // become long runs of zeros, coded as one fixed-Huffman deflate block of literals and
    // distance-1 matches. Much faster than a general deflate and nearly as small here.
    std::string raw(size_t(height) * (size_t(width) + 1), '\0');
    for (int row = 0; row < height; ++row) {
        uint8_t* dst = reinterpret_cast<uint8_t*>(raw.data()) + size_t(row) * (size_t(width) + 1);
        const uint8_t* cur = indices.data() + size_t(row) * size_t(width);
        dst[0] = 2;
        if (row == 0) {
            std::memcpy(dst + 1, cur, size_t(width));
        } else {
            const uint8_t* up = cur - width;
            for (int i = 0; i < width; ++i) dst[1 + i] = uint8_t(cur[i] - up[i]);
        }
    }
    std::string zlib("\x78\x01", 2);  // deflate, 32 KiB window, fastest
    BitWriter bits(&zlib);
    bits.Put(1, 1);  // final block
    bits.Put(1, 2);  // fixed Huffman codes
    const auto* data = reinterpret_cast<const uint8_t*>(raw.data());
    for (size_t i = 0; i < raw.size();) {
        PutLiteralLength(&bits, data[i]);
        size_t run = 1;
        while (i + run < raw.size() && data[i + run] == data[i]) ++run;
        for (size_t left = run - 1; left > 0;) {
            if (left < 3) {
                PutLiteralLength(&bits, data[i]);
                --left;
                continue;
            }
            // Keep the remainder >= 3 or 0 so every piece is a valid match.
            size_t piece = std::min<size_t>(left, 258);
            if (left - piece > 0 && left - piece < 3) piece = left - 3;
            PutRun(&bits, int(piece));
            left -= piece;
        }
        i += run;
    }
    PutLiteralLength(&bits, 256);  // end of block
    bits.Flush();
    put32(&zlib, libdeflate_adler32(1, raw.data(), raw.size()));
    chunk("IDAT", zlib);
    chunk("IEND", std::string());
    return png;
}

}  // namespace frustum3d::synth
