// The "mean" learner: predicts the training targets' mean whatever the features. A baseline: a
// learner that beats it has learned something from the features.

#include <stdexcept>
#include <string>

#include "checked_cast.hpp"
#include "frustum3d/core/learners/learner.hpp"

namespace frustum3d {
namespace {

class MeanLearner final : public Learner {
  public:
    MeanLearner(double mean, int features) : mean_(mean), features_(features) {}

    std::string Kind() const override { return "mean"; }

    void Fit(const Eigen::MatrixXd& features, const Eigen::VectorXd& target) override {
        if (features.rows() == 0 || features.rows() != target.size() || !target.allFinite()) {
            throw std::invalid_argument("mean learner: no samples, mismatched or non-finite");
        }
        mean_ = target.mean();
        features_ = int(features.cols());
    }

    double Predict(const Eigen::Ref<const Eigen::VectorXd>&) const override { return mean_; }
    int NumFeatures() const override { return features_; }
    Settings UsedSettings() const override { return {}; }

    Parameters Save() const override {
        Parameters p;
        p.scalars["mean"] = mean_;
        p.scalars["features"] = features_;
        return p;
    }

  private:
    double mean_;
    int features_;
};

}  // namespace

std::unique_ptr<Learner> MakeMeanLearner(const LearnerConfig&) {
    return std::make_unique<MeanLearner>(0.0, 0);
}

std::unique_ptr<Learner> LoadMeanLearner(const Settings&, const Parameters& parameters) {
    return std::make_unique<MeanLearner>(
        parameters.Scalar("mean"),
        detail::CheckedInteger<int>(parameters.Scalar("features"), "mean features"));
}

}  // namespace frustum3d
