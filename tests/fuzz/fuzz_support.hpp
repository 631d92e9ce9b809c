#pragma once
// What the libFuzzer harnesses share: the accepted outcome of a parse (success or the project's
// DatasetError; anything else escapes and libFuzzer reports it as a crash), a RAM-backed scratch
// folder for the parsers that read a folder, and the seeds a folder harness writes of its base.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include "frustum3d/io/errors.hpp"

namespace frustum3d::fuzz {

/// Runs `parse`; a DatasetError (a refused input, named by file) is a clean outcome.
template <class Fn>
void Parse(Fn&& parse) {
    try {
        parse();
    } catch (const DatasetError&) {
    }
}

/// The input as text.
inline std::string Text(const uint8_t* data, size_t size) {
    return std::string(reinterpret_cast<const char*>(data), size);
}

/// A folder under /dev/shm (RAM) for this process, removed at exit.
inline const std::filesystem::path& ScratchDir() {
    static const std::filesystem::path dir = [] {
        std::filesystem::path shm = "/dev/shm";
        if (!std::filesystem::is_directory(shm)) shm = std::filesystem::temp_directory_path();
        std::filesystem::path made = shm / ("frustum3d-fuzz-" + std::to_string(::getpid()));
        std::filesystem::remove_all(made);
        std::filesystem::create_directories(made);
        std::atexit([] {
            std::error_code ec;
            std::filesystem::remove_all(ScratchDir(), ec);
        });
        return made;
    }();
    return dir;
}

inline void WriteBytes(const std::filesystem::path& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), std::streamsize(bytes.size()));
}

inline std::string ReadBytes(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// A valid folder whose files are fuzzed one at a time: the input's first byte picks the file (its
/// low 7 bits modulo the count; the high bit is the harness's), the rest replaces its content; the
/// previous input's file is restored first.
class FuzzedFolder {
  public:
    /// `root` holds the valid copy; `files` are relative to it.
    FuzzedFolder(std::filesystem::path root, std::vector<std::string> files)
        : root_(std::move(root)), files_(std::move(files)) {
        for (const std::string& file : files_) original_.push_back(ReadBytes(root_ / file));
        // FRUSTUM3D_FUZZ_WRITE_SEEDS=DIR: one seed per file (its selector byte and content), so
        // that ./build.sh fuzz starts from the valid folder.
        if (const char* seeds = std::getenv("FRUSTUM3D_FUZZ_WRITE_SEEDS"); seeds != nullptr) {
            std::filesystem::create_directories(seeds);
            for (size_t i = 0; i < files_.size(); ++i) {
                WriteBytes(std::filesystem::path(seeds) / ("base-" + std::to_string(i)),
                           std::string(1, char(i)) + original_[i]);
            }
        }
    }

    /// Writes the input into its file; returns false for an empty input.
    bool Apply(const uint8_t* data, size_t size) {
        if (changed_ < files_.size()) WriteBytes(root_ / files_[changed_], original_[changed_]);
        changed_ = files_.size();
        if (size == 0) return false;
        changed_ = size_t(data[0] & 0x7F) % files_.size();
        WriteBytes(root_ / files_[changed_], Text(data + 1, size - 1));
        return true;
    }

    const std::filesystem::path& root() const { return root_; }

  private:
    std::filesystem::path root_;
    std::vector<std::string> files_;
    std::vector<std::string> original_;
    size_t changed_ = SIZE_MAX;
};

}  // namespace frustum3d::fuzz
