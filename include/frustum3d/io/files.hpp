#pragma once
// Whole-file helpers with clear errors and no half-written outputs.

#include <cstddef>
#include <initializer_list>
#include <string>
#include <string_view>

namespace frustum3d {

/// Writes `content` to `path` through a temporary file in the same folder and a rename, so a reader
/// never sees a half-written file. Creates missing parent folders. Every write and the close are
/// checked: a full disk, a file-size limit (the CLI ignores SIGXFSZ, so the write fails with
/// EFBIG) or an unwritable folder throws DatasetError naming `path` (as its final name when it is
/// inside a StagedFolder being built) and the system's reason; the temporary is removed and a
/// previous file at `path` is left as it was.
void WriteFileAtomic(const std::string& path, const std::string& content);

/// The same for content in several parts, written one after the other (a header and an array).
void WriteFileAtomic(const std::string& path, std::initializer_list<std::string_view> parts);

/// The largest file ReadFile reads by default [bytes]: 1 GiB. Its readers (COCO detections, model
/// files, the observation store's index and arrays) take the text and then their parsed values;
/// each states its own, smaller limit where the parse needs several times the text.
inline constexpr size_t kMaxReadFileBytes = size_t(1) << 30;

/// Reads a whole file. Throws DatasetError naming the file when it is missing or unreadable, or
/// larger than `max_bytes` (checked before anything is read; the message names `limit_name`).
std::string ReadFile(const std::string& path, size_t max_bytes = kMaxReadFileBytes,
                     const char* limit_name = "kMaxReadFileBytes");

/// Throws DatasetError naming `path` (a `what`: "model file") when `bytes` exceeds `max_bytes`,
/// saying the limit in MiB and the constant that sets it (`limit_name`).
void CheckFileSize(const std::string& path, size_t bytes, size_t max_bytes, const char* what,
                   const char* limit_name);

}  // namespace frustum3d
