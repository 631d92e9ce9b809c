#pragma once
// The simulated world of one scene: a road with lanes, parking, kerbs and sidewalks on gently
// undulating ground; vehicles and pedestrians built from a few boxes each; clutter (poles, trees,
// walls, buildings); and the ego vehicle driving along its lane. Everything is in the scene's
// road frame (x along the road, y to the left, z up); a rigid yaw + translation places it in the
// global frame of the dataset.
//
// Every solid is an upright box (rotated about z only), so that LiDAR ray casting and rendering
// can be analytic.

#include <cstdint>
#include <string>
#include <vector>

#include "frustum3d/core/base/types.hpp"
#include "frustum3d/core/geometry/box3d.hpp"

namespace frustum3d::synth {

/// Surface classes: LiDAR reflectivity and image colour families.
enum class Material : uint8_t {
    kAsphalt,
    kLaneMarking,
    kTerrain,
    kConcrete,  ///< sidewalks, kerbs
    kBuilding,
    kWall,
    kMetal,  ///< poles, signs
    kBark,
    kFoliage,
    kPaint,  ///< vehicle bodies
    kGlass,
    kTyre,
    kSkin,
    kCloth,
};

/// Diffuse LiDAR reflectivity of a material, 0..1.
double Reflectivity(Material material);

/// One upright box. In an object's model the centre is relative to the object's box centre and
/// the yaw to its heading; in a snapshot both are in the road frame.
struct Part {
    Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< [m]
    Eigen::Vector3d half = Eigen::Vector3d::Zero();    ///< half extents along heading, left, up [m]
    double yaw = 0.0;                                  ///< [rad]
    Material material = Material::kConcrete;
    uint8_t colour = 0;  ///< index into the renderer's base colours (see render.hpp)
};

/// An annotated object (vehicle, cycle, pedestrian, cone or barrier): its box, its parts and its
/// straight-line motion.
struct SceneObject {
    std::string category;  ///< nuScenes category ("vehicle.car", ...)
    /// nuScenes attribute ("vehicle.parked", "pedestrian.moving", ...; empty for cones and
    /// barriers, which nuScenes gives none)
    std::string attribute;
    double w = 0.0, l = 0.0, h = 0.0;  ///< annotation box [m]: the parts' bounds + kBoxMargin
    double yaw = 0.0;                  ///< heading in the road frame [rad]
    Eigen::Vector2d start = Eigen::Vector2d::Zero();     ///< box centre (x, y) at t = 0 [m]
    Eigen::Vector2d velocity = Eigen::Vector2d::Zero();  ///< [m/s]
    double base_height = 0.0;  ///< bottom above the ground [m] (sidewalk level for pedestrians)
    std::vector<Part> parts;   ///< relative to the box centre and heading
};

/// How much the annotation box exceeds the parts on every side but the bottom [m]: annotators'
/// boxes enclose the points with a little room, and 3 sigma of the range noise stays inside.
inline constexpr double kBoxMargin = 0.06;

/// Ground height: a gentle plane plus a few long smooth waves of a few centimetres.
struct Terrain {
    double gx = 0.0, gy = 0.0;  ///< slope dz/dx, dz/dy
    struct Wave {
        double kx = 0.0, ky = 0.0, phase = 0.0, amplitude = 0.0;
    };
    std::vector<Wave> waves;
    double Height(double x, double y) const;
    Eigen::Vector2d Gradient(double x, double y) const;
};

/// The road's cross-section (right-hand traffic: +x lanes at y < 0).
struct RoadLayout {
    int lanes_each_way = 1;
    double lane_width = 3.5;      ///< [m]
    double parking_right = 0.0;   ///< width of the parking strip at y < 0 (0: none) [m]
    double parking_left = 0.0;    ///< at y > 0 [m]
    double sidewalk_width = 3.0;  ///< [m]
    double kerb_height = 0.13;    ///< sidewalk above the road [m]
    double HalfCarriageway() const { return lanes_each_way * lane_width; }
    double KerbRight() const { return HalfCarriageway() + parking_right; }  ///< |y| of the kerb
    double KerbLeft() const { return HalfCarriageway() + parking_left; }
};

struct SceneConfig {
    double duration = 9.5;              ///< time covered by the keyframes [s]
    double margin = 110.0;              ///< road populated this far before and after the ego [m]
    double max_ego_speed = 12.0;        ///< [m/s]
    double parked_occupancy = 0.7;      ///< share of parking slots taken
    double traffic_gap_min = 10.0;      ///< gap between moving vehicles in a lane [m]
    double traffic_gap_max = 45.0;      ///< [m]
    double pedestrians_per_100m = 8.0;  ///< per sidewalk
    double cyclists_per_100m = 2.0;     ///< riding, per sidewalk (as many parked bicycles)
    double roadworks_share = 0.7;       ///< share of scenes with barriers and cones at a kerb
};

/// One scene, fully determined by its seed.
struct Scene {
    SceneConfig config;
    Terrain terrain;
    RoadLayout road;
    double ego_speed = 0.0;            ///< [m/s] along +x
    double ego_y = 0.0;                ///< lane centre the ego drives on [m]
    std::vector<SceneObject> objects;  ///< annotated
    std::vector<Part> statics;         ///< clutter, sidewalks and buildings in the road frame
    std::string description;

    /// Ego pose (ego frame: x forward, y left, z up, origin on the ground) in the road frame: on
    /// the ground under its lane, pitched and rolled with the terrain.
    Transform EgoPose(double t) const;
    /// Box of object `i` at time `t` in the road frame.
    Box3D ObjectBox(size_t i, double t) const;
};

/// One object of a category ("vehicle.car", "vehicle.truck", "vehicle.bus.rigid",
/// "human.pedestrian.adult", "vehicle.bicycle" (with its rider), "movable_object.trafficcone",
/// "movable_object.barrier") with sizes and proportions drawn from `seed`, at the origin with yaw
/// 0 and no motion. Throws std::invalid_argument for another category.
SceneObject MakeObject(const std::string& category, uint64_t seed);

/// Generates a scene from a seed (positions, sizes, motion, clutter).
Scene GenerateScene(uint64_t seed, const SceneConfig& config = {});

/// Height of the ground surface [m]: the terrain, raised by the kerb beyond the kerb lines.
double GroundHeight(const Scene& scene, double x, double y);

/// What the ground is made of at (x, y): asphalt, painted lines, sidewalk concrete or terrain.
Material GroundMaterial(const RoadLayout& road, double x, double y);

/// Every solid at time `t` in the road frame: the statics, then each object's parts.
struct Snapshot {
    std::vector<Part> parts;
    std::vector<int32_t> owner;  ///< per part: index into Scene::objects, or -1 for clutter
};
Snapshot SceneAt(const Scene& scene, double t);

}  // namespace frustum3d::synth
