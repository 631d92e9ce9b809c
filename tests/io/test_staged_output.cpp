// Outputs that appear whole or not at all: StagedFolder (commit, abandon, refusal, stale
// leftovers), the interrupt cleanup (a forked child killed by SIGTERM) and, through the CLI, a
// long `detect` killed mid-run leaving the previous results and report intact.
//
// Labels beside unit (tests/CMakeLists.txt; gtest patterns, ':' between):
// ctest-label slow: KillMidRun.*

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "cli_support.hpp"
#include "frustum3d/io/errors.hpp"
#include "frustum3d/io/files.hpp"
#include "frustum3d/io/staged_output.hpp"
#include "io_support.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

namespace fs = std::filesystem;
using testing::ReadText;
using testing::RunCli;
using testing::WriteText;

// The names in `dir`, sorted.
std::vector<std::string> Listing(const fs::path& dir) {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(dir)) {
        names.push_back(entry.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
}

// Stages `target` holding a.txt = `text` and commits it.
void CommitFolderWith(const fs::path& target, const std::string& text) {
    StagedFolder staged(target.string());
    WriteText(fs::path(staged.path()) / "a.txt", text);
    staged.Commit();
}

TEST(StagedFolder, CommitReplacesTheTargetAsAWhole) {
    const fs::path dir = testing::ScratchDir("staged_commit");
    const fs::path target = dir / "out";
    {
        StagedFolder first(target.string());
        WriteText(fs::path(first.path()) / "a.txt", "first");
        WriteText(fs::path(first.path()) / "stale.txt", "only in the first");
        EXPECT_FALSE(fs::exists(target)) << "visible before Commit";
        first.Commit();
    }
    EXPECT_EQ(ReadText(target / "a.txt"), "first");
    {
        StagedFolder second(target.string());
        EXPECT_EQ(fs::path(second.path()).parent_path(), dir) << "the temporary is a sibling";
        WriteText(fs::path(second.path()) / "a.txt", "second");
        EXPECT_EQ(ReadText(target / "a.txt"), "first") << "the old output stays until Commit";
        second.Commit();
    }
    EXPECT_EQ(ReadText(target / "a.txt"), "second");
    EXPECT_FALSE(fs::exists(target / "stale.txt")) << "no file of the earlier run survives";
    EXPECT_TRUE(fs::exists(target / StagedFolder::kOutputMarker));
    EXPECT_EQ(Listing(dir), std::vector<std::string>{"out"}) << "no temporary left beside it";
}

TEST(StagedFolder, AbandonedWithoutCommitLeavesThePreviousOutput) {
    const fs::path dir = testing::ScratchDir("staged_abandon");
    const fs::path target = dir / "out";
    CommitFolderWith(target, "kept");
    try {
        StagedFolder failing(target.string());
        WriteText(fs::path(failing.path()) / "a.txt", "half");
        throw std::runtime_error("the run failed");
    } catch (const std::runtime_error&) {
    }
    EXPECT_EQ(ReadText(target / "a.txt"), "kept");
    EXPECT_EQ(Listing(dir), std::vector<std::string>{"out"});
    // And with no previous output, nothing at all.
    { StagedFolder never((dir / "never").string()); }
    EXPECT_FALSE(fs::exists(dir / "never"));
    EXPECT_EQ(Listing(dir), std::vector<std::string>{"out"});
}

TEST(StagedFolder, RefusesWhatItMustNotReplace) {
    const fs::path dir = testing::ScratchDir("staged_refuse");
    WriteText(dir / "file", "x");
    EXPECT_NE(testing::DatasetErrorOf([&] {
                  StagedFolder s((dir / "file").string());
              }).find("exists and is not a folder"),
              std::string::npos);
    // A user's folder (not written by frustum3d) is never replaced.
    fs::create_directories(dir / "home");
    WriteText(dir / "home" / "thesis.tex", "precious");
    const std::string message =
        testing::DatasetErrorOf([&] { StagedFolder s((dir / "home").string()); });
    EXPECT_NE(message.find((dir / "home").string()), std::string::npos) << message;
    EXPECT_NE(message.find("was not written by frustum3d"), std::string::npos) << message;
    EXPECT_EQ(ReadText(dir / "home" / "thesis.tex"), "precious");
    EXPECT_NE(testing::DatasetErrorOf([&] { StagedFolder s("."); }).find("name a new folder"),
              std::string::npos);
    // An empty folder is fine, and "out/" names the folder "out".
    fs::create_directories(dir / "empty");
    {
        StagedFolder s((dir / "empty").string() + "/");
        EXPECT_EQ(s.target(), (dir / "empty").string());
        WriteText(fs::path(s.path()) / "a.txt", "a");
        s.Commit();
    }
    EXPECT_EQ(ReadText(dir / "empty" / "a.txt"), "a");
}

TEST(StagedFolder, RemovesWhatAKilledRunLeft) {
    const fs::path dir = testing::ScratchDir("staged_stale");
    // A child that exits at once gives a PID that no longer runs.
    const pid_t gone = fork();
    if (gone == 0) _exit(0);
    ASSERT_GT(gone, 0);
    waitpid(gone, nullptr, 0);
    const fs::path dead = dir / (".out.partial-" + std::to_string(gone));
    const fs::path dead_old = dir / (".out.old-" + std::to_string(gone));
    const fs::path alive = dir / (".out.partial-" + std::to_string(getppid()));
    const fs::path other = dir / (".other.partial-" + std::to_string(gone));
    for (const fs::path& p : {dead, dead_old, alive, other}) {
        fs::create_directories(p / "sub");
        WriteText(p / "sub" / "x", "x");
    }
    {
        StagedFolder s((dir / "out").string());
        s.Commit();
    }
    EXPECT_FALSE(fs::exists(dead));
    EXPECT_FALSE(fs::exists(dead_old));
    EXPECT_TRUE(fs::exists(alive)) << "a running process's folder is not touched";
    EXPECT_TRUE(fs::exists(other)) << "another target's folder is not touched";
}

// Forks a child that stages `target` with `files` files in nested folders, also registers a
// half-written temporary file, then dies of SIGTERM. Returns the child's wait status.
int StageThenDieOfSigterm(const fs::path& target, int files, const fs::path& temp_file) {
    const pid_t child = fork();
    if (child == 0) {
        InstallInterruptCleanup();
        StagedFolder staged(target.string());
        for (int i = 0; i < files; ++i) {
            const fs::path sub = fs::path(staged.path()) / std::to_string(i % 3) / "e";
            fs::create_directories(sub);
            std::string name = std::to_string(i);
            name.append(40, 'x');  // long names: more than one getdents64 read
            WriteText(sub / name, "x");
        }
        WriteText(temp_file, "half-written");
        detail::RegisterTemporary(temp_file.string());
        ::raise(SIGTERM);
        _exit(3);  // not reached: the handler ends the process with the signal
    }
    int status = 0;
    waitpid(child, &status, 0);
    return status;
}

TEST(InterruptCleanup, SigtermRemovesTheTemporariesAndKeepsThePreviousOutput) {
    const fs::path dir = testing::ScratchDir("staged_sigterm");
    const fs::path target = dir / "out";
    CommitFolderWith(target, "previous");
    // 400 files: more directory entries than one 4 KiB getdents64 read returns.
    const int status = StageThenDieOfSigterm(target, 400, dir / ".out.json.tmp-1-0");
    ASSERT_TRUE(WIFSIGNALED(status)) << "status " << status;
    EXPECT_EQ(WTERMSIG(status), SIGTERM);
    EXPECT_EQ(ReadText(target / "a.txt"), "previous");
    EXPECT_EQ(Listing(dir), std::vector<std::string>{"out"}) << "temporaries removed";
}

TEST(WriteFileAtomic, LeavesNoTemporaryBeside) {
    const fs::path dir = testing::ScratchDir("atomic_file");
    WriteFileAtomic((dir / "a.json").string(), "1");
    WriteFileAtomic((dir / "a.json").string(), "2");
    EXPECT_EQ(ReadText(dir / "a.json"), "2");
    EXPECT_EQ(Listing(dir), std::vector<std::string>{"a.json"});
}

// ----------------------------------------------------------------- a long detect killed mid-run

// Starts `frustum3d ARGUMENTS` (through the shell's exec, so the PID is the CLI's).
pid_t StartCli(const std::string& arguments, const fs::path& log) {
    const std::string command = "exec " + std::string(FRUSTUM3D_BINARY_DIR) + "/frustum3d " +
                                arguments + " >" + log.string() + " 2>&1";
    const pid_t child = fork();
    if (child == 0) {
        execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
        _exit(127);
    }
    return child;
}

// Waits until `path` exists or the process `pid` ends; true when it exists.
bool WaitForPathWhileRunning(const fs::path& path, pid_t pid) {
    for (;;) {
        if (fs::exists(path)) return true;
        int status = 0;
        if (waitpid(pid, &status, WNOHANG) == pid) return false;
        std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
}

TEST(KillMidRun, DetectKeepsThePreviousResultsAndReport) {
    const fs::path dir = testing::ScratchDir("kill_detect");
    const fs::path data = dir / "data";
    ASSERT_EQ(RunCli("synth --out " + data.string() + " --scenes 3 --samples-per-scene 4 --seed 2")
                  .exit_code,
              0);
    const std::string dataset =
        "--dataset nuscenes --dataroot " + data.string() + " --version v1.0-synth --classes car ";
    const fs::path model = dir / "model.json";
    ASSERT_EQ(RunCli("train " + dataset + "--out " + model.string()).exit_code, 0);
    const fs::path results = dir / "results.json", report = dir / "report";
    const std::string detect = "detect " + dataset + "--model " + model.string() + " --out " +
                               results.string() + " --report " + report.string();
    const testing::CliRun first = RunCli(detect);
    ASSERT_EQ(first.exit_code, 0) << first.output;
    const std::string results_before = ReadText(results);
    const std::string index_before = ReadText(report / "index.html");
    ASSERT_FALSE(index_before.empty());
    std::vector<std::string> listing_before = Listing(report);

    for (const int signal_number : {SIGTERM, SIGKILL}) {
        SCOPED_TRACE(signal_number == SIGTERM ? "SIGTERM" : "SIGKILL");
        const pid_t pid = StartCli(detect, dir / "log.txt");
        ASSERT_GT(pid, 0);
        // Kill it while the new report is half built.
        const fs::path partial = dir / (".report.partial-" + std::to_string(pid));
        ASSERT_TRUE(WaitForPathWhileRunning(partial, pid))
            << "the run ended before its report was staged:\n"
            << ReadText(dir / "log.txt");
        ::kill(pid, signal_number);
        int status = 0;
        waitpid(pid, &status, 0);
        ASSERT_TRUE(WIFSIGNALED(status)) << ReadText(dir / "log.txt");
        EXPECT_EQ(WTERMSIG(status), signal_number);
        // The previous outputs are intact; the results of this run were complete before the
        // report began, so the results file is whole either way.
        EXPECT_EQ(ReadText(report / "index.html"), index_before);
        EXPECT_EQ(Listing(report), listing_before);
        EXPECT_EQ(ReadText(results).size(), results_before.size());
        // SIGTERM cleans up at once; after SIGKILL the hidden folder waits for the next run.
        EXPECT_EQ(fs::exists(partial), signal_number == SIGKILL);
    }
    const testing::CliRun again = RunCli(detect);
    ASSERT_EQ(again.exit_code, 0) << again.output;
    for (const std::string& name : Listing(dir)) {
        EXPECT_EQ(name.find(".partial-"), std::string::npos) << name << " survived the next run";
    }
    EXPECT_EQ(Listing(report), listing_before);
}

}  // namespace
}  // namespace frustum3d
