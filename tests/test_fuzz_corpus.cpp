// The fuzz campaign's kept corpus (tests/fuzz/corpus/<target>/*, grown and merged by
// tests/fuzz/run_fuzzers.sh, docs/RELIABILITY.md) fed to its targets in the normal test suite:
// every input must be accepted or refused with a DatasetError, never crash or throw anything else.
// So a change that breaks a parser on an input the fuzzers once reached fails here, without Clang.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <map>

#include "fuzz_targets.hpp"

namespace frustum3d {
namespace {

namespace fs = std::filesystem;

const auto& Targets() { return fuzz::AllTargets(); }

TEST(FuzzCorpus, EveryKeptInputIsAcceptedOrRefusedCleanly) {
    const fs::path root = fs::path(FRUSTUM3D_FUZZ_DIR) / "corpus";
    std::map<std::string, int> counts;
    for (const auto& entry : fs::directory_iterator(root)) {
        if (!entry.is_directory()) continue;
        const std::string target = entry.path().filename().string();
        ASSERT_TRUE(Targets().contains(target)) << "no fuzz target " << target;
        std::vector<fs::path> files;
        for (const auto& file : fs::directory_iterator(entry.path())) files.push_back(file.path());
        std::sort(files.begin(), files.end());
        for (const fs::path& file : files) {
            const std::string bytes = fuzz::ReadBytes(file);
            SCOPED_TRACE(file.string());
            EXPECT_NO_THROW(
                Targets().at(target)(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()));
            ++counts[target];
        }
    }
    // Every target has a corpus.
    for (const auto& [target, run] : Targets()) EXPECT_GT(counts[target], 0) << target;
}

}  // namespace
}  // namespace frustum3d
