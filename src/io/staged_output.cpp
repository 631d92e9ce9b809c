#include "frustum3d/io/staged_output.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <system_error>

#include "frustum3d/io/errors.hpp"
#include "frustum3d/io/files.hpp"

namespace frustum3d {
namespace {

namespace fs = std::filesystem;

// ---- the registry of temporaries the interrupt handler removes ------------------------------

constexpr int kSlots = 64;
enum SlotState : int { kFree = 0, kFilling = 1, kActive = 2 };

struct Slot {
    std::atomic<int> state{kFree};
    char path[PATH_MAX] = {};
};

std::array<Slot, kSlots>& Slots() {
    static std::array<Slot, kSlots> slots;
    return slots;
}

// The layout of the records getdents64 returns (glibc does not declare it).
struct LinuxDirent64 {
    uint64_t inode;
    int64_t offset;
    unsigned short record_length;
    unsigned char type;
    char name[1];
};

bool IsDotOrDotDot(const char* name) {
    return name[0] == '.' && (name[1] == '\0' || (name[1] == '.' && name[2] == '\0'));
}

// Removes `name` under the folder `parent_fd`, recursively, with system calls only (no malloc,
// no locks): safe inside a signal handler. Re-reads a folder until a pass finds nothing to remove,
// since removing entries while reading may skip some.
void RemoveTreeAt(int parent_fd, const char* name, int depth) {
    if (unlinkat(parent_fd, name, 0) == 0 || errno == ENOENT || depth > 16) return;
    const int fd = openat(parent_fd, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) return;
    alignas(8) char buffer[4096];
    for (bool removed = true; removed;) {
        removed = false;
        lseek(fd, 0, SEEK_SET);
        for (long n; (n = syscall(SYS_getdents64, fd, buffer, sizeof buffer)) > 0;) {
            for (long at = 0; at < n;) {
                const auto* entry = reinterpret_cast<const LinuxDirent64*>(buffer + at);
                at += entry->record_length;
                if (IsDotOrDotDot(entry->name)) continue;
                RemoveTreeAt(fd, entry->name, depth + 1);
                removed = true;
            }
        }
    }
    close(fd);
    unlinkat(parent_fd, name, AT_REMOVEDIR);
}

extern "C" void RemoveTemporariesAndDie(int signal_number) {
    for (Slot& slot : Slots()) {
        if (slot.state.load() == kActive) RemoveTreeAt(AT_FDCWD, slot.path, 0);
    }
    // Die of the same signal, so the parent sees what happened.
    ::signal(signal_number, SIG_DFL);
    ::raise(signal_number);
}

// ---- stale temporaries --------------------------------------------------------------------

std::string PartialPrefix(const fs::path& target) {
    return detail::HiddenName(target, ".partial-");
}
std::string OldPrefix(const fs::path& target) { return detail::HiddenName(target, ".old-"); }

// The PID in `name` after `prefix`, or 0 when `name` is not PREFIX + PID.
long PidAfter(const std::string& name, const std::string& prefix) {
    if (name.compare(0, prefix.size(), prefix) != 0) return 0;
    char* rest = nullptr;
    const long pid = std::strtol(name.c_str() + prefix.size(), &rest, 10);
    return *rest == '\0' ? pid : 0;
}

// Removes the `.NAME.partial-PID` and `.NAME.old-PID` folders beside `target` that a killed run
// left (their process no longer runs).
void RemoveStalePartials(const fs::path& target) {
    const fs::path parent = target.parent_path().empty() ? fs::path(".") : target.parent_path();
    std::error_code ec;
    for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        const long pid =
            std::max(PidAfter(name, PartialPrefix(target)), PidAfter(name, OldPrefix(target)));
        if (pid <= 0) continue;
        if (::kill(pid_t(pid), 0) != 0 && errno == ESRCH) {
            std::error_code remove_ec;
            fs::remove_all(it->path(), remove_ec);
        }
    }
}

// ---- staged folders being built (temp -> target), for error messages ----------------------

std::mutex& StagedMutex() {
    static std::mutex mutex;
    return mutex;
}
std::map<std::string, std::string>& StagedTargets() {
    static std::map<std::string, std::string> targets;
    return targets;
}

void ForgetStaged(const std::string& temp) {
    const std::lock_guard<std::mutex> lock(StagedMutex());
    StagedTargets().erase(temp);
}

// ---- output locks held by this process --------------------------------------------------------

struct HeldLock {
    int fd = -1;
    int count = 0;
    int slot = -1;  // the interrupt cleanup removes the lock file too
};
std::mutex& LockMutex() {
    static std::mutex mutex;
    return mutex;
}
std::map<std::string, HeldLock>& HeldLocks() {
    static std::map<std::string, HeldLock> locks;
    return locks;
}

// The PID a lock file names (its holder wrote it), or "unknown".
std::string HolderOf(int fd) {
    char buffer[32] = {};
    const ssize_t n = ::pread(fd, buffer, sizeof buffer - 1, 0);
    if (n <= 0) return "unknown";
    buffer[n] = '\0';
    return std::string(buffer, std::strcspn(buffer, "\n"));
}

// Opens and locks `lock` for `target`; returns the descriptor. Retries when the file it locked was
// removed by its previous holder meanwhile (the lock would then guard nothing).
int AcquireLockFile(const std::string& target, const std::string& lock) {
    for (int attempt = 0;; ++attempt) {
        const int fd = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
        if (fd < 0) {
            throw DatasetError(target, "cannot create the lock file " + lock + ": " +
                                           std::strerror(errno) + " (is the folder writable?)");
        }
        if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
            const int error = errno;
            const std::string holder = HolderOf(fd);
            ::close(fd);
            if (error == EWOULDBLOCK) {
                throw DatasetError(target, "is being written by another frustum3d run (pid " +
                                               holder + ", lock file " + lock +
                                               "): wait for it to finish or choose another output");
            }
            throw DatasetError(target, "cannot lock " + lock + ": " + std::strerror(error));
        }
        struct stat locked = {}, named = {};
        if (::fstat(fd, &locked) == 0 && ::stat(lock.c_str(), &named) == 0 &&
            locked.st_ino == named.st_ino && locked.st_dev == named.st_dev) {
            const std::string pid = std::to_string(::getpid()) + "\n";
            if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, pid.data(), pid.size(), 0) < 0) {
                // The PID is only for the other run's message; the lock holds without it.
            }
            return fd;
        }
        ::close(fd);
        if (attempt == 100) throw DatasetError(target, "cannot lock " + lock + ": keeps changing");
    }
}

}  // namespace

