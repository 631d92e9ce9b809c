// The feature block registry: a new block is its own file plus one line here.

#include <stdexcept>

#include "frustum3d/core/features/feature_block.hpp"

namespace frustum3d {

// Defined in each block's own file.
std::unique_ptr<FeatureBlock> MakeEsfBlock(const FeatureConfig& config);
std::unique_ptr<FeatureBlock> MakeStatisticsBlock(const FeatureConfig& config);
std::unique_ptr<FeatureBlock> MakeRayBlock(const FeatureConfig& config);
std::unique_ptr<FeatureBlock> MakeShapeBlock(const FeatureConfig& config);
std::unique_ptr<FeatureBlock> MakeProposalBlock(const FeatureConfig& config);
std::unique_ptr<FeatureBlock> MakeGridBlock(const FeatureConfig& config);

namespace {

struct BlockEntry {
    const char* name;
    std::unique_ptr<FeatureBlock> (*make)(const FeatureConfig&);
};

constexpr BlockEntry kBlocks[] = {
    {"esf", MakeEsfBlock}, {"grid", MakeGridBlock},   {"statistics", MakeStatisticsBlock},
    {"ray", MakeRayBlock}, {"shape", MakeShapeBlock}, {"proposal", MakeProposalBlock},
};

}  // namespace

std::vector<std::string> FeatureBlockNames() {
    std::vector<std::string> names;
    for (const BlockEntry& entry : kBlocks) names.push_back(entry.name);
    return names;
}

std::unique_ptr<FeatureBlock> MakeFeatureBlock(const std::string& name,
                                               const FeatureConfig& config) {
    for (const BlockEntry& entry : kBlocks) {
        if (name == entry.name) return entry.make(config);
    }
    std::string known;
    for (const BlockEntry& entry : kBlocks) {
        known += std::string(known.empty() ? "" : ", ") + entry.name;
    }
    throw std::invalid_argument("unknown feature block '" + name + "' (known: " + known + ")");
}

}  // namespace frustum3d
