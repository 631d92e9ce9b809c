// Reading one nuScenes table: the mapping of a table file.

#include "nuscenes_json.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

namespace frustum3d::nuscenes_internal {

MappedFile::MappedFile(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return;
    struct stat info {};
    if (::fstat(fd, &info) == 0 && S_ISREG(info.st_mode) && info.st_size > 0) {
        size_ = size_t(info.st_size);
        const size_t page = size_t(::sysconf(_SC_PAGESIZE));
        mapped_ = (size_ + simdjson::SIMDJSON_PADDING + page - 1) / page * page;
        void* area = ::mmap(nullptr, mapped_, PROT_READ, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
        if (area != MAP_FAILED) {
            void* file =
                ::mmap(area, size_, PROT_READ, MAP_PRIVATE | MAP_FIXED | MAP_POPULATE, fd, 0);
            if (file == MAP_FAILED) {
                ::munmap(area, mapped_);
            } else {
                data_ = static_cast<const char*>(file);
            }
        }
    }
    ::close(fd);
}

MappedFile::~MappedFile() {
    if (data_ != nullptr) ::munmap(const_cast<char*>(data_), mapped_);
}

}  // namespace frustum3d::nuscenes_internal
