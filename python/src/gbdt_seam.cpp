// The "gbdt" learner of the Python module: src/core/gbdt_learner.cpp's, with its fit sent to the
// installed GbdtFitHook (gbdt_seam.hpp). The module links these two definitions of
// MakeGbdtLearner / LoadGbdtLearner before the core library, so the linker never takes
// gbdt_learner.o from libfrustum3d_core.a; the CLI and the other programs keep the library's.
// Kept equal to it: Python.Distributed checks that the module trains the CLI's model file bit for
// bit with the hook off and with a hook that refits locally through XGBoost's Python API.

#include "gbdt_seam.hpp"

#include <mutex>
#include <stdexcept>

#include "frustum3d/core/gbdt.hpp"
#include "frustum3d/core/learner.hpp"

namespace frustum3d {
namespace {

std::mutex hook_mutex;
python::GbdtFitHook* installed_hook = nullptr;  // guarded by hook_mutex

GbdtForest FitForest(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const GbdtConfig& config,
                     int threads) {
    python::GbdtFitHook hook;
    {
        const std::lock_guard lock(hook_mutex);
        if (installed_hook != nullptr) hook = *installed_hook;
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

namespace python {

GbdtFitHookGuard::GbdtFitHookGuard(GbdtFitHook hook) {
    const std::lock_guard lock(hook_mutex);
    if (installed_hook != nullptr) throw std::logic_error("gbdt: a fit hook is already installed");
    installed_hook = new GbdtFitHook(std::move(hook));
}

GbdtFitHookGuard::~GbdtFitHookGuard() {
    const std::lock_guard lock(hook_mutex);
    delete installed_hook;
    installed_hook = nullptr;
}

}  // namespace python
}  // namespace frustum3d
