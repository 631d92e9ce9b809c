// The fuzzers' inputs fed to their targets in the normal test suite, without Clang: the
// reproducers of fixed crashes (tests/fuzz/regressions/<target>/*) and the campaign's kept corpus
// (tests/fuzz/corpus/<target>/*, grown and merged by tests/fuzz/run_fuzzers.sh,
// docs/RELIABILITY.md). Every input must be accepted or refused with a DatasetError, never crash
// or throw anything else, so a change that breaks a parser on an input the fuzzers once reached
// fails here.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "fuzz_targets.hpp"

namespace frustum3d {
namespace {

namespace fs = std::filesystem;

// Feeds every file under root/<target>/ to its target (in name order); the inputs per target.
std::map<std::string, int> RunInputsUnder(const fs::path& root) {
    const auto& targets = fuzz::AllTargets();
    std::map<std::string, int> counts;
    for (const auto& entry : fs::directory_iterator(root)) {
        if (!entry.is_directory()) continue;
        const std::string target = entry.path().filename().string();
        EXPECT_TRUE(targets.contains(target)) << "no fuzz target " << target;
        if (!targets.contains(target)) continue;
        std::vector<fs::path> files;
        for (const auto& file : fs::directory_iterator(entry.path())) files.push_back(file.path());
        std::sort(files.begin(), files.end());
        for (const fs::path& file : files) {
            const std::string bytes = fuzz::ReadBytes(file);
            SCOPED_TRACE(file.string());
            EXPECT_NO_THROW(
                targets.at(target)(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()));
            ++counts[target];
        }
    }
    return counts;
}

TEST(FuzzRegressions, EveryReproducerIsAcceptedOrRefusedCleanly) {
    const std::map<std::string, int> counts =
        RunInputsUnder(fs::path(FRUSTUM3D_FUZZ_DIR) / "regressions");
    EXPECT_FALSE(counts.empty());
}

TEST(FuzzCorpus, EveryKeptInputIsAcceptedOrRefusedCleanly) {
    std::map<std::string, int> counts = RunInputsUnder(fs::path(FRUSTUM3D_FUZZ_DIR) / "corpus");
    // Every target has a corpus.
    for (const auto& [target, run] : fuzz::AllTargets()) EXPECT_GT(counts[target], 0) << target;
}

}  // namespace
}  // namespace frustum3d
