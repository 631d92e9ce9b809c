#pragma once
// Whole-file helpers with clear errors and no half-written outputs.

#include <string>

namespace frustum3d {

/// Writes `content` to `path` through a temporary file in the same folder and a rename, so a reader
/// never sees a half-written file. Creates missing parent folders. Throws DatasetError on failure.
void WriteFileAtomic(const std::string& path, const std::string& content);

/// Reads a whole file. Throws DatasetError naming the file when it is missing or unreadable.
std::string ReadFile(const std::string& path);

}  // namespace frustum3d
