// The "svr" learner: libsvm's epsilon-SVR with an RBF kernel (svr.hpp), with optional grid search.

#include <stdexcept>

#include "frustum3d/core/learners/learner.hpp"
#include "frustum3d/core/learners/svr.hpp"

namespace frustum3d {
namespace {

struct SharedGram final : SharedFit {
    explicit SharedGram(std::shared_ptr<const RbfGram> g) : gram(std::move(g)) {}
    std::shared_ptr<const RbfGram> gram;
};

class SvrLearner final : public Learner {
  public:
    explicit SvrLearner(LearnerConfig config) : config_(std::move(config)) {}
    SvrLearner(Svr model, SvrConfig used) : model_(std::move(model)), used_(used) {}

    std::string Kind() const override { return "svr"; }

    void Fit(const Eigen::MatrixXd& features, const Eigen::VectorXd& target) override {
        Fit(features, target, nullptr);
    }

    // Every target of a box regressor fits on the same rows with the same gamma: one kernel
    // matrix serves them all (not with grid search, whose folds and gammas differ).
    std::shared_ptr<const SharedFit> PrepareSharedFit(
        const Eigen::MatrixXd& features) const override {
        if (config_.grid_search) return nullptr;
        const double gamma = config_.svr.gamma > 0.0 ? config_.svr.gamma : ScaleGamma(features);
        std::shared_ptr<const RbfGram> gram = RbfGram::Of(features, gamma);
        if (gram == nullptr) return nullptr;
        return std::make_shared<SharedGram>(std::move(gram));
    }

    void Fit(const Eigen::MatrixXd& features, const Eigen::VectorXd& target,
             const SharedFit* shared) override {
        used_ = config_.svr;
        if (config_.grid_search) {
            used_ =
                GridSearchSvr(features, target, config_.svr, config_.grid, config_.threads).best;
        }
        // Resolve gamma 'scale' now, so that the settings say what the model uses.
        if (used_.gamma <= 0.0) used_.gamma = ScaleGamma(features);
        const auto* gram = dynamic_cast<const SharedGram*>(shared);
        model_ = Svr::Fit(features, target, used_, gram != nullptr ? gram->gram.get() : nullptr);
    }

    double Predict(const Eigen::Ref<const Eigen::VectorXd>& features) const override {
        return model_.Predict(features);
    }

    int NumFeatures() const override { return model_.NumFeatures(); }
    const Svr* RbfExpansion() const override { return &model_; }

    Settings UsedSettings() const override {
        return {{"C", used_.C}, {"epsilon", used_.epsilon}, {"gamma", used_.gamma}};
    }

    Parameters Save() const override {
        Parameters p;
        p.matrices["support_vectors"] = model_.SupportVectors();
        p.vectors["coefficients"] = model_.Coefficients();
        p.scalars["rho"] = model_.Rho();
        p.scalars["gamma"] = model_.Gamma();
        return p;
    }

  private:
    LearnerConfig config_;
    Svr model_;
    SvrConfig used_;
};

}  // namespace

std::unique_ptr<Learner> MakeSvrLearner(const LearnerConfig& config) {
    return std::make_unique<SvrLearner>(config);
}

std::unique_ptr<Learner> LoadSvrLearner(const Settings& settings, const Parameters& parameters) {
    SvrConfig used;
    if (settings.count("C")) used.C = settings.at("C");
    if (settings.count("epsilon")) used.epsilon = settings.at("epsilon");
    used.gamma = parameters.Scalar("gamma");
    Svr model =
        Svr::FromParameters(parameters.Matrix("support_vectors"), parameters.Vector("coefficients"),
                            parameters.Scalar("rho"), used.gamma);
    return std::make_unique<SvrLearner>(std::move(model), used);
}

}  // namespace frustum3d
