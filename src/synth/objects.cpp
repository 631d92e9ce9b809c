// The simulator's objects: cars, trucks, buses, pedestrians, bicycles, traffic cones and barriers
// as upright boxes of parts, each drawn from its own random stream, and the materials' LiDAR
// reflectivity.

#include "objects.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "frustum3d/synth/palette.hpp"

namespace frustum3d::synth {

Part LocalBox(double x0, double x1, double y0, double y1, double z0, double z1, Material material,
              uint8_t colour) {
    Part part;
    part.center = {0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * (z0 + z1)};
    part.half = {0.5 * (x1 - x0), 0.5 * (y1 - y0), 0.5 * (z1 - z0)};
    part.material = material;
    part.colour = colour;
    return part;
}

namespace {

/// Parts are given from the bottom of the box (z0 = 0 on the ground); shift them to the centre.
void Finish(SceneObject* object) {
    for (Part& part : object->parts) part.center.z() -= 0.5 * object->h;
}

/// Four wheels at the two axles, outer faces just inside the body's sides.
void AddWheels(SceneObject* o, double length, double width, double diameter, double front_overhang,
               double rear_overhang, int rear_axles) {
    const double tyre = std::min(0.3, 0.12 * width);
    const double hw = 0.5 * width - 0.02;
    std::vector<double> axles = {0.5 * length - front_overhang};
    for (int a = 0; a < rear_axles; ++a) {
        axles.push_back(-0.5 * length + rear_overhang + a * (diameter + 0.15));
    }
    for (const double x : axles) {
        for (const double side : {-1.0, 1.0}) {
            const double y0 = side > 0 ? hw - tyre : -hw, y1 = side > 0 ? hw : -hw + tyre;
            o->parts.push_back(LocalBox(x - 0.5 * diameter, x + 0.5 * diameter, y0, y1, 0.0,
                                        diameter, Material::kTyre, kColourTyre));
        }
    }
}

}  // namespace

SceneObject MakeCar(SeededRng* rng) {
    SceneObject o;
    o.category = "vehicle.car";
    const double l = rng->Uniform(4.0, 5.0);
    const double w = std::clamp(1.7 + 0.3 * (l - 4.0) + rng->Uniform(-0.08, 0.08), 1.7, 2.0);
    const double h = rng->Uniform(1.4, 1.7);
    o.l = l, o.w = w, o.h = h;
    // The solid car is the box less the margin (bottom on the ground).
    const double L = l - 2 * kBoxMargin, W = w - 2 * kBoxMargin, H = h - kBoxMargin;
    const uint8_t paint = uint8_t(kColourCarPaint + rng->UniformInt(0, kCarPaints - 1));
    const double clearance = rng->Uniform(0.17, 0.26), belt = rng->Uniform(0.55, 0.63) * H;
    const double hood = rng->Uniform(0.95, 1.35), trunk = rng->Uniform(0.35, 0.75);
    const double inset = rng->Uniform(0.07, 0.12);
    o.parts.push_back(
        LocalBox(-L / 2, L / 2, -W / 2, W / 2, clearance, belt, Material::kPaint, paint));
    o.parts.push_back(LocalBox(-L / 2 + trunk, L / 2 - hood, -W / 2 + inset, W / 2 - inset, belt, H,
                               Material::kGlass, kColourGlass));
    // A roof panel over the glass cabin, so the top reads as paint.
    o.parts.push_back(LocalBox(-L / 2 + trunk + 0.25, L / 2 - hood - 0.25, -W / 2 + inset,
                               W / 2 - inset, H - 0.04, H, Material::kPaint, paint));
    const double d = rng->Uniform(0.6, 0.7);
    // One draw per statement (argument order is unspecified); GCC's order of old.
    const double rear_overhang = rng->Uniform(0.75, 1.0), front_overhang = rng->Uniform(0.78, 0.95);
    AddWheels(&o, L, W, d, front_overhang, rear_overhang, 1);
    Finish(&o);
    return o;
}

SceneObject MakeTruck(SeededRng* rng) {
    SceneObject o;
    o.category = "vehicle.truck";
    o.l = rng->Uniform(6.0, 10.0), o.w = rng->Uniform(2.3, 2.6), o.h = rng->Uniform(2.8, 3.8);
    const double L = o.l - 2 * kBoxMargin, W = o.w - 2 * kBoxMargin, H = o.h - kBoxMargin;
    const uint8_t paint = uint8_t(kColourTruckPaint + rng->UniformInt(0, kTruckPaints - 1));
    const double cab = rng->Uniform(1.8, 2.4), cab_h = rng->Uniform(0.72, 0.88) * H;
    o.parts.push_back(
        LocalBox(L / 2 - cab, L / 2, -W / 2, W / 2, 0.45, cab_h, Material::kPaint, paint));
    o.parts.push_back(LocalBox(L / 2 - cab + 0.1, L / 2 - 0.05, -W / 2 + 0.05, W / 2 - 0.05,
                               cab_h - 0.8, cab_h - 0.15, Material::kGlass, kColourGlass));
    o.parts.push_back(LocalBox(-L / 2, L / 2 - cab - 0.25, -W / 2, W / 2, 1.0, H, Material::kPaint,
                               uint8_t(kColourCargo + rng->UniformInt(0, 2))));
    o.parts.push_back(LocalBox(-L / 2 + 0.5, L / 2 - 0.3, -W / 2 + 0.35, W / 2 - 0.35, 0.45, 1.0,
                               Material::kMetal, kColourMetal));
    // One draw per statement (argument order is unspecified); GCC's order of old.
    const double rear_overhang = rng->Uniform(1.2, 1.8), front_overhang = rng->Uniform(0.9, 1.05);
    AddWheels(&o, L, W, front_overhang, 1.2, rear_overhang, 2);
    Finish(&o);
    return o;
}

SceneObject MakeBus(SeededRng* rng) {
    SceneObject o;
    o.category = "vehicle.bus.rigid";
    o.l = rng->Uniform(10.5, 12.5), o.w = rng->Uniform(2.5, 2.8), o.h = rng->Uniform(3.0, 3.5);
    const double L = o.l - 2 * kBoxMargin, W = o.w - 2 * kBoxMargin, H = o.h - kBoxMargin;
    const uint8_t paint = uint8_t(kColourBusPaint + rng->UniformInt(0, kBusPaints - 1));
    o.parts.push_back(LocalBox(-L / 2, L / 2, -W / 2, W / 2, 0.35, H, Material::kPaint, paint));
    // The window band, 2 cm proud of the body (still inside the box margin).
    o.parts.push_back(LocalBox(-L / 2 + 0.3, L / 2 + 0.02, -W / 2 - 0.02, W / 2 + 0.02, 1.35,
                               H - 0.35, Material::kGlass, kColourGlass));
    AddWheels(&o, L, W, rng->Uniform(0.95, 1.05), 2.6, 3.0, 1);
    Finish(&o);
    return o;
}

SceneObject MakePedestrian(SeededRng* rng) {
    SceneObject o;
    o.category = "human.pedestrian.adult";
    o.w = rng->Uniform(0.55, 0.75), o.l = rng->Uniform(0.55, 0.85), o.h = rng->Uniform(1.55, 1.9);
    const double H = o.h - kBoxMargin;
    const double shoulders = std::min(o.w - 2 * kBoxMargin, rng->Uniform(0.4, 0.5));
    const double depth = std::min(o.l - 2 * kBoxMargin, rng->Uniform(0.22, 0.3));
    const uint8_t legs = uint8_t(kColourCloth + rng->UniformInt(0, kCloths - 1));
    const uint8_t top = uint8_t(kColourCloth + rng->UniformInt(0, kCloths - 1));
    const double hip = 0.47 * H, neck = 0.86 * H;
    o.parts.push_back(LocalBox(-0.4 * depth, 0.4 * depth, -0.36 * shoulders, 0.36 * shoulders, 0.0,
                               hip, Material::kCloth, legs));
    o.parts.push_back(LocalBox(-depth / 2, depth / 2, -shoulders / 2, shoulders / 2, hip, neck,
                               Material::kCloth, top));
    o.parts.push_back(LocalBox(-0.1, 0.1, -0.09, 0.09, neck + 0.01, H, Material::kSkin,
                               uint8_t(kColourSkin + rng->UniformInt(0, kSkins - 1))));
    Finish(&o);
    return o;
}

/// A bicycle along +x: two thin wheels, a frame and handlebar, and with a rider a person on the
/// saddle (legs, torso leaning forward, head), as nuScenes boxes a cyclist with the bicycle.
SceneObject MakeBicycle(SeededRng* rng, bool with_rider) {
    SceneObject o;
    o.category = "vehicle.bicycle";
    o.attribute = with_rider ? "cycle.with_rider" : "cycle.without_rider";
    const double wheel = rng->Uniform(0.6, 0.7), base = rng->Uniform(1.0, 1.12);
    o.l = base + wheel + 2 * kBoxMargin;
    o.w = with_rider ? rng->Uniform(0.55, 0.7) : rng->Uniform(0.45, 0.6);
    o.h = with_rider ? rng->Uniform(1.6, 1.85) : rng->Uniform(1.0, 1.15);
    const double H = o.h - kBoxMargin, W = o.w - 2 * kBoxMargin;
    const double rear = -base / 2, front = base / 2, r = wheel / 2;
    for (const double x : {rear, front}) {
        o.parts.push_back(
            LocalBox(x - r, x + r, -0.025, 0.025, 0.0, wheel, Material::kTyre, kColourTyre));
    }
    const double frame_top = std::min(H, wheel + 0.25);
    o.parts.push_back(
        LocalBox(rear, front, -0.03, 0.03, r, frame_top, Material::kMetal, kColourMetal));
    o.parts.push_back(LocalBox(front - 0.08, front, -W / 2, W / 2, frame_top, frame_top + 0.06,
                               Material::kMetal, kColourMetal));  // handlebar
    if (with_rider) {
        const uint8_t cloth = uint8_t(kColourCloth + rng->UniformInt(0, kCloths - 1));
        const double saddle = frame_top, shoulders = H - 0.28;
        o.parts.push_back(LocalBox(rear + 0.15, rear + 0.45, -0.16, 0.16, r, saddle,
                                   Material::kCloth, cloth));  // legs
        o.parts.push_back(LocalBox(rear + 0.2, front - 0.25, -0.2, 0.2, saddle, shoulders,
                                   Material::kCloth, cloth));  // torso, leaning on the bar
        o.parts.push_back(LocalBox(front - 0.45, front - 0.25, -0.09, 0.09, shoulders, H,
                                   Material::kSkin,
                                   uint8_t(kColourSkin + rng->UniformInt(0, kSkins - 1))));
    }
    Finish(&o);
    return o;
}

/// A traffic cone: a square foot and a body narrowing in three steps.
SceneObject MakeTrafficCone(SeededRng* rng) {
    SceneObject o;
    o.category = "movable_object.trafficcone";
    const double foot = rng->Uniform(0.3, 0.42);
    o.w = o.l = foot + 2 * kBoxMargin;
    o.h = rng->Uniform(0.5, 1.0);
    const double H = o.h - kBoxMargin;
    o.parts.push_back(LocalBox(-foot / 2, foot / 2, -foot / 2, foot / 2, 0.0, 0.04,
                               Material::kPaint, kColourSign));
    for (int step = 0; step < 3; ++step) {
        const double half = foot * (0.36 - 0.09 * step), z0 = 0.04 + (H - 0.04) * step / 3.0;
        o.parts.push_back(LocalBox(-half, half, -half, half, z0,
                                   0.04 + (H - 0.04) * (step + 1) / 3.0, Material::kPaint,
                                   kColourSign));
    }
    Finish(&o);
    return o;
}

/// A road barrier: a plank across two feet. As nuScenes boxes barriers, the heading is across the
/// plank, so the box is wide (w) and short (l).
SceneObject MakeBarrier(SeededRng* rng) {
    SceneObject o;
    o.category = "movable_object.barrier";
    const double span = rng->Uniform(1.8, 2.6), depth = rng->Uniform(0.35, 0.55);
    o.w = span + 2 * kBoxMargin;
    o.l = depth + 2 * kBoxMargin;
    o.h = rng->Uniform(0.85, 1.1);
    const double H = o.h - kBoxMargin;
    for (const double y : {-span / 2 + 0.1, span / 2 - 0.1}) {
        o.parts.push_back(LocalBox(-depth / 2, depth / 2, y - 0.06, y + 0.06, 0.0, H - 0.3,
                                   Material::kConcrete, kColourWall));
    }
    o.parts.push_back(
        LocalBox(-0.04, 0.04, -span / 2, span / 2, H - 0.35, H, Material::kPaint, kColourSign));
    Finish(&o);
    return o;
}

SceneObject MakeObject(const std::string& category, uint64_t seed) {
    SeededRng rng(seed);
    if (category == "vehicle.car") return MakeCar(&rng);
    if (category == "vehicle.truck") return MakeTruck(&rng);
    if (category == "vehicle.bus.rigid") return MakeBus(&rng);
    if (category == "human.pedestrian.adult") return MakePedestrian(&rng);
    if (category == "vehicle.bicycle") return MakeBicycle(&rng, true);
    if (category == "movable_object.trafficcone") return MakeTrafficCone(&rng);
    if (category == "movable_object.barrier") return MakeBarrier(&rng);
    throw std::invalid_argument("MakeObject: no model for category '" + category + "'");
}

double Reflectivity(Material material) {
    switch (material) {
        case Material::kAsphalt:
            return 0.06;
        case Material::kLaneMarking:
            return 0.45;
        case Material::kTerrain:
            return 0.12;
        case Material::kConcrete:
            return 0.22;
        case Material::kBuilding:
            return 0.25;
        case Material::kWall:
            return 0.2;
        case Material::kMetal:
            return 0.35;
        case Material::kBark:
            return 0.1;
        case Material::kFoliage:
            return 0.15;
        case Material::kPaint:
            return 0.3;
        case Material::kGlass:
            return 0.05;
        case Material::kTyre:
            return 0.03;
        case Material::kSkin:
            return 0.18;
        case Material::kCloth:
            return 0.14;
    }
    return 0.1;
}

}  // namespace frustum3d::synth