namespace detail {

std::string OutputName(const std::string& path) {
    const std::lock_guard<std::mutex> lock(StagedMutex());
    for (const auto& [temp, target] : StagedTargets()) {
        if (path.size() > temp.size() && path.compare(0, temp.size(), temp) == 0 &&
            path[temp.size()] == '/') {
            return target + path.substr(temp.size()) + " (being written as " + path + ")";
        }
    }
    return path;
}

std::string HiddenName(const std::filesystem::path& target, const std::string& suffix) {
    std::string name = target.filename().string();
    name.insert(name.begin(), '.');  // not "." + name: GCC 12 misreads that as overlapping
    name += suffix;
    return name;
}

int RegisterTemporary(const std::string& path) {
    if (path.size() >= PATH_MAX) return -1;
    std::string absolute = path;
    std::error_code ec;
    if (const fs::path a = fs::absolute(path, ec); !ec) absolute = a.string();
    if (absolute.size() >= PATH_MAX) return -1;
    for (int i = 0; i < kSlots; ++i) {
        Slot& slot = Slots()[size_t(i)];
        int expected = kFree;
        if (!slot.state.compare_exchange_strong(expected, kFilling)) continue;
        std::memcpy(slot.path, absolute.c_str(), absolute.size() + 1);
        slot.state.store(kActive);
        return i;
    }
    return -1;
}

void UnregisterTemporary(int slot) {
    if (slot >= 0 && slot < kSlots) Slots()[size_t(slot)].state.store(kFree);
}

}  // namespace detail

OutputLock::OutputLock(const std::string& target) {
    fs::path t = fs::path(target).lexically_normal();
    if (t.filename().empty()) t = t.parent_path();  // "out/" names the folder "out"
    const fs::path parent = t.parent_path().empty() ? fs::path(".") : t.parent_path();
    std::error_code ec;
    fs::create_directories(parent, ec);
    if (ec) throw DatasetError(target, "cannot create its parent folder: " + ec.message());
    const fs::path lock =
        fs::absolute(parent, ec).lexically_normal() / detail::HiddenName(t, ".lock");
    key_ = lock.string();
    const std::lock_guard<std::mutex> guard(LockMutex());
    HeldLock& held = HeldLocks()[key_];
    if (held.count > 0) {
        ++held.count;
        return;
    }
    try {
        held.fd = AcquireLockFile(target, key_);
    } catch (...) {
        HeldLocks().erase(key_);
        throw;
    }
    held.slot = detail::RegisterTemporary(key_);
    held.count = 1;
}

