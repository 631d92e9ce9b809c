// The "statistics" feature block: the paper's 22 hand-made statistics (statistics_features.hpp),
// standardised.

#include <stdexcept>

#include "frustum3d/core/feature_block.hpp"
#include "frustum3d/core/statistics_features.hpp"

namespace frustum3d {
namespace {

struct StatisticsScratch final : BlockScratch {
    StatisticsWorkspace statistics;
};

class StatisticsBlock final : public FeatureBlock {
  public:
    std::unique_ptr<FeatureBlock> Clone() const override {
        return std::make_unique<StatisticsBlock>(*this);
    }
    std::string Name() const override { return "statistics"; }
    int RawSize() const override { return kStatisticsSize; }
    int OutputSize() const override { return kStatisticsSize; }

    std::unique_ptr<BlockScratch> MakeScratch() const override {
        return std::make_unique<StatisticsScratch>();
    }

    void Compute(const Points& cluster, const FeatureContext&, BlockScratch* scratch,
                 Eigen::Ref<Eigen::VectorXd> raw) const override {
        ComputeStatistics(cluster, &static_cast<StatisticsScratch*>(scratch)->statistics, raw);
    }

    void Fit(const Eigen::MatrixXd& raw) override {
        StandardScaler scaler;
        scaler.Fit(raw);
        scaler_ = std::move(scaler);
    }
    bool fitted() const override { return scaler_.fitted(); }

    Eigen::MatrixXd Transform(const Eigen::MatrixXd& raw) const override {
        return scaler_.Transform(raw);
    }
    void Transform(const SampleIn& raw, SampleOut out) const override {
        scaler_.Transform(raw, out);
    }

    Parameters Save() const override {
        Parameters p;
        p.vectors["mean"] = scaler_.mean();
        p.vectors["scale"] = scaler_.scale();
        return p;
    }

    void Load(const Parameters& p) override {
        StandardScaler scaler = StandardScaler::FromParameters(p.Vector("mean"), p.Vector("scale"));
        if (scaler.features() != kStatisticsSize) {
            throw std::invalid_argument(
                "features: the statistics scaler does not have 22 features");
        }
        scaler_ = std::move(scaler);
    }

  private:
    StandardScaler scaler_;
};

}  // namespace

std::unique_ptr<FeatureBlock> MakeStatisticsBlock(const FeatureConfig&) {
    return std::make_unique<StatisticsBlock>();
}

}  // namespace frustum3d
