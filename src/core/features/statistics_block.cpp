// The "statistics" feature block: the paper's 22 hand-made statistics (statistics_features.hpp),
// standardised.

#include <stdexcept>

#include "frustum3d/core/features/statistics_features.hpp"
#include "standardized_block.hpp"

namespace frustum3d {
namespace {

struct StatisticsScratch final : BlockScratch {
    StatisticsWorkspace statistics;
};

class StatisticsBlock final : public detail::StandardizedBlock {
  public:
    std::unique_ptr<FeatureBlock> Clone() const override {
        return std::make_unique<StatisticsBlock>(*this);
    }
    std::string Name() const override { return "statistics"; }
    int RawSize() const override { return kStatisticsSize; }

    std::unique_ptr<BlockScratch> MakeScratch() const override {
        return std::make_unique<StatisticsScratch>();
    }

    void Compute(const Points& cluster, const FeatureContext&, BlockScratch* scratch,
                 Eigen::Ref<Eigen::VectorXd> raw) const override {
        ComputeStatistics(cluster, &static_cast<StatisticsScratch*>(scratch)->statistics, raw);
    }
};

}  // namespace

std::unique_ptr<FeatureBlock> MakeStatisticsBlock(const FeatureConfig&) {
    return std::make_unique<StatisticsBlock>();
}

}  // namespace frustum3d
