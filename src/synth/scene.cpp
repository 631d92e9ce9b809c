// Scene generation: a straight road with lanes, parking strips, kerbs and sidewalks, populated
// without overlaps (checked over the whole scene duration for moving things).

#include "frustum3d/synth/scene.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "frustum3d/core/base/random.hpp"
#include "frustum3d/core/geometry/transform.hpp"
#include "frustum3d/synth/palette.hpp"
#include "objects.hpp"

namespace frustum3d::synth {
namespace {

constexpr double kPi = std::numbers::pi;

/// A footprint for the overlap test: the BEV box at t = 0, its velocity and a clearance.
struct Footprint {
    Box3D box;
    Eigen::Vector2d velocity = Eigen::Vector2d::Zero();
    double clearance = 0.3;
    Eigen::Vector4d bounds;  ///< x0, y0, x1, y1 swept over the duration
};

Footprint MakeFootprint(double x, double y, double w, double l, double yaw,
                        const Eigen::Vector2d& velocity, double clearance, double duration) {
    Footprint f;
    f.box.center = {x, y, 0.0};
    f.box.w = w + 2 * clearance;
    f.box.l = l + 2 * clearance;
    f.box.h = 1.0;
    f.box.yaw = yaw;
    f.velocity = velocity;
    f.clearance = clearance;
    const double r = 0.5 * std::hypot(f.box.w, f.box.l);
    const Eigen::Vector2d end = Eigen::Vector2d(x, y) + duration * velocity;
    f.bounds = {std::min(x, end.x()) - r, std::min(y, end.y()) - r, std::max(x, end.x()) + r,
                std::max(y, end.y()) + r};
    return f;
}

bool Overlap(const Footprint& a, const Footprint& b, double duration) {
    if (a.bounds[2] < b.bounds[0] || b.bounds[2] < a.bounds[0] || a.bounds[3] < b.bounds[1] ||
        b.bounds[3] < a.bounds[1]) {
        return false;
    }
    const bool still = a.velocity.isZero() && b.velocity.isZero();
    const int steps = still ? 1 : int(std::ceil(duration / 0.1)) + 1;
    const double ra = 0.5 * std::hypot(a.box.w, a.box.l), rb = 0.5 * std::hypot(b.box.w, b.box.l);
    for (int i = 0; i < steps; ++i) {
        const double t = still ? 0.0 : std::min(duration, 0.1 * i);
        Box3D pa = a.box, pb = b.box;
        pa.center.head<2>() += t * a.velocity;
        pb.center.head<2>() += t * b.velocity;
        if ((pa.center - pb.center).head<2>().norm() > ra + rb) continue;
        if (BevIntersectionArea(pa, pb) > 0.0) return true;
    }
    return false;
}

class Placer {
  public:
    explicit Placer(double duration) : duration_(duration) {}
    /// Adds the footprint unless it overlaps one already placed.
    bool TryPlace(const Footprint& f) {
        for (const Footprint& other : placed_) {
            if (Overlap(f, other, duration_)) return false;
        }
        placed_.push_back(f);
        return true;
    }

