#pragma once
// A spinning LiDAR like nuScenes' Velodyne HDL-32E, ray-cast against a scene snapshot: analytic
// ray-box (slab) and ray-ground intersections, with the boxes bucketed by azimuth sector around
// the sensor so that a ray tests only the few boxes in its direction.

#include <cstdint>
#include <vector>

#include "frustum3d/core/base/types.hpp"
#include "frustum3d/synth/scene.hpp"

namespace frustum3d::synth {

struct LidarConfig {
    int beams = 32;                     ///< lasers, evenly spaced in elevation
    double min_elevation_deg = -30.67;  ///< lowest beam [deg]
    double max_elevation_deg = 10.67;   ///< highest beam [deg]
    int azimuth_steps = 1084;           ///< firings per revolution
    double min_range = 1.0;             ///< returns nearer than this are discarded [m]
    double max_range = 80.0;            ///< [m]
    double range_noise = 0.02;          ///< Gaussian range noise, standard deviation [m]
    double dropout = 0.03;              ///< chance that a return is lost anywhere
    double far_dropout = 0.2;           ///< extra chance at max range, growing with (r / max)^2
    double glass_dropout = 0.35;        ///< extra chance on glass (beams pass through it)
};

/// One ray's answer.
struct RayHit {
    bool hit = false;
    double t = 0.0;      ///< distance along the unit ray [m]
    int32_t owner = -3;  ///< object index, -1 clutter, -2 ground
    Material material = Material::kAsphalt;
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< surface normal at the hit
};

inline constexpr int32_t kOwnerClutter = -1;
inline constexpr int32_t kOwnerGround = -2;

/// Casts rays from one origin against a snapshot and the scene's ground. Construction buckets
/// the parts by azimuth sector; Cast allocates nothing.
class RayCaster {
  public:
    RayCaster(const Scene& scene, const Snapshot& snapshot, const Eigen::Vector3d& origin,
              double max_range, int sectors = 720);
    /// The nearest surface along the unit direction `dir` within max_range.
    RayHit Cast(const Eigen::Vector3d& dir) const;

  private:
    struct Box {
        Eigen::Vector3d center, half;
        double c, s;
        double nearest;  ///< BEV distance from the origin to the box, a lower bound of any hit
        int32_t owner;
        Material material;
    };
    bool GroundHit(const Eigen::Vector3d& dir, RayHit* hit) const;

    const Scene& scene_;
    Eigen::Vector3d origin_;
    double max_range_;
    int sectors_;
    std::vector<Box> boxes_;
    std::vector<uint32_t> sector_begin_;  ///< sectors + 1 offsets into sector_boxes_
    std::vector<uint32_t> sector_boxes_;
};

/// One sweep in the sensor frame.
struct LidarSweep {
    Points points;                 ///< 3 x N, LiDAR frame [m]
    std::vector<float> intensity;  ///< 0..255
    std::vector<uint8_t> ring;     ///< beam index, 0 = lowest
    std::vector<int32_t> owner;    ///< object index, kOwnerClutter or kOwnerGround
};

/// Spins the LiDAR once at pose T_road_lidar (sensor -> road frame). `seed` drives the noise,
/// the dropouts and the azimuth phase.
LidarSweep CastLidar(const Scene& scene, const Snapshot& snapshot, const Transform& T_road_lidar,
                     const LidarConfig& config, uint64_t seed);

}  // namespace frustum3d::synth
