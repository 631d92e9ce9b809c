#pragma once
// The base colours of the simulator's images. Parts carry an index into this table; the renderer
// writes 8-bit palette images with a few shades of each base colour.

#include <array>
#include <cstdint>

namespace frustum3d::synth {

struct Rgb {
    uint8_t r, g, b;
};

// Index ranges of the base colours, by family.
inline constexpr uint8_t kColourConcrete = 0;
inline constexpr uint8_t kColourBuilding = 1;
inline constexpr int kBuildings = 6;
inline constexpr uint8_t kColourWall = 7;
inline constexpr uint8_t kColourMetal = 8;
inline constexpr uint8_t kColourSign = 9;
inline constexpr uint8_t kColourBark = 10;
inline constexpr uint8_t kColourFoliage = 11;  // two greens
inline constexpr uint8_t kColourTyre = 13;
inline constexpr uint8_t kColourGlass = 14;
inline constexpr uint8_t kColourCarPaint = 15;
inline constexpr int kCarPaints = 10;
inline constexpr uint8_t kColourTruckPaint = 25;
inline constexpr int kTruckPaints = 4;
inline constexpr uint8_t kColourCargo = 29;  // three
inline constexpr uint8_t kColourBusPaint = 32;
inline constexpr int kBusPaints = 3;
inline constexpr uint8_t kColourSkin = 35;
inline constexpr int kSkins = 3;
inline constexpr uint8_t kColourCloth = 38;
inline constexpr int kCloths = 8;
inline constexpr int kBaseColours = 46;

/// The base colours (lit, facing the light).
const std::array<Rgb, kBaseColours>& BaseColours();

}  // namespace frustum3d::synth
