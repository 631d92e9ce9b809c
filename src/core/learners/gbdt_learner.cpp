// The "gbdt" learner: gradient-boosted trees (gbdt.hpp), fitted by XGBoost with early stopping.

#include <mutex>
#include <stdexcept>
#include <utility>

#include "frustum3d/core/learners/gbdt.hpp"
#include "frustum3d/core/learners/learner.hpp"

namespace frustum3d {
namespace {

std::mutex hook_mutex;
GbdtFitHook& InstalledHook() {  // guarded by hook_mutex
    static GbdtFitHook hook;
    return hook;
}

GbdtForest FitForest(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const GbdtConfig& config,
                     int threads) {
    GbdtFitHook hook;
    {
        const std::lock_guard lock(hook_mutex);
        hook = InstalledHook();
    }
    return hook ? hook(X, y, config, threads) : GbdtForest::Fit(X, y, config, threads);
}

class GbdtLearner final : public Learner {
  public:
    explicit GbdtLearner(LearnerConfig config) : config_(std::move(config)) {}
    GbdtLearner(GbdtForest forest, Settings used) : forest_(std::move(forest)), used_(used) {}

    std::string Kind() const override { return "gbdt"; }

    void Fit(const Eigen::MatrixXd& features, const Eigen::VectorXd& target) override {
        forest_ = FitForest(features, target, config_.gbdt, config_.threads);
        const GbdtConfig& g = config_.gbdt;
        used_ = {{"rounds", forest_.NumTrees()},
                 {"learning_rate", g.learning_rate},
                 {"max_depth", g.max_depth},
                 {"min_child_weight", g.min_child_weight},
                 {"subsample", g.subsample},
                 {"colsample_bytree", g.colsample_bytree},
                 {"lambda", g.lambda}};
    }

    double Predict(const Eigen::Ref<const Eigen::VectorXd>& features) const override {
        return forest_.Predict(features);
    }

    int NumFeatures() const override { return forest_.NumFeatures(); }
    Settings UsedSettings() const override { return used_; }
    Parameters Save() const override { return forest_.Save(); }

  private:
    LearnerConfig config_;
    GbdtForest forest_;
    Settings used_;
};

}  // namespace

std::unique_ptr<Learner> MakeGbdtLearner(const LearnerConfig& config) {
    return std::make_unique<GbdtLearner>(config);
}

std::unique_ptr<Learner> LoadGbdtLearner(const Settings& settings, const Parameters& parameters) {
    return std::make_unique<GbdtLearner>(GbdtForest::FromParameters(parameters), settings);
}

GbdtFitHook SetGbdtFitHook(GbdtFitHook hook) {
    const std::lock_guard lock(hook_mutex);
    std::swap(InstalledHook(), hook);
    return hook;
}

}  // namespace frustum3d
