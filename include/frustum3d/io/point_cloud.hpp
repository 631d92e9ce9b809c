#pragma once
// Binary LiDAR files: KITTI velodyne (float32 x 4) and nuScenes .pcd.bin (float32 x 5).

#include <cstddef>
#include <string>
#include <vector>

#include "frustum3d/core/base/types.hpp"

namespace frustum3d {

/// The largest point file read [bytes]: 256 MiB, about 16.7 M KITTI points (16 bytes each) or
/// 13.4 M nuScenes points (20 bytes), 50-100 times a real scan (KITTI ~2 MiB, nuScenes ~0.7 MiB).
/// Reading takes 16 bytes of memory per point (x, y, z and an intensity as float, no copy of the
/// file), so at most 256 MiB; a larger file (a damaged size, a wrong file) is refused before
/// anything is allocated.
inline constexpr size_t kMaxPointFileBytes = size_t(256) << 20;

/// Reads a float32 point file with `floats_per_point` values per point (x, y, z, intensity, ...).
/// Throws DatasetError naming the file when it is missing, empty of whole points (size not a
/// multiple of the record), larger than kMaxPointFileBytes or holds non-finite coordinates (NaN
/// points are an error, not a skip).
void ReadFloatPointFile(const std::string& path, int floats_per_point, Points* points,
                        std::vector<float>* intensity);

/// The same from the file's bytes in memory; `path` stands for the file in error messages.
void ParseFloatPoints(const char* data, size_t bytes, int floats_per_point, const std::string& path,
                      Points* points, std::vector<float>* intensity);

/// Writes points in the same layout (extra channels zero), atomically (temp file + rename).
void WriteFloatPointFile(const std::string& path, int floats_per_point, const Points& points,
                         const std::vector<float>& intensity);

}  // namespace frustum3d
