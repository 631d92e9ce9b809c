#include "frustum3d/io/files.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string_view>
#include <system_error>

#include "frustum3d/io/errors.hpp"
#include "frustum3d/io/staged_output.hpp"

namespace frustum3d {

namespace {

// Writes `parts` to the new file `temp` with write(2), checking every call and close(2): a full
// disk (ENOSPC), a file-size limit (EFBIG, SIGXFSZ ignored) or an I/O error is an error naming
// `path` and the system's reason. On failure `temp` is removed.
void WriteNewFile(const std::string& path, const std::string& temp,
                  std::initializer_list<std::string_view> parts) {
    const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0) {
        throw DatasetError(detail::OutputName(path),
                           std::string("cannot write: ") + std::strerror(errno));
    }
    int error = 0;
    for (const std::string_view part : parts) {
        for (size_t done = 0; done < part.size() && error == 0;) {
            const ssize_t n = ::write(fd, part.data() + done, part.size() - done);
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0) error = n < 0 ? errno : ENOSPC;
            if (n > 0) done += size_t(n);
        }
    }
    if (::close(fd) != 0 && error == 0) error = errno;
    if (error != 0) {
        ::unlink(temp.c_str());
        throw DatasetError(detail::OutputName(path), std::string("write failed: ") +
                                                         std::strerror(error) +
                                                         " (nothing was written under this name)");
    }
}

}  // namespace

void WriteFileAtomic(const std::string& path, const std::string& content) {
    WriteFileAtomic(path, {std::string_view(content)});
}

void WriteFileAtomic(const std::string& path, std::initializer_list<std::string_view> parts) {
    namespace fs = std::filesystem;
    const fs::path target(path);
    std::error_code ec;
    if (target.has_parent_path()) {
        fs::create_directories(target.parent_path(), ec);
        if (ec) {
            throw DatasetError(detail::OutputName(path), "cannot create folder: " + ec.message());
        }
    }
    // A per-process, per-call name keeps concurrent writers from clobbering each other's temp.
    static std::atomic<unsigned> counter{0};
    // Hidden, so a listing of the folder never shows it; removed on SIGINT / SIGTERM / SIGHUP.
    const fs::path temp =
        target.parent_path() / detail::HiddenName(target, ".tmp-" + std::to_string(::getpid()) +
                                                              "-" + std::to_string(counter++));
    struct Registration {
        int slot;
        ~Registration() { detail::UnregisterTemporary(slot); }
    } registration{detail::RegisterTemporary(temp.string())};
    WriteNewFile(path, temp.string(), parts);
    fs::rename(temp, target, ec);
    if (ec) {
        fs::remove(temp, ec);
        throw DatasetError(detail::OutputName(path),
                           "cannot move the finished file into place: " + ec.message());
    }
}

void CheckFileSize(const std::string& path, size_t bytes, size_t max_bytes, const char* what,
                   const char* limit_name) {
    if (bytes <= max_bytes) return;
    throw DatasetError(path, std::string(what) + " of " + std::to_string(bytes) +
                                 " bytes is larger than the limit of " +
                                 std::to_string(max_bytes >> 20) + " MiB (" + limit_name + ")");
}

std::string ReadFile(const std::string& path, size_t max_bytes, const char* limit_name) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        throw DatasetError(path,
                           std::filesystem::exists(path) ? "cannot be read" : "file not found");
    }
    std::error_code ec;
    if (std::filesystem::is_regular_file(path, ec)) {
        const auto bytes = std::filesystem::file_size(path, ec);
        if (!ec) CheckFileSize(path, size_t(bytes), max_bytes, "file", limit_name);
    }
    std::ostringstream buffer;
    buffer << in.rdbuf();
    if (in.bad()) throw DatasetError(path, "read error");
    return buffer.str();
}

}  // namespace frustum3d
