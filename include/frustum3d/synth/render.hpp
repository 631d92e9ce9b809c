#pragma once
// Camera images of a scene snapshot: the ground (road, lines, sidewalks, terrain) and the sky are
// drawn row by row from analytic spans; every box face is then rasterised flat-shaded with an
// inverse-depth buffer. Images are 8-bit palette indices (see Palette()), which keeps rendering
// and PNG encoding cheap. The renderer also measures each object's visible share: the pixels it
// wins over the pixels of its whole projection.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "frustum3d/core/base/types.hpp"
#include "frustum3d/synth/palette.hpp"
#include "frustum3d/synth/scene.hpp"

namespace frustum3d::synth {

/// A pinhole camera placed in the road frame (camera axes: x right, y down, z forward).
struct CameraModel {
    Eigen::Matrix3d K = Eigen::Matrix3d::Identity();  ///< [px]
    Transform T_road_cam = Transform::Identity();     ///< camera -> road frame
    int width = 1600;
    int height = 900;
};

/// The 256 colours of every image (sky, ground families and shaded base colours).
const std::array<Rgb, 256>& Palette();

/// Pixels of one object in one image.
struct ObjectPixels {
    int64_t visible = 0;  ///< pixels where the object is the nearest surface
    int64_t total = 0;    ///< pixels its projection covers (inside the image)
};

class Renderer {
  public:
    Renderer(int width, int height);
    /// Draws the snapshot; `pixels` (one per object of the scene) receives each object's counts
    /// added to what it holds. Pass nullptr to skip the visibility measurement.
    void Render(const Scene& scene, const Snapshot& snapshot, const CameraModel& camera,
                std::vector<ObjectPixels>* pixels);
    /// The last image: width * height palette indices, row-major.
    const std::vector<uint8_t>& image() const { return image_; }
    int width() const { return width_; }
    int height() const { return height_; }

  private:
    int width_, height_;
    std::vector<uint8_t> image_;
    std::vector<float> inverse_depth_;
    std::vector<uint16_t> id_;  ///< object index + 1, 0 for the rest
    std::vector<uint8_t> mask_;
    int dirty_first_ = 0, dirty_last_ = -1;  ///< rows of the buffers written since the last clear
};

/// An 8-bit palette PNG (no filter, fast deflate), as bytes.
std::string EncodePalettePng(const std::vector<uint8_t>& indices, int width, int height,
                             const std::array<Rgb, 256>& palette);

}  // namespace frustum3d::synth
