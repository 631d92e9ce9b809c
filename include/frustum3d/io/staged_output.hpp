#pragma once
// Outputs that appear whole or not at all: a folder is built under a hidden temporary name beside
// its target and swapped into place once complete; an interrupted run leaves the previous output.

#include <filesystem>
#include <memory>
#include <string>

namespace frustum3d {

/// A folder output built under a hidden temporary name, `.NAME.partial-PID`, in the target's
/// parent folder (so the final rename never crosses file systems).
///
/// - Commit() replaces `target` with the finished folder; a previous `target` is removed only
///   once the new one is in place.
/// - Destroyed without Commit() (an exception), the temporary folder is removed and `target` is
///   left as it was.
/// - Interrupted by SIGINT, SIGTERM or SIGHUP in a program that called
///   InstallInterruptCleanup(), the temporary folder is removed before the program dies.
/// - After a SIGKILL the hidden folder stays; the next StagedFolder for the same target removes
///   it (and any other whose process is gone).
///
/// - While it is being built it holds an OutputLock on `target`: a second process building the same
///   target fails at once instead of mixing its files into it.
///
/// Throws DatasetError naming `target` when it is a file, a non-empty folder that frustum3d did not
/// write (it holds no kOutputMarker), when a folder cannot be made, or when another process holds
/// the target's OutputLock.
class OutputLock;

class StagedFolder {
  public:
    /// The file a staged folder holds so that a later run knows it may replace the folder: an
    /// existing non-empty target without it is refused.
    static constexpr const char* kOutputMarker = ".frustum3d-output";

    explicit StagedFolder(std::string target);
    ~StagedFolder();
    StagedFolder(const StagedFolder&) = delete;
    StagedFolder& operator=(const StagedFolder&) = delete;

    /// Where the output is written until Commit().
    const std::string& path() const { return temp_; }
    const std::string& target() const { return target_; }

    /// Moves the finished folder into place. Throws DatasetError when it cannot.
    void Commit();

  private:
    std::string target_;
    std::string temp_;
    std::unique_ptr<OutputLock> lock_;
    int slot_ = -1;  // the interrupt-cleanup registration
    bool committed_ = false;
};

/// An exclusive claim on an output path for as long as the object lives, so that two runs writing
/// the same output cannot both go on: the second fails at once with a DatasetError naming the path
/// and the holder's PID ("is being written by another frustum3d run"). The lock is flock(2) on a
/// hidden file `.NAME.lock` beside the target (its parent folder is made when missing); the kernel
/// releases it when its holder exits in any way, even SIGKILL, so a lock is never stale: a lock
/// file left by a killed run is simply taken over by the next. Released, the lock file is removed.
/// Re-entrant within a process (the CLI locks `--out`, its StagedFolder locks it again).
/// Throws DatasetError naming `target` when the lock file cannot be made (an unwritable folder).
class OutputLock {
  public:
    explicit OutputLock(const std::string& target);
    ~OutputLock();
    OutputLock(const OutputLock&) = delete;
    OutputLock& operator=(const OutputLock&) = delete;

    /// The lock file.
    const std::string& path() const { return key_; }

  private:
    std::string key_;  // the lock file's absolute path
};

/// Installs handlers for SIGINT, SIGTERM and SIGHUP that remove every temporary file and folder
/// still being written (WriteFileAtomic's and StagedFolder's), then let the signal end the program
/// as it would have. The removal uses only async-signal-safe system calls. Also ignores SIGXFSZ,
/// so that a write past a file-size limit (ulimit -f) fails with EFBIG and the writer reports it
/// (naming the file) instead of the process dying mid-write.
void InstallInterruptCleanup();

namespace detail {
/// "." + target's file name + suffix: the hidden sibling names of temporaries.
std::string HiddenName(const std::filesystem::path& target, const std::string& suffix);
/// Registers `path` for removal by the interrupt handler; returns a slot for Unregister (or -1
/// when every slot is in use: the path is then simply not cleaned on interrupt).
int RegisterTemporary(const std::string& path);
void UnregisterTemporary(int slot);
/// `path` as the user knows it: a path inside a StagedFolder being built is named by its final
/// place, "TARGET/FILE (being written as TEMP/FILE)"; any other path as it is.
std::string OutputName(const std::string& path);
}  // namespace detail

}  // namespace frustum3d
