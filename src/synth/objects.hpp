#pragma once
// Internal to the simulator: the objects scenes are built of (objects.cpp), for the scene builder
// (scene.cpp). Each Make* draws its sizes and parts from `rng`; parts are relative to the box's
// centre and heading.

#include <cstdint>

#include "frustum3d/core/base/random.hpp"
#include "frustum3d/synth/scene.hpp"

namespace frustum3d::synth {

/// An axis-aligned part spanning [x0, x1] x [y0, y1] x [z0, z1] in the object's frame.
Part LocalBox(double x0, double x1, double y0, double y1, double z0, double z1, Material material,
              uint8_t colour);

SceneObject MakeCar(SeededRng* rng);
SceneObject MakeTruck(SeededRng* rng);
SceneObject MakeBus(SeededRng* rng);
SceneObject MakePedestrian(SeededRng* rng);
SceneObject MakeBicycle(SeededRng* rng, bool with_rider);
SceneObject MakeTrafficCone(SeededRng* rng);
SceneObject MakeBarrier(SeededRng* rng);

}  // namespace frustum3d::synth
