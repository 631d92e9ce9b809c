// The feature block registry: a new block is its own file plus one line in
// FRUSTUM3D_FEATURE_BLOCKS here.

#include <stdexcept>

#include "frustum3d/core/features/feature_block.hpp"

namespace frustum3d {

// The registry: one line per block, its name and the function that makes it (defined in the
// block's own file). The list is expanded twice: the declarations, then the table.
#define FRUSTUM3D_FEATURE_BLOCKS(BLOCK)      \
    BLOCK("esf", MakeEsfBlock)               \
    BLOCK("grid", MakeGridBlock)             \
    BLOCK("statistics", MakeStatisticsBlock) \
    BLOCK("ray", MakeRayBlock)               \
    BLOCK("shape", MakeShapeBlock)           \
    BLOCK("proposal", MakeProposalBlock)     \
    /* a new block: one line above this one */

#define FRUSTUM3D_DECLARE_BLOCK(name, make) \
    std::unique_ptr<FeatureBlock> make(const FeatureConfig& config);
FRUSTUM3D_FEATURE_BLOCKS(FRUSTUM3D_DECLARE_BLOCK)
#undef FRUSTUM3D_DECLARE_BLOCK

namespace {

struct BlockEntry {
    const char* name;
    std::unique_ptr<FeatureBlock> (*make)(const FeatureConfig&);
};

#define FRUSTUM3D_BLOCK_ENTRY(name, make) {name, make},
constexpr BlockEntry kBlocks[] = {FRUSTUM3D_FEATURE_BLOCKS(FRUSTUM3D_BLOCK_ENTRY)};
#undef FRUSTUM3D_BLOCK_ENTRY
#undef FRUSTUM3D_FEATURE_BLOCKS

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
