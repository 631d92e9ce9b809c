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

}  // namespace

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
    const size_t record = size_t(floats_per_point) * sizeof(float);
    if (bytes % record != 0) {
        throw DatasetError(path, "truncated: " + std::to_string(bytes) +
                                     " bytes is not a whole number of " + std::to_string(record) +
                                     "-byte points");
    }
    const size_t n = bytes / record;

    // One bulk read into a flat buffer; read() may return short counts, so loop until done.
    std::vector<float> raw(n * size_t(floats_per_point));
    char* dst = reinterpret_cast<char*>(raw.data());
    size_t done = 0;
    while (done < bytes) {
        const ssize_t got = ::read(fd, dst + done, bytes - done);
        if (got < 0) {
            if (errno == EINTR) continue;
            throw DatasetError(path, "cannot read point file: " + ErrnoText());
        }
        if (got == 0) {
            throw DatasetError(path, "file shrank while reading: got " + std::to_string(done) +
                                         " of " + std::to_string(bytes) + " bytes");
        }
        done += size_t(got);
    }

    points->resize(3, Eigen::Index(n));
    if (intensity != nullptr) intensity->resize(n);
    const float* src = raw.data();
    for (size_t i = 0; i < n; ++i, src += floats_per_point) {
        if (!std::isfinite(src[0]) || !std::isfinite(src[1]) || !std::isfinite(src[2])) {
            points->resize(3, 0);
            if (intensity != nullptr) intensity->clear();
            throw DatasetError(path, "point " + std::to_string(i) + " of " + std::to_string(n) +
                                         " has a non-finite coordinate");
        }
        points->col(Eigen::Index(i)) << src[0], src[1], src[2];
        if (intensity != nullptr) (*intensity)[i] = floats_per_point > 3 ? src[3] : 0.0f;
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
