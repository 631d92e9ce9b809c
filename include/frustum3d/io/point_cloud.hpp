#pragma once
// Binary LiDAR files: KITTI velodyne (float32 x 4) and nuScenes .pcd.bin (float32 x 5).

#include <string>
#include <vector>

#include "frustum3d/core/types.hpp"

namespace frustum3d {

/// Reads a float32 point file with `floats_per_point` values per point (x, y, z, intensity, ...).
/// Throws DatasetError naming the file when it is missing, empty of whole points (size not a
/// multiple of the record) or holds non-finite coordinates (NaN points are an error, not a skip).
void ReadFloatPointFile(const std::string& path, int floats_per_point, Points* points,
                        std::vector<float>* intensity);

/// Writes points in the same layout (extra channels zero), atomically (temp file + rename).
void WriteFloatPointFile(const std::string& path, int floats_per_point, const Points& points,
                         const std::vector<float>& intensity);

}  // namespace frustum3d