OutputLock::~OutputLock() {
    const std::lock_guard<std::mutex> guard(LockMutex());
    const auto it = HeldLocks().find(key_);
    if (it == HeldLocks().end() || --it->second.count > 0) return;
    // Removed while still locked: a run that opened it meanwhile finds it gone and retries.
    ::unlink(key_.c_str());
    ::close(it->second.fd);
    detail::UnregisterTemporary(it->second.slot);
    HeldLocks().erase(it);
}

StagedFolder::StagedFolder(std::string target) : target_(std::move(target)) {
    fs::path t = fs::path(target_).lexically_normal();
    if (t.filename().empty()) t = t.parent_path();  // "out/" names the folder "out"
    if (t.empty() || t.filename() == "." || t.filename() == "..") {
        throw DatasetError(target_, "cannot be replaced as an output folder: name a new folder");
    }
    target_ = t.string();
    lock_ = std::make_unique<OutputLock>(target_);  // a second run on this target stops here
    std::error_code ec;
    if (fs::exists(t, ec)) {
        if (!fs::is_directory(t, ec)) throw DatasetError(target_, "exists and is not a folder");
        // Never replace a folder frustum3d did not write (a home folder given as --out).
        if (!fs::is_empty(t, ec) && !fs::exists(t / StagedFolder::kOutputMarker, ec)) {
            throw DatasetError(target_,
                               "exists, is not empty and was not written by frustum3d (no " +
                                   std::string(StagedFolder::kOutputMarker) +
                                   "): remove it or choose another output folder");
        }
    }
    if (t.has_parent_path()) {
        fs::create_directories(t.parent_path(), ec);
        if (ec) throw DatasetError(target_, "cannot create its parent folder: " + ec.message());
    }
    RemoveStalePartials(t);
    temp_ = (t.parent_path() / (PartialPrefix(t) + std::to_string(::getpid()))).string();
    // Registered before it exists: a signal between the folder's creation and its registration
    // would leave it behind (SIGTERM right after the folder appears, KillMidRun.*).
    slot_ = detail::RegisterTemporary(temp_);
    auto fail = [&](const std::string& path, const std::string& message) {
        fs::remove_all(temp_, ec);
        detail::UnregisterTemporary(slot_);
        throw DatasetError(path, message);
    };
    fs::remove_all(temp_, ec);
    fs::create_directory(temp_, ec);
    if (ec) fail(target_, "cannot create the folder " + temp_ + ": " + ec.message());
    {
        const std::lock_guard<std::mutex> lock(StagedMutex());
        StagedTargets()[temp_] = target_;
    }
    try {
        WriteFileAtomic((fs::path(temp_) / StagedFolder::kOutputMarker).string(),
                        "Written by frustum3d, which replaces this folder as a whole when it "
                        "writes it again.\n");
    } catch (const DatasetError& e) {
        ForgetStaged(temp_);
        fail(target_, std::string("cannot start the output: ") + e.what());
    }
}

StagedFolder::~StagedFolder() {
    ForgetStaged(temp_);
    if (!committed_) {
        std::error_code ec;
        fs::remove_all(temp_, ec);
    }
    detail::UnregisterTemporary(slot_);
}

void StagedFolder::Commit() {
    const fs::path target(target_);
    const fs::path old = target.parent_path() / (OldPrefix(target) + std::to_string(::getpid()));
    std::error_code ec;
    fs::remove_all(old, ec);
    ec.clear();
    const bool had = fs::exists(target, ec);
    if (had) fs::rename(target, old, ec);
    if (!ec) fs::rename(temp_, target, ec);
    if (ec) {
        std::error_code restore_ec;
        if (had && !fs::exists(target, restore_ec)) fs::rename(old, target, restore_ec);
        throw DatasetError(target_, "cannot move the finished folder into place: " + ec.message());
    }
    committed_ = true;
    if (had) fs::remove_all(old, ec);
}

void InstallInterruptCleanup() {
    struct sigaction action = {};
    action.sa_handler = RemoveTemporariesAndDie;
    sigemptyset(&action.sa_mask);
    for (const int signal_number : {SIGINT, SIGTERM, SIGHUP}) {
        ::sigaction(signal_number, &action, nullptr);
    }
    // Past a file-size limit a write then fails with EFBIG, which the writers report.
    ::signal(SIGXFSZ, SIG_IGN);
}

}  // namespace frustum3d
