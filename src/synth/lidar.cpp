// Ray casting of the simulated LiDAR.

#include "frustum3d/synth/lidar.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "frustum3d/core/base/random.hpp"

namespace frustum3d::synth {
namespace {

constexpr double kPi = std::numbers::pi;

int SectorOf(double azimuth, int sectors) {
    const int s = int((azimuth + kPi) * (sectors / (2 * kPi)));
    return std::clamp(s, 0, sectors - 1);
}

}  // namespace

RayCaster::RayCaster(const Scene& scene, const Snapshot& snapshot, const Eigen::Vector3d& origin,
                     double max_range, int sectors)
    : scene_(scene), origin_(origin), max_range_(max_range), sectors_(sectors) {
    // Each box's azimuth interval seen from the origin, as a range of sectors.
    std::vector<std::pair<int, int>> spans;
    for (size_t i = 0; i < snapshot.parts.size(); ++i) {
        const Part& p = snapshot.parts[i];
        const Eigen::Vector2d rel = (p.center - origin).head<2>();
        const double radius = std::hypot(p.half.x(), p.half.y());
        const double nearest = std::max(0.0, rel.norm() - radius);
        if (nearest > max_range) continue;
        const Box box{p.center,          p.half,    std::cos(p.yaw), std::sin(p.yaw), nearest,
                      snapshot.owner[i], p.material};
        // Origin in the box's footprint (or nearly): every direction.
        const double lx = box.c * -rel.x() + box.s * -rel.y(),
                     ly = -box.s * -rel.x() + box.c * -rel.y();
        int first = 0, last = sectors - 1;
        if (std::abs(lx) > p.half.x() + 0.05 || std::abs(ly) > p.half.y() + 0.05) {
            const double centre = std::atan2(rel.y(), rel.x());
            double lo = 0.0, hi = 0.0;
            for (const double ex : {-p.half.x(), p.half.x()}) {
                for (const double ey : {-p.half.y(), p.half.y()}) {
                    const Eigen::Vector2d corner(rel.x() + box.c * ex - box.s * ey,
                                                 rel.y() + box.s * ex + box.c * ey);
                    double a = std::atan2(corner.y(), corner.x()) - centre;
                    a = std::remainder(a, 2 * kPi);
                    lo = std::min(lo, a);
                    hi = std::max(hi, a);
                }
            }
            const double pad = 2 * kPi / sectors;
            first = SectorOf(std::remainder(centre + lo - pad, 2 * kPi), sectors);
            last = SectorOf(std::remainder(centre + hi + pad, 2 * kPi), sectors);
        }
        spans.emplace_back(first, last);
        boxes_.push_back(box);
    }
    // Bucket in CSR form; a span may wrap around -pi.
    auto for_each_sector = [&](const std::pair<int, int>& span, auto&& fn) {
        if (span.first <= span.second) {
            for (int s = span.first; s <= span.second; ++s) fn(s);
        } else {
            for (int s = span.first; s < sectors; ++s) fn(s);
            for (int s = 0; s <= span.second; ++s) fn(s);
        }
    };
    sector_begin_.assign(size_t(sectors) + 1, 0);
    for (const auto& span : spans) for_each_sector(span, [&](int s) { ++sector_begin_[s + 1]; });
    for (int s = 0; s < sectors; ++s) sector_begin_[s + 1] += sector_begin_[s];
    sector_boxes_.resize(sector_begin_.back());
    std::vector<uint32_t> fill(sector_begin_.begin(), sector_begin_.end() - 1);
    for (size_t i = 0; i < spans.size(); ++i) {
        for_each_sector(spans[i], [&](int s) { sector_boxes_[fill[s]++] = uint32_t(i); });
    }
    // Nearest first, so that a ray stops once the remaining boxes are beyond its hit.
    for (int s = 0; s < sectors; ++s) {
        std::sort(sector_boxes_.begin() + sector_begin_[s],
                  sector_boxes_.begin() + sector_begin_[s + 1], [&](uint32_t a, uint32_t b) {
                      return boxes_[a].nearest < boxes_[b].nearest ||
                             (boxes_[a].nearest == boxes_[b].nearest && a < b);
                  });
    }
}

bool RayCaster::GroundHit(const Eigen::Vector3d& d, RayHit* hit) const {
    const Terrain& terrain = scene_.terrain;
    const RoadLayout& road = scene_.road;
    const Eigen::Vector3d& o = origin_;
    // The kerb lines split the ray into the road part and the raised part beyond.
    double t_kerb = std::numeric_limits<double>::infinity();
    if (d.y() > 1e-12) t_kerb = (road.KerbLeft() - o.y()) / d.y();
    if (d.y() < -1e-12) t_kerb = (-road.KerbRight() - o.y()) / d.y();
    const bool starts_raised = o.y() < -road.KerbRight() || o.y() > road.KerbLeft();
    Eigen::Vector2d g = Eigen::Vector2d::Zero();
    auto solve = [&](double offset, double t_lo, double t_hi, double* t_out) {
        Eigen::Vector2d* gradient = &g;
        // The plane first, then one Newton step on the waves: they are a few cm high and tens
        // of metres long, so the step leaves an error far below the range noise.
        const double denom = d.z() - terrain.gx * d.x() - terrain.gy * d.y();
        if (denom > -1e-9) return false;
        double t = -(o.z() - offset - terrain.gx * o.x() - terrain.gy * o.y()) / denom;
        if (t > t_hi + 1.0) return false;
        const Eigen::Vector3d p = o + t * d;
        const double f = p.z() - offset - terrain.Height(p.x(), p.y());
        *gradient = terrain.Gradient(p.x(), p.y());
        const double df = d.z() - gradient->x() * d.x() - gradient->y() * d.y();
        if (df < -1e-9) t -= f / df;
        if (!(t >= t_lo && t < t_hi)) return false;
        *t_out = t;
        return true;
    };
    double t = 0.0;
    if (starts_raised) {
        if (!solve(road.kerb_height, 0.0, max_range_, &t)) return false;
    } else if (!solve(0.0, 0.0, std::min(t_kerb, max_range_), &t)) {
        if (t_kerb >= max_range_) return false;
        // Past the kerb line: the kerb face, or the raised ground beyond it.
        const Eigen::Vector3d p = o + t_kerb * d;
        const double ground = terrain.Height(p.x(), p.y());
        if (p.z() < ground + road.kerb_height) {
            hit->hit = true;
            hit->t = t_kerb;
            hit->owner = kOwnerGround;
            hit->material = Material::kConcrete;
            hit->normal = Eigen::Vector3d(0.0, d.y() > 0 ? -1.0 : 1.0, 0.0);
            return true;
        }
        if (!solve(road.kerb_height, t_kerb, max_range_, &t)) return false;
    }
    const Eigen::Vector3d p = o + t * d;
    hit->hit = true;
    hit->t = t;
    hit->owner = kOwnerGround;
    hit->material = GroundMaterial(road, p.x(), p.y());
    hit->normal = Eigen::Vector3d(-g.x(), -g.y(), 1.0).normalized();
    return true;
}

RayHit RayCaster::Cast(const Eigen::Vector3d& d) const {
    RayHit best;
    GroundHit(d, &best);
    double t_best = best.hit ? best.t : max_range_;
    const int sector = SectorOf(std::atan2(d.y(), d.x()), sectors_);
    for (uint32_t k = sector_begin_[sector]; k < sector_begin_[sector + 1]; ++k) {
        const Box& b = boxes_[sector_boxes_[k]];
        if (b.nearest >= t_best) break;
        // The ray in the box frame, then the slab test.
        const Eigen::Vector3d rel = origin_ - b.center;
        const double o[3] = {b.c * rel.x() + b.s * rel.y(), -b.s * rel.x() + b.c * rel.y(),
                             rel.z()};
        const double v[3] = {b.c * d.x() + b.s * d.y(), -b.s * d.x() + b.c * d.y(), d.z()};
        double t_near = -std::numeric_limits<double>::infinity();
        double t_far = std::numeric_limits<double>::infinity();
        int axis = -1;
        bool miss = false;
        for (int a = 0; a < 3 && !miss; ++a) {
            const double half = b.half[a];
            if (std::abs(v[a]) < 1e-12) {
                miss = std::abs(o[a]) > half;
                continue;
            }
            const double inv = 1.0 / v[a];
            double t0 = (-half - o[a]) * inv, t1 = (half - o[a]) * inv;
            if (t0 > t1) std::swap(t0, t1);
            if (t0 > t_near) {
                t_near = t0;
                axis = a;
            }
            t_far = std::min(t_far, t1);
            miss = t_near > t_far;
        }
        if (miss || axis < 0 || t_near <= 0.0 || t_near >= t_best) continue;
        t_best = t_near;
        best.hit = true;
        best.t = t_near;
        best.owner = b.owner;
        best.material = b.material;
        Eigen::Vector3d n = Eigen::Vector3d::Zero();
        n[axis] = v[axis] > 0 ? -1.0 : 1.0;
        best.normal = {b.c * n.x() - b.s * n.y(), b.s * n.x() + b.c * n.y(), n.z()};
    }
    return best;
}

LidarSweep CastLidar(const Scene& scene, const Snapshot& snapshot, const Transform& T_road_lidar,
                     const LidarConfig& config, uint64_t seed) {
    SeededRng rng(seed);
    const Eigen::Vector3d origin = T_road_lidar.translation();
    const Eigen::Matrix3d R = T_road_lidar.linear();
    const RayCaster caster(scene, snapshot, origin, config.max_range);
    const double phase = rng.Uniform(0.0, 2 * kPi / config.azimuth_steps);
    std::vector<double> elevation(size_t(config.beams)), cos_el(elevation.size());
    for (int b = 0; b < config.beams; ++b) {
        elevation[b] =
            (config.min_elevation_deg + (config.max_elevation_deg - config.min_elevation_deg) * b /
                                            std::max(1, config.beams - 1)) *
            kPi / 180.0;
        cos_el[b] = std::cos(elevation[b]);
    }
    std::vector<Eigen::Vector3f> points;
    LidarSweep sweep;
    points.reserve(size_t(config.beams) * size_t(config.azimuth_steps));
    for (int j = 0; j < config.azimuth_steps; ++j) {
        const double azimuth = phase + 2 * kPi * j / config.azimuth_steps;
        const double ca = std::cos(azimuth), sa = std::sin(azimuth);
        for (int b = 0; b < config.beams; ++b) {
            const Eigen::Vector3d local(cos_el[b] * ca, cos_el[b] * sa, std::sin(elevation[b]));
            const Eigen::Vector3d dir = R * local;
            const RayHit hit = caster.Cast(dir);
            if (!hit.hit || hit.t < config.min_range) continue;
            const double r = hit.t / config.max_range;
            double drop = config.dropout + config.far_dropout * r * r;
            if (hit.material == Material::kGlass) drop += config.glass_dropout;
            if (rng.Bernoulli(drop)) continue;
            const double range = hit.t + config.range_noise * rng.Normal();
            const double incidence = std::abs(hit.normal.dot(dir));
            const double value =
                255.0 * Reflectivity(hit.material) * (0.35 + 0.65 * incidence) * (1.0 - 0.35 * r) +
                rng.Normal(0.0, 1.5);
            points.push_back((range * local).cast<float>());
            sweep.intensity.push_back(float(std::clamp(std::round(value), 0.0, 255.0)));
            sweep.ring.push_back(uint8_t(b));
            sweep.owner.push_back(hit.owner);
        }
    }
    sweep.points.resize(3, Eigen::Index(points.size()));
    for (size_t i = 0; i < points.size(); ++i) sweep.points.col(Eigen::Index(i)) = points[i];
    return sweep;
}

}  // namespace frustum3d::synth
