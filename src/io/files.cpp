#include "frustum3d/io/files.hpp"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "frustum3d/io/errors.hpp"
#include "frustum3d/io/staged_output.hpp"

namespace frustum3d {

void WriteFileAtomic(const std::string& path, const std::string& content) {
    namespace fs = std::filesystem;
    const fs::path target(path);
    std::error_code ec;
    if (target.has_parent_path()) {
        fs::create_directories(target.parent_path(), ec);
        if (ec) throw DatasetError(path, "cannot create folder: " + ec.message());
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
    {
        std::ofstream out(temp, std::ios::binary | std::ios::trunc);
        if (!out) throw DatasetError(path, std::string("cannot write: ") + std::strerror(errno));
        out.write(content.data(), std::streamsize(content.size()));
        out.flush();
        if (!out) {
            fs::remove(temp, ec);
            throw DatasetError(path, "write failed (disk full?)");
        }
    }
    fs::rename(temp, target, ec);
    if (ec) {
        fs::remove(temp, ec);
        throw DatasetError(path, "cannot move the finished file into place: " + ec.message());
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
