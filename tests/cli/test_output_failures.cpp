// Resources running out while the CLI writes (docs/RELIABILITY.md): a file-size limit (ulimit -f
// in the child's shell; the CLI ignores SIGXFSZ, so its writes fail with EFBIG), a full disk (a
// small tmpfs, when this test may mount one), an output folder that is not writable, and two runs
// writing the same --out at once. Each failing run must exit 1 with a message naming the output,
// leave nothing under the final name or hidden beside it, and leave the previous output intact.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "frustum3d/io/staged_output.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

namespace fs = std::filesystem;
using testing::CliRun;
using testing::ReadText;
using testing::RunCli;
using testing::WriteText;

bool Has(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

/// Runs `frustum3d ARGUMENTS` in a shell after its command `prefix` (e.g. "ulimit -f 2;").
CliRun RunCliAfter(const std::string& prefix, const std::string& arguments) {
    const fs::path log = fs::path(FRUSTUM3D_BINARY_DIR) / "test_scratch" /
                         ("run_after_" + std::to_string(::getpid()) + ".log");
    const int status = std::system((prefix + " exec " + std::string(FRUSTUM3D_BINARY_DIR) +
                                    "/frustum3d " + arguments + " >" + log.string() + " 2>&1")
                                       .c_str());
    CliRun run;
    run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    run.output = ReadText(log);
    fs::remove(log);
    return run;
}

/// Every file under `path` (or `path` itself) by relative name, with its bytes.
std::map<std::string, std::string> Snapshot(const fs::path& path) {
    std::map<std::string, std::string> files;
    if (fs::is_regular_file(path)) {
        files[""] = ReadText(path);
        return files;
    }
    if (!fs::is_directory(path)) return files;
    for (const auto& entry : fs::recursive_directory_iterator(path)) {
        if (entry.is_regular_file()) {
            files[fs::relative(entry.path(), path).string()] = ReadText(entry.path());
        }
    }
    return files;
}

/// The hidden temporaries, lock files and old copies frustum3d makes beside `target`.
std::vector<std::string> Leftovers(const fs::path& target) {
    std::vector<std::string> found;
    const std::string prefix = "." + target.filename().string() + ".";
    for (const auto& entry : fs::directory_iterator(target.parent_path())) {
        const std::string name = entry.path().filename().string();
        if (name.compare(0, prefix.size(), prefix) == 0) found.push_back(name);
    }
    return found;
}

/// The run failed with status 1 naming `target` and `reason`, and left `target` as `before` with
/// nothing hidden beside it.
void ExpectCleanFailure(const CliRun& run, const fs::path& target, const std::string& reason,
                        const std::map<std::string, std::string>& before) {
    EXPECT_EQ(run.exit_code, 1) << run.output;
    EXPECT_TRUE(Has(run.output, "frustum3d: error: ")) << run.output;
    EXPECT_TRUE(Has(run.output, target.string())) << "the error does not name " << target << ":\n"
                                                  << run.output;
    EXPECT_TRUE(Has(run.output, reason)) << "the error does not say '" << reason << "':\n"
                                         << run.output;
    EXPECT_TRUE(Snapshot(target) == before) << target << " changed";
    EXPECT_EQ(Leftovers(target), std::vector<std::string>{}) << "beside " << target;
}

/// A tmpfs of `kilobytes` at a fresh folder, unmounted again on destruction; `ok` false (and
/// `why` says why) when this process may not mount one.
struct TmpfsMount {
    fs::path dir;
    bool ok = false;
    std::string why;

    explicit TmpfsMount(int kilobytes) {
        static std::atomic<int> counter{0};
        dir = fs::temp_directory_path() / ("frustum3d-test-tmpfs-" + std::to_string(::getpid()) +
                                           "-" + std::to_string(counter++));
        fs::create_directories(dir);
        if (::geteuid() != 0) {
            why = "not root: cannot mount a tmpfs";
            return;
        }
        const std::string mount = "mount -t tmpfs -o size=" + std::to_string(kilobytes) +
                                  "k tmpfs " + dir.string() + " >/dev/null 2>&1";
        ok = std::system(mount.c_str()) == 0;
        if (!ok) why = "mount -t tmpfs is not permitted here";
    }
    ~TmpfsMount() {
        if (ok) std::system(("umount -l " + dir.string() + " >/dev/null 2>&1").c_str());
        std::error_code ec;
        fs::remove_all(dir, ec);
    }
    bool Remount(const std::string& options) const {
        return std::system(("mount -o remount," + options + " " + dir.string() + " >/dev/null 2>&1")
                               .c_str()) == 0;
    }
};

/// Fills the file system of `dir` until a write fails.
void FillDisk(const fs::path& dir) {
    FILE* file = std::fopen((dir / "filler").c_str(), "wb");
    ASSERT_NE(file, nullptr);
    const std::string block(4096, 'x');
    while (std::fwrite(block.data(), 1, block.size(), file) == block.size()) {
    }
    std::fclose(file);
}

// The fixture and a mean-learner model trained on it, made once for every test here.
class OutputFailures : public ::testing::Test {
  protected:
    // One folder per process: ctest runs each test in its own process, side by side.
    static void SetUpTestSuite() {
        dir_ = new fs::path(testing::ScratchDir("output_failures_" + std::to_string(::getpid())));
        const CliRun fixture = RunCli("fixture --out " + (*dir_ / "data").string());
        const CliRun train = RunCli("train " + Data() + "--learner mean --out " + Model());
        *setup_ = fixture.output + train.output;
        ready_ = fixture.exit_code == 0 && train.exit_code == 0;
    }
    // A failed suite set-up fails every test (gtest would only skip them).
    void SetUp() override {
        ASSERT_TRUE(ready_) << "the fixture or the model failed:\n" << *setup_;
    }
    static void TearDownTestSuite() {
        std::error_code ec;
        fs::remove_all(*dir_, ec);
        delete dir_;
        dir_ = nullptr;
    }
    static std::string Data() {
        return "--dataset nuscenes --dataroot " + (*dir_ / "data").string() +
               " --version v1.0-tiny ";
    }
    static std::string Model() { return (*dir_ / "model.json").string(); }
    static std::string Detect(const fs::path& out, const std::string& more = "") {
        return "detect " + Data() + "--model " + Model() + " --threads 1 --out " + out.string() +
               " " + more;
    }
    static std::string Observe(const fs::path& out) {
        return "observe " + Data() + "--out " + out.string();
    }
    /// A fresh folder for one test's outputs.
    static fs::path Outputs(const std::string& name) {
        const fs::path out = *dir_ / name;
        fs::remove_all(out);
        fs::create_directories(out);
        return out;
    }
    /// Runs `arguments` (which writes `target`) once and marks the result: a sentinel line in a
    /// file output, a sentinel file in a folder output, which a later committed run would remove.
    static std::map<std::string, std::string> Previous(const std::string& arguments,
                                                       const fs::path& target) {
        const CliRun run = RunCli(arguments);
        EXPECT_EQ(run.exit_code, 0) << run.output;
        if (fs::is_directory(target)) {
            WriteText(target / "previous-run.txt", "the previous run\n");
        } else {
            WriteText(target, ReadText(target) + "\n");
        }
        return Snapshot(target);
    }
    static fs::path* dir_;
    static inline bool ready_ = false;
    static inline std::string* setup_ = new std::string;
};
fs::path* OutputFailures::dir_ = nullptr;

TEST_F(OutputFailures, FileSizeLimitWhileDetectObserveAndReportWrite) {
    const fs::path out = Outputs("fsize");
    // 1 block: 512 bytes for dash's ulimit, 1 KiB for bash's; the outputs are larger.
    const std::string limit = "ulimit -f 1;";
    {
        SCOPED_TRACE("detect --out FILE");
        const fs::path submission = out / "submission.json";
        const auto before = Previous(Detect(submission), submission);
        ASSERT_GT(before.at("").size(), 1024u);
        ExpectCleanFailure(RunCliAfter(limit, Detect(submission)), submission, "File too large",
                           before);
    }
    {
        SCOPED_TRACE("observe --out FOLDER");
        const fs::path store = out / "store";
        const auto before = Previous(Observe(store), store);
        ExpectCleanFailure(RunCliAfter(limit, Observe(store)), store, "File too large", before);
    }
    {
        SCOPED_TRACE("detect --report FOLDER");
        const fs::path report = out / "report";
        const fs::path submission = out / "with_report.json";
        const auto before = Previous(Detect(submission, "--report " + report.string()), report);
        // Room for the submission (a few KiB), not for the report's pictures.
        const CliRun run =
            RunCliAfter("ulimit -f 64;", Detect(submission, "--report " + report.string()));
        ExpectCleanFailure(run, report, "File too large", before);
    }
    {
        SCOPED_TRACE("report --out FOLDER");
        const fs::path summary = out / "report" / "nuscenes_summary.json";
        ASSERT_TRUE(fs::exists(summary));
        const fs::path html = out / "html";
        const std::string report =
            "report --nuscenes-summary " + summary.string() + " --out " + html.string();
        const auto before = Previous(report, html);
        ExpectCleanFailure(RunCliAfter(limit, report), html, "File too large", before);
    }
}

TEST_F(OutputFailures, FullDiskWhileDetectAndObserveWrite) {
    const TmpfsMount disk(2048);
    if (!disk.ok) GTEST_SKIP() << "full-disk test skipped: " << disk.why;
    const fs::path submission = disk.dir / "submission.json";
    const fs::path store = disk.dir / "store";
    const auto submission_before = Previous(Detect(submission), submission);
    const auto store_before = Previous(Observe(store), store);
    FillDisk(disk.dir);
    ExpectCleanFailure(RunCli(Detect(submission)), submission, "No space left on device",
                       submission_before);
    ExpectCleanFailure(RunCli(Observe(store)), store, "No space left on device", store_before);
}

TEST_F(OutputFailures, OutputFolderThatIsNotWritable) {
    const TmpfsMount disk(4096);
    fs::path folder;
    std::string reason;
    if (disk.ok) {
        folder = disk.dir;
        reason = "Read-only file system";
    } else if (::geteuid() != 0) {
        folder = Outputs("read_only");  // permissions stop a process that is not root
        reason = "Permission denied";
    } else {
        GTEST_SKIP() << "unwritable-folder test skipped: root ignores permissions and " << disk.why;
    }
    const fs::path submission = folder / "submission.json";
    const fs::path store = folder / "store";
    const auto submission_before = Previous(Detect(submission), submission);
    const auto store_before = Previous(Observe(store), store);
    if (disk.ok) {
        ASSERT_TRUE(disk.Remount("ro"));
    } else {
        fs::permissions(folder, fs::perms::owner_write, fs::perm_options::remove);
    }
    ExpectCleanFailure(RunCli(Detect(submission)), submission, reason, submission_before);
    ExpectCleanFailure(RunCli(Observe(store)), store, reason, store_before);
    if (!disk.ok) fs::permissions(folder, fs::perms::owner_write, fs::perm_options::add);
}

TEST_F(OutputFailures, SecondRunOnTheSameOutFailsAtOnce) {
    const fs::path out = Outputs("locked");
    const fs::path submission = out / "submission.json";
    const fs::path report = out / "report";
    const auto before = Previous(Detect(submission), submission);
    {
        const OutputLock held(submission.string());  // another run writing it
        const CliRun run = RunCli(Detect(submission));
        EXPECT_EQ(run.exit_code, 1) << run.output;
        EXPECT_TRUE(Has(run.output, "frustum3d: error: " + submission.string() +
                                        ": is being written by another frustum3d run"))
            << run.output;
        EXPECT_TRUE(Snapshot(submission) == before);
        EXPECT_EQ(Leftovers(submission), std::vector<std::string>{".submission.json.lock"});
    }
    {
        const OutputLock held(report.string());
        const CliRun run = RunCli(Detect(out / "other.json", "--report " + report.string()));
        EXPECT_EQ(run.exit_code, 1) << run.output;
        EXPECT_TRUE(Has(run.output, report.string() +
                                        ": is being written by another frustum3d "
                                        "run (pid " +
                                        std::to_string(::getpid())))
            << run.output;
        EXPECT_FALSE(fs::exists(report));
        EXPECT_FALSE(fs::exists(out / "other.json")) << "the run went on";
    }
    // Released (as on any exit of its holder, even SIGKILL): the next run takes it.
    const CliRun run = RunCli(Detect(submission));
    EXPECT_EQ(run.exit_code, 0) << run.output;
    EXPECT_EQ(Leftovers(submission), std::vector<std::string>{});
}

/// What `frustum3d ARGUMENTS` wrote to its output, run alone.
struct Solo {
    std::string arguments;
    std::map<std::string, std::string> submission, report;
};

/// The evaluation summary of a report without its one varying field, the evaluation's time.
nlohmann::json Summary(const std::map<std::string, std::string>& report) {
    const auto it = report.find("nuscenes_summary.json");
    if (it == report.end()) return nullptr;
    nlohmann::json json = nlohmann::json::parse(it->second);
    json.erase("eval_time");
    return json;
}

TEST_F(OutputFailures, TwoRunsOnTheSameOutAtOnceNeverMix) {
    const fs::path out = Outputs("concurrent");
    const fs::path submission = out / "submission.json";
    const fs::path report = out / "report";
    // Two runs whose outputs differ: with tracking (velocities) and without.
    std::vector<Solo> solos = {
        {Detect(submission, "--report " + report.string()), {}, {}},
        {Detect(submission, "--no-track --report " + report.string()), {}, {}}};
    for (Solo& solo : solos) {
        const CliRun run = RunCli(solo.arguments);
        ASSERT_EQ(run.exit_code, 0) << run.output;
        solo.submission = Snapshot(submission);
        solo.report = Snapshot(report);
    }
    ASSERT_TRUE(solos[0].submission != solos[1].submission);
    ASSERT_TRUE(Summary(solos[0].report) != Summary(solos[1].report));
    int overlapped = 0;
    for (int round = 0; round < 4; ++round) {
        SCOPED_TRACE("round " + std::to_string(round));
        // Both started at once (the shell starts the second while the first runs).
        const std::string binary = std::string(FRUSTUM3D_BINARY_DIR) + "/frustum3d ";
        const std::string both = "(" + binary + solos[0].arguments + " > " +
                                 (out / "a.log").string() + " 2>&1; echo $? > " +
                                 (out / "a.rc").string() + ") & (" + binary + solos[1].arguments +
                                 " > " + (out / "b.log").string() + " 2>&1; echo $? > " +
                                 (out / "b.rc").string() + ") & wait";
        ASSERT_EQ(std::system(both.c_str()), 0);
        const std::string logs = ReadText(out / "a.log") + ReadText(out / "b.log");
        const int a = std::atoi(ReadText(out / "a.rc").c_str());
        const int b = std::atoi(ReadText(out / "b.rc").c_str());
        EXPECT_TRUE((a == 0 || a == 1) && (b == 0 || b == 1) && a + b <= 1) << logs;
        if (a + b == 1) {
            ++overlapped;
            EXPECT_TRUE(Has(logs, "is being written by another frustum3d run")) << logs;
        }
        // Whole: the submission and the report are both one run's, never a mix.
        const auto now = Snapshot(submission);
        const auto now_report = Snapshot(report);
        const bool first = now == solos[0].submission, second = now == solos[1].submission;
        EXPECT_TRUE(first || second) << "the submission is neither run's";
        const Solo& winner = first ? solos[0] : solos[1];
        EXPECT_EQ(now_report.size(), winner.report.size()) << "the report is not whole";
        EXPECT_TRUE(Summary(now_report) == Summary(winner.report))
            << "the report is not the submission's run's";
        EXPECT_EQ(Leftovers(submission), std::vector<std::string>{});
        EXPECT_EQ(Leftovers(report), std::vector<std::string>{});
    }
    std::printf("[ concurrency ] %d of 4 rounds overlapped (one run refused)\n", overlapped);
}

}  // namespace
}  // namespace frustum3d