  private:
    double duration_;
    std::vector<Footprint> placed_;
};

}  // namespace

double Terrain::Height(double x, double y) const {
    double z = gx * x + gy * y;
    for (const Wave& w : waves) z += w.amplitude * std::sin(w.kx * x + w.ky * y + w.phase);
    return z;
}

Eigen::Vector2d Terrain::Gradient(double x, double y) const {
    Eigen::Vector2d g(gx, gy);
    for (const Wave& w : waves) {
        const double c = w.amplitude * std::cos(w.kx * x + w.ky * y + w.phase);
        g += c * Eigen::Vector2d(w.kx, w.ky);
    }
    return g;
}

double GroundHeight(const Scene& scene, double x, double y) {
    const bool raised = y < -scene.road.KerbRight() || y > scene.road.KerbLeft();
    return scene.terrain.Height(x, y) + (raised ? scene.road.kerb_height : 0.0);
}

Material GroundMaterial(const RoadLayout& road, double x, double y) {
    constexpr double kLine = 0.075;  // half width of a painted line [m]
    const double half = road.HalfCarriageway();
    if (y < -road.KerbRight() || y > road.KerbLeft()) {
        const double back = (y < 0 ? road.KerbRight() : road.KerbLeft()) + road.sidewalk_width;
        return std::abs(y) < back ? Material::kConcrete : Material::kTerrain;
    }
    // The centre line and the edge lines are solid, the lane dividers dashed (3 m in 12 m).
    if (std::abs(y) < kLine) return Material::kLaneMarking;
    if (std::abs(std::abs(y) - half) < kLine) return Material::kLaneMarking;
    for (int lane = 1; lane < road.lanes_each_way; ++lane) {
        if (std::abs(std::abs(y) - lane * road.lane_width) < kLine &&
            x - 12.0 * std::floor(x / 12.0) < 3.0) {
            return Material::kLaneMarking;
        }
    }
    return Material::kAsphalt;
}

Transform Scene::EgoPose(double t) const {
    const double x = ego_speed * t, y = ego_y;
    const Eigen::Vector2d g = terrain.Gradient(x, y);
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(-std::atan(g.x()), Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(std::atan(g.y()), Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    Transform T = Transform::Identity();
    T.linear() = R;
    T.translation() = Eigen::Vector3d(x, y, terrain.Height(x, y));
    return T;
}

Box3D Scene::ObjectBox(size_t i, double t) const {
    const SceneObject& o = objects.at(i);
    const Eigen::Vector2d xy = o.start + t * o.velocity;
    Box3D box;
    box.w = o.w, box.l = o.l, box.h = o.h, box.yaw = WrapAngle(o.yaw);
    box.center = {xy.x(), xy.y(), GroundHeight(*this, xy.x(), xy.y()) + o.base_height + 0.5 * o.h};
    return box;
}

Snapshot SceneAt(const Scene& scene, double t) {
    Snapshot snapshot;
    snapshot.parts = scene.statics;
    snapshot.owner.assign(scene.statics.size(), -1);
    for (size_t i = 0; i < scene.objects.size(); ++i) {
        const Box3D box = scene.ObjectBox(i, t);
        const double c = std::cos(box.yaw), s = std::sin(box.yaw);
        for (const Part& local : scene.objects[i].parts) {
            Part part = local;
            part.center = box.center + Eigen::Vector3d(c * local.center.x() - s * local.center.y(),
                                                       s * local.center.x() + c * local.center.y(),
                                                       local.center.z());
            part.yaw = box.yaw + local.yaw;
            snapshot.parts.push_back(part);
            snapshot.owner.push_back(int32_t(i));
        }
    }
    return snapshot;
}

namespace {

/// Builds one scene from its random stream. The draws happen in a fixed order (terrain, road, ego,
/// traffic, parked vehicles, clutter, pedestrians): the same seed gives the same scene.
class SceneBuilder {
  public:
    SceneBuilder(uint64_t seed, const SceneConfig& config)
        : rng_(seed),
          extras_(SeededRng::Derive(seed, 0xC7C1E5)),
          T_(config.duration),
          placer_(config.duration) {
        scene_.config = config;
    }

    Scene Build() {
        DrawTerrain();
        DrawRoad();
        DrawEgo();
        AddMovingTraffic();
        AddRoadworks();  // before the parked vehicles: a closed strip has none
        AddParkedVehicles();
        for (int side : {-1, 1}) AddCyclists(side);  // before the clutter that would block them
        for (int side : {-1, 1}) {
            AddKerbsideFurniture(side);
            AddTrees(side);
            AddBuildingsAndWalls(side);
        }
        for (int side : {-1, 1}) AddPedestrians(side);
        for (int side : {-1, 1}) AddParkedBicycles(side);
        Describe();
        return std::move(scene_);
    }

  private:
    void DrawTerrain() {
        Terrain& terrain = scene_.terrain;
        terrain.gx = rng_.Uniform(-0.025, 0.025);
        terrain.gy = rng_.Uniform(-0.012, 0.012);
        for (int i = 0; i < 2; ++i) {
            const double wavelength = rng_.Uniform(12.0, 35.0), direction = rng_.Uniform(-kPi, kPi);
            const double k = 2 * kPi / wavelength;
            terrain.waves.push_back({k * std::cos(direction), k * std::sin(direction),
                                     rng_.Uniform(-kPi, kPi), rng_.Uniform(0.015, 0.04)});
        }
    }

    void DrawRoad() {
        RoadLayout& road = scene_.road;
        road.lanes_each_way = rng_.Bernoulli(0.5) ? 1 : 2;
        road.lane_width = rng_.Uniform(3.2, 3.7);
        const bool angled_right = rng_.Bernoulli(0.3), angled_left = rng_.Bernoulli(0.3);
        road.parking_right = rng_.Bernoulli(0.85) ? (angled_right ? 5.2 : 2.4) : 0.0;
        road.parking_left = rng_.Bernoulli(0.85) ? (angled_left ? 5.2 : 2.4) : 0.0;
        road.sidewalk_width = rng_.Uniform(2.5, 5.0);
        road.kerb_height = rng_.Uniform(0.1, 0.16);
    }

    /// The ego's speed and lane, the populated stretch of road, and the ego's own footprint.
    void DrawEgo() {
        const SceneConfig& config = scene_.config;
        scene_.ego_speed = rng_.Bernoulli(0.15) ? 0.0 : rng_.Uniform(3.0, config.max_ego_speed);
        ego_lane_ = rng_.UniformInt(0, scene_.road.lanes_each_way - 1);
        scene_.ego_y = -(ego_lane_ + 0.5) * scene_.road.lane_width;
        x_min_ = -config.margin;
        x_max_ = scene_.ego_speed * T_ + config.margin;
        // Its box centre is ~1.3 m ahead of the rear axle.
        placer_.TryPlace(
            MakeFootprint(1.3, scene_.ego_y, 1.9, 4.8, 0.0, {scene_.ego_speed, 0.0}, 0.5, T_));
    }

    /// Adds the object at (x, y) unless its footprint overlaps one already placed.
    bool AddObject(SceneObject object, double x, double y, double yaw,
                   const Eigen::Vector2d& velocity, double base, double clearance) {
        const Footprint f = MakeFootprint(x, y, object.w, object.l, yaw, velocity, clearance, T_);
        if (!placer_.TryPlace(f)) return false;
        object.start = {x, y};
        object.yaw = WrapAngle(yaw);
        object.velocity = velocity;
        object.base_height = base;
        scene_.objects.push_back(std::move(object));
        return true;
    }

    SceneObject MakeVehicle(double car_share, double truck_share) {
        const double u = rng_.Uniform(0.0, 1.0);
        if (u < car_share) return MakeCar(&rng_);
        if (u < car_share + truck_share) return MakeTruck(&rng_);
        return MakeBus(&rng_);
    }

    /// Every vehicle in a lane keeps the lane's speed, so a lane never collides.
    void AddMovingTraffic() {
        const RoadLayout& road = scene_.road;
        for (int direction : {1, -1}) {
            for (int lane = 0; lane < road.lanes_each_way; ++lane) {
                const double y = -direction * (lane + 0.5) * road.lane_width;
                const bool ego_lane_here = direction == 1 && lane == ego_lane_;
                double speed = ego_lane_here ? scene_.ego_speed : rng_.Uniform(2.0, 13.0);
                if (!ego_lane_here && rng_.Bernoulli(0.1)) speed = 0.0;  // a queue
                AddLaneTraffic(direction, y, speed);
            }
        }
    }

    void AddLaneTraffic(int direction, double y, double speed) {
        const SceneConfig& config = scene_.config;
        const double yaw = direction == 1 ? 0.0 : kPi;
        const char* attribute = speed > 0.3 ? "vehicle.moving" : "vehicle.stopped";
        for (double x = x_min_ + rng_.Uniform(0.0, 20.0); x < x_max_;) {
            SceneObject vehicle = MakeVehicle(0.86, 0.08);
            vehicle.attribute = attribute;
            const double cx = x + 0.5 * vehicle.l;
            const double lateral = rng_.Uniform(-0.25, 0.25);
            AddObject(std::move(vehicle), cx, y + lateral, yaw + rng_.Uniform(-0.02, 0.02),
                      {direction * speed, 0.0}, 0.0, 0.4);
            x = cx + 6.0 +
                rng_.Uniform(config.traffic_gap_min, config.traffic_gap_max) *
                    (speed > 0.3 ? 1.0 : 0.25);
        }
    }

    /// Parallel along the kerb, or angled bays.
    void AddParkedVehicles() {
        const RoadLayout& road = scene_.road;
        for (int side : {-1, 1}) {
            const double width = side < 0 ? road.parking_right : road.parking_left;
            if (width <= 0.0) continue;
            const bool angled = width > 3.0;
            const double strip_mid = side * (road.HalfCarriageway() + 0.5 * width);
            // A bay's angle from the road: diagonal bays open towards their side's traffic and
            // are entered nose first (one in ten backs in); near-perpendicular ones (from
            // 1.3 rad, 75 deg) are entered either way, nose first twice as often.
            const double bay_angle = angled ? rng_.Uniform(0.9, 1.6) : 0.0;
            const double bay_yaw = side < 0 ? -bay_angle : kPi - bay_angle;
            const double reverse_probability = bay_angle < 1.3 ? 0.1 : 0.33;
            for (double x = x_min_; x < x_max_;) {
                SceneObject vehicle = MakeVehicle(0.93, 0.07);
                const double slot = angled ? 2.7 : vehicle.l + rng_.Uniform(1.0, 3.5);
                if (rng_.Bernoulli(scene_.config.parked_occupancy) &&
                    (!angled || vehicle.l < 5.5)) {
                    vehicle.attribute = "vehicle.parked";
                    // Along the kerb a car faces the traffic of its side of the road (right-hand
                    // traffic: +x on the right, y < 0), as most countries' rules have it, with a
                    // few the other way.
                    const double kerb_yaw = side < 0 ? 0.0 : kPi;
                    const double flip =
                        rng_.Bernoulli(angled ? reverse_probability : 0.1) ? kPi : 0.0;
                    const double yaw =
                        (angled ? bay_yaw : kerb_yaw) + flip + rng_.Uniform(-0.08, 0.08);
                    const double y =
                        angled ? side * (road.HalfCarriageway() + width - 0.5 * vehicle.l - 0.2) +
                                     rng_.Uniform(-0.15, 0.15)
                               : strip_mid + side * rng_.Uniform(-0.1, 0.3);
                    AddObject(std::move(vehicle), x + 0.5 * slot, y, yaw, Eigen::Vector2d::Zero(),
                              0.0, 0.15);
                }
                x += slot;
            }
        }
    }

    /// Adds clutter (parts relative to (x, y, ground + base) and yaw) unless it overlaps.
    void AddStatic(double x, double y, double w, double l, double yaw, double base,
                   const std::vector<Part>& parts) {
        if (!placer_.TryPlace(MakeFootprint(x, y, w, l, yaw, Eigen::Vector2d::Zero(), 0.2, T_))) {
            return;
        }
        const double c = std::cos(yaw), s = std::sin(yaw);
        const double ground = GroundHeight(scene_, x, y) + base;
        for (Part part : parts) {
            part.center = Eigen::Vector3d(x + c * part.center.x() - s * part.center.y(),
                                          y + s * part.center.x() + c * part.center.y(),
                                          ground + part.center.z());
            part.yaw = yaw + part.yaw;
            scene_.statics.push_back(part);
        }
    }

    double Kerb(int side) const {
        return side < 0 ? scene_.road.KerbRight() : scene_.road.KerbLeft();
    }

    /// Street lights and signs at the kerb.
    void AddKerbsideFurniture(int side) {
        const double kerb = Kerb(side);
        for (double x = x_min_ + rng_.Uniform(0.0, 20.0); x < x_max_;
             x += rng_.Uniform(15.0, 35.0)) {
            const double height = rng_.Uniform(4.5, 9.0);
            const double y = side * (kerb + rng_.Uniform(0.4, 0.7));
            std::vector<Part> parts = {
                LocalBox(-0.09, 0.09, -0.09, 0.09, -0.2, height, Material::kMetal, kColourMetal)};
            if (rng_.Bernoulli(0.3)) {  // a sign plate instead of a lamp
                parts[0] =
                    LocalBox(-0.04, 0.04, -0.04, 0.04, -0.2, 2.6, Material::kMetal, kColourMetal);
                parts.push_back(
                    LocalBox(-0.03, 0.03, -0.35, 0.35, 1.9, 2.6, Material::kMetal, kColourSign));
            }
            AddStatic(x, y, 0.2, 0.2, 0.0, 0.0, parts);
        }
    }

    /// Trees along some sidewalks.
    void AddTrees(int side) {
        if (!rng_.Bernoulli(0.5)) return;
        const double kerb = Kerb(side);
        const RoadLayout& road = scene_.road;
        for (double x = x_min_ + rng_.Uniform(0.0, 10.0); x < x_max_;
             x += rng_.Uniform(8.0, 20.0)) {
            const double crown = rng_.Uniform(2.0, 3.5), trunk = rng_.Uniform(2.2, 3.2);
            // Drawn one per statement: the order of draws inside one call's arguments is
            // unspecified in C++. This is the order GCC used when they were arguments.
            const uint8_t colour = uint8_t(kColourFoliage + rng_.UniformInt(0, 1));
            const double top = trunk + crown * rng_.Uniform(0.8, 1.2);
            const double yaw = rng_.Uniform(-kPi, kPi);
            const double y = side * (kerb + std::min(1.6, 0.5 * road.sidewalk_width));
            AddStatic(x, y, 0.35, 0.35, yaw, 0.0,
                      {LocalBox(-0.15, 0.15, -0.15, 0.15, -0.2, trunk + 0.3, Material::kBark,
                                kColourBark),
                       LocalBox(-crown / 2, crown / 2, -crown / 2, crown / 2, trunk, top,
                                Material::kFoliage, colour)});
        }
    }

    /// Buildings behind the sidewalk, walls in the gaps.
    void AddBuildingsAndWalls(int side) {
        const double back = Kerb(side) + scene_.road.sidewalk_width;
        for (double x = x_min_ - 20.0; x < x_max_ + 20.0;) {
            const double length = rng_.Uniform(8.0, 35.0);
            const double setback = rng_.Uniform(0.0, 2.0);
            if (rng_.Bernoulli(0.7)) {
                const double depth = rng_.Uniform(8.0, 20.0), height = rng_.Uniform(4.0, 25.0);
                const uint8_t colour =
                    uint8_t(kColourBuilding + rng_.UniformInt(0, kBuildings - 1));
                AddStatic(x + 0.5 * length, side * (back + setback + 0.5 * depth), depth, length,
                          0.0, 0.0,
                          {LocalBox(-length / 2, length / 2, -depth / 2, depth / 2, -0.3, height,
                                    Material::kBuilding, colour)});
            } else if (rng_.Bernoulli(0.6)) {
                const double height = rng_.Uniform(0.8, 2.5);
                AddStatic(x + 0.5 * length, side * (back + 0.3), 0.25, length, 0.0, 0.0,
                          {LocalBox(-length / 2, length / 2, -0.12, 0.12, -0.3, height,
                                    Material::kWall, kColourWall)});
            }
            x += length + rng_.Uniform(0.0, 8.0);
        }
    }

    /// On the sidewalks, walking along them or standing, until the side has its count.
    void AddPedestrians(int side) {
        const RoadLayout& road = scene_.road;
        const double kerb = Kerb(side);
        const int count = int((x_max_ - x_min_) / 100.0 * scene_.config.pedestrians_per_100m);
        for (int i = 0; i < count * 3 && i < 400; ++i) {
            if (PedestriansOnSide(side) >= count) break;
            SceneObject person = MakePedestrian(&rng_);
            const double x = rng_.Uniform(x_min_, x_max_);
            const double y = side * (kerb + rng_.Uniform(0.5, road.sidewalk_width - 0.4));
            Eigen::Vector2d velocity = Eigen::Vector2d::Zero();
            double yaw = rng_.Uniform(-kPi, kPi);
            if (rng_.Bernoulli(0.7)) {
                // One draw per statement (operand order is unspecified); GCC's order of old.
                const double pace = rng_.Uniform(0.8, 1.6);
                const double speed = pace * (rng_.Bernoulli(0.5) ? 1.0 : -1.0);
                velocity = {speed, 0.0};
                yaw = speed > 0 ? 0.0 : kPi;
                person.attribute = "pedestrian.moving";
            } else {
                person.attribute = "pedestrian.standing";
            }
            AddObject(std::move(person), x, y, yaw, velocity, 0.0, 0.15);
        }
    }

    /// Cyclists riding along the sidewalk, a metre from the kerb, both ways.
    void AddCyclists(int side) {
        const double kerb = Kerb(side);
        const int riders = int((x_max_ - x_min_) / 100.0 * scene_.config.cyclists_per_100m);
        for (int i = 0; i < riders; ++i) {
            SceneObject bicycle = MakeBicycle(&extras_, true);
            const double speed = extras_.Uniform(2.5, 6.0) * (extras_.Bernoulli(0.5) ? 1.0 : -1.0);
            const double x = extras_.Uniform(x_min_, x_max_), y = side * (kerb + 1.0);
            AddObject(std::move(bicycle), x, y, speed > 0 ? 0.0 : kPi, {speed, 0.0}, 0.0, 0.05);
        }
    }

    /// Bicycles parked at the back of the sidewalk, across it.
    void AddParkedBicycles(int side) {
        const RoadLayout& road = scene_.road;
        const double kerb = Kerb(side);
        const int bicycles = int((x_max_ - x_min_) / 100.0 * scene_.config.cyclists_per_100m);
        for (int i = 0; i < bicycles; ++i) {
            SceneObject bicycle = MakeBicycle(&extras_, false);
            const double x = extras_.Uniform(x_min_, x_max_);
            const double y = side * (kerb + road.sidewalk_width - 0.5);
            const double yaw = side * 0.5 * kPi + extras_.Uniform(-0.2, 0.2);
            AddObject(std::move(bicycle), x, y, yaw, Eigen::Vector2d::Zero(), 0.0, 0.1);
        }
    }

    /// Some scenes have road works at a kerb: a row of barriers along a stretch of the parking
    /// strip (or, on a side without one, of the sidewalk's road edge) with cones every few
    /// metres on its road side.
    void AddRoadworks() {
        if (!extras_.Bernoulli(scene_.config.roadworks_share)) return;
        const RoadLayout& road = scene_.road;
        int side = extras_.Bernoulli(0.5) ? 1 : -1;
        if ((side < 0 ? road.parking_right : road.parking_left) <= 0.0) side = -side;
        const double strip = side < 0 ? road.parking_right : road.parking_left;
        const double kerb = Kerb(side);
        // In the strip: barriers near the kerb, cones at the lane edge; else on the sidewalk.
        const double barrier_y = strip > 0.0 ? kerb - 0.5 : kerb + 0.8;
        const double cone_y = strip > 0.0 ? kerb - std::min(strip, 2.4) + 0.3 : kerb + 0.25;
        const double length = extras_.Uniform(20.0, 45.0);
        // Along the ego's way, so that the sensor passes them.
        const double start = extras_.Uniform(-length, scene_.ego_speed * T_ + 10.0);
        for (double x = start; x < start + length;) {
            SceneObject barrier = MakeBarrier(&extras_);
            const double step = barrier.w + 0.1;
            // The plank runs along the road: the heading (across the plank) points across it.
            AddObject(std::move(barrier), x + 0.5 * step, side * barrier_y, side * 0.5 * kPi,
                      Eigen::Vector2d::Zero(), 0.0, 0.02);
            x += step;
        }
        for (double x = start; x < start + length; x += extras_.Uniform(2.5, 4.5)) {
            AddObject(MakeTrafficCone(&extras_), x, side * cone_y, extras_.Uniform(-kPi, kPi),
                      Eigen::Vector2d::Zero(), 0.0, 0.1);
        }
    }

    int PedestriansOnSide(int side) const {
        return int(std::count_if(scene_.objects.begin(), scene_.objects.end(), [&](const auto& o) {
            return o.category == "human.pedestrian.adult" && (o.start.y() > 0) == (side > 0);
        }));
    }

    void Describe() {
        const RoadLayout& road = scene_.road;
        scene_.description = std::to_string(road.lanes_each_way) + "+" +
                             std::to_string(road.lanes_each_way) + " lanes, " +
                             std::to_string(scene_.objects.size()) + " objects, ego at " +
                             std::to_string(int(std::round(scene_.ego_speed * 3.6))) + " km/h";
    }

    SeededRng rng_;
    // The cycles and road works draw from their own stream, so that everything else is drawn as
    // before they existed (where they stand, clutter, parked cars or pedestrians that would
    // overlap them are left out).
    SeededRng extras_;
    Scene scene_;
    double T_;  ///< scene duration [s]
    Placer placer_;
    int ego_lane_ = 0;
    double x_min_ = 0.0, x_max_ = 0.0;  ///< the populated stretch of road [m]
};

}  // namespace

Scene GenerateScene(uint64_t seed, const SceneConfig& config) {
    return SceneBuilder(seed, config).Build();
}

}  // namespace frustum3d::synth
