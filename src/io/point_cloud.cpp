#include "frustum3d/io/point_cloud.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "frustum3d/io/errors.hpp"
#include "frustum3d/io/files.hpp"

namespace frustum3d {
namespace {

// The files are little-endian float32; reading them by memcpy is only right on such a host.
static_assert(std::endian::native == std::endian::little, "point files are little-endian");

void CheckLayout(int floats_per_point) {
    if (floats_per_point < 3) {
        throw std::invalid_argument("point file layout needs at least x, y, z; got " +
                                    std::to_string(floats_per_point) + " floats per point");
    }
}

std::string ErrnoText() { return std::strerror(errno); }

// Closes a file descriptor on every path out of a function.
class FdGuard {
  public:
    explicit FdGuard(int fd) : fd_(fd) {}
    ~FdGuard() {
        if (fd_ >= 0) ::close(fd_);
    }
    FdGuard(const FdGuard&) = delete;
    FdGuard& operator=(const FdGuard&) = delete;

  private:
    int fd_;
};

// The size checks before anything is allocated: the limit, then whole points.
size_t CheckedPointCount(const std::string& path, size_t bytes, int floats_per_point) {
    CheckFileSize(path, bytes, kMaxPointFileBytes, "point file", "kMaxPointFileBytes");
    const size_t record = size_t(floats_per_point) * sizeof(float);
    if (bytes % record != 0) {
        throw DatasetError(path, "truncated: " + std::to_string(bytes) +
                                     " bytes is not a whole number of " + std::to_string(record) +
                                     "-byte points");
    }
    return bytes / record;
}

// Converts `count` records starting at point `first` of `total` into `points` / `intensity`.
void StorePoints(const std::string& path, const char* data, size_t count, size_t first,
                 size_t total, int floats_per_point, Points* points,
                 std::vector<float>* intensity) {
    const size_t record = size_t(floats_per_point) * sizeof(float);
    for (size_t k = 0; k < count; ++k) {
        float v[4] = {0.0f, 0.0f, 0.0f, 0.0f};
        std::memcpy(v, data + k * record, size_t(std::min(floats_per_point, 4)) * sizeof(float));
        const size_t i = first + k;
        if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) {
            points->resize(3, 0);
            if (intensity != nullptr) intensity->clear();
            throw DatasetError(path, "point " + std::to_string(i) + " of " + std::to_string(total) +
                                         " has a non-finite coordinate");
        }
        points->col(Eigen::Index(i)) << v[0], v[1], v[2];
        if (intensity != nullptr) (*intensity)[i] = floats_per_point > 3 ? v[3] : 0.0f;
    }
}

void ResizeOutputs(size_t n, Points* points, std::vector<float>* intensity) {
    points->resize(3, Eigen::Index(n));
    if (intensity != nullptr) intensity->resize(n);
}

}  // namespace

void ParseFloatPoints(const char* data, size_t bytes, int floats_per_point, const std::string& path,
                      Points* points, std::vector<float>* intensity) {
    CheckLayout(floats_per_point);
    const size_t n = CheckedPointCount(path, bytes, floats_per_point);
    ResizeOutputs(n, points, intensity);
    StorePoints(path, data, n, 0, n, floats_per_point, points, intensity);
}

void ReadFloatPointFile(const std::string& path, int floats_per_point, Points* points,
                        std::vector<float>* intensity) {
    CheckLayout(floats_per_point);
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        throw DatasetError(path, errno == ENOENT ? "point file is missing"
                                                 : "cannot open point file: " + ErrnoText());
    }
    FdGuard guard(fd);
    struct stat info {};
    if (::fstat(fd, &info) != 0) throw DatasetError(path, "cannot stat point file: " + ErrnoText());
    if (!S_ISREG(info.st_mode)) throw DatasetError(path, "point file is not a regular file");

    const size_t bytes = size_t(info.st_size);
    const size_t n = CheckedPointCount(path, bytes, floats_per_point);
    ResizeOutputs(n, points, intensity);
    // Read whole points in chunks straight into the outputs: no copy of the file is held, so the
    // memory is that of the points (16 bytes each with intensity). read() may return short
    // counts, so loop until each chunk is complete.
    const size_t record = size_t(floats_per_point) * sizeof(float);
    constexpr size_t kChunkPoints = 1 << 16;
    std::vector<char> chunk(std::min(n, kChunkPoints) * record);
    for (size_t first = 0; first < n; first += kChunkPoints) {
        const size_t count = std::min(kChunkPoints, n - first);
        size_t done = 0;
        while (done < count * record) {
            const ssize_t got = ::read(fd, chunk.data() + done, count * record - done);
            if (got < 0 && errno == EINTR) continue;
            if (got <= 0) {  // nothing half-read is left
                const std::string error = got < 0 ? ErrnoText() : "";
                ResizeOutputs(0, points, intensity);
                if (got < 0) throw DatasetError(path, "cannot read point file: " + error);
                throw DatasetError(path, "file shrank while reading: got " +
                                             std::to_string(first * record + done) + " of " +
                                             std::to_string(bytes) + " bytes");
            }
            done += size_t(got);
        }
        StorePoints(path, chunk.data(), count, first, n, floats_per_point, points, intensity);
    }
}

void WriteFloatPointFile(const std::string& path, int floats_per_point, const Points& points,
                         const std::vector<float>& intensity) {
    CheckLayout(floats_per_point);
    const size_t n = size_t(points.cols());
    if (!intensity.empty() && intensity.size() != n) {
        throw std::invalid_argument("WriteFloatPointFile(" + path +
                                    "): " + std::to_string(intensity.size()) + " intensities for " +
                                    std::to_string(n) + " points");
    }
    // Serialise into one buffer and hand it to the shared atomic writer (temp file + rename).
    std::string bytes(n * size_t(floats_per_point) * sizeof(float), '\0');
    char* dst = bytes.data();
    for (size_t i = 0; i < n; ++i, dst += size_t(floats_per_point) * sizeof(float)) {
        const float xyzi[4] = {points(0, Eigen::Index(i)), points(1, Eigen::Index(i)),
                               points(2, Eigen::Index(i)), intensity.empty() ? 0.0f : intensity[i]};
        std::memcpy(dst, xyzi, size_t(std::min(floats_per_point, 4)) * sizeof(float));
    }
    WriteFileAtomic(path, bytes);
}

}  // namespace frustum3d
