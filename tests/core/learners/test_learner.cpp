// Learners: the registry, the SVR learner against the Svr it wraps (plain and grid search),
// Save / Load round trips, bad parameters and unknown kinds.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "frustum3d/core/learners/learner.hpp"
#include "frustum3d/core/learners/svr.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

using testing::SmoothRegressionData;

TEST(Learner, RegistryKnowsTheSvrAndNamesTheKindsForAnUnknownOne) {
    const std::vector<std::string> kinds = LearnerKinds();
    ASSERT_FALSE(kinds.empty());
    EXPECT_EQ(kinds.front(), "svr");
    EXPECT_EQ(MakeLearner(LearnerConfig{})->Kind(), "svr");
    LearnerConfig bad;
    bad.kind = "forest";
    try {
        MakeLearner(bad);
        ADD_FAILURE() << "no exception";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("'forest'"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("svr"), std::string::npos) << e.what();
    }
    EXPECT_THROW(LoadLearner("forest", {}, {}), std::invalid_argument);
}

TEST(Learner, SvrLearnerIsTheSvr) {
    Eigen::MatrixXd X, X_test;
    Eigen::VectorXd y, y_test;
    SmoothRegressionData(200, 1, &X, &y);
    SmoothRegressionData(50, 2, &X_test, &y_test);
    LearnerConfig config;
    config.svr.C = 5.0;
    std::unique_ptr<Learner> learner = MakeLearner(config);
    learner->Fit(X, y);
    SvrConfig direct_config;
    direct_config.C = 5.0;
    const Svr direct = Svr::Fit(X, y, direct_config);
    EXPECT_EQ(learner->NumFeatures(), 3);
    for (int i = 0; i < X_test.rows(); ++i) {
        EXPECT_EQ(learner->Predict(X_test.row(i).transpose()),
                  direct.Predict(X_test.row(i).transpose()));
    }
    // The settings say what the fit used: gamma 'scale' resolved to its value.
    const Settings used = learner->UsedSettings();
    EXPECT_EQ(used.at("C"), 5.0);
    EXPECT_EQ(used.at("epsilon"), config.svr.epsilon);
    EXPECT_DOUBLE_EQ(used.at("gamma"), ScaleGamma(X));
    EXPECT_DOUBLE_EQ(used.at("gamma"), direct.Gamma());

    // Save / Load gives the same predictions, bit for bit.
    const std::unique_ptr<Learner> loaded = LoadLearner("svr", used, learner->Save());
    EXPECT_EQ(loaded->UsedSettings(), used);
    for (int i = 0; i < X_test.rows(); ++i) {
        EXPECT_EQ(loaded->Predict(X_test.row(i).transpose()),
                  learner->Predict(X_test.row(i).transpose()));
    }
    // Missing or inconsistent parameters are refused.
    Parameters broken = learner->Save();
    broken.scalars.erase("rho");
    EXPECT_THROW(LoadLearner("svr", used, broken), std::invalid_argument);
    broken = learner->Save();
    broken.vectors["coefficients"].conservativeResize(3);
    EXPECT_THROW(LoadLearner("svr", used, broken), std::invalid_argument);
    // Bad training input.
    EXPECT_THROW(MakeLearner(config)->Fit(X, y.head(10)), std::invalid_argument);
}

TEST(Learner, SvrGridSearchRecordsTheChosenSettings) {
    Eigen::MatrixXd X;
    Eigen::VectorXd y;
    SmoothRegressionData(120, 3, &X, &y);
    LearnerConfig config;
    config.grid_search = true;
    config.grid.C = {0.1, 100.0};
    config.grid.epsilon = {0.01};
    config.grid.gamma_factor = {1.0};
    config.grid.folds = 3;
    std::unique_ptr<Learner> learner = MakeLearner(config);
    learner->Fit(X, y);
    const SvrGridSearchResult search = GridSearchSvr(X, y, config.svr, config.grid, 1);
    EXPECT_EQ(learner->UsedSettings().at("C"), search.best.C);
    EXPECT_EQ(learner->UsedSettings().at("C"), 100.0);  // a smooth target wants little slack
}

TEST(Learner, MeanLearnerPredictsTheTrainingMean) {
    Eigen::MatrixXd X;
    Eigen::VectorXd y;
    SmoothRegressionData(40, 4, &X, &y);
    LearnerConfig config;
    config.kind = "mean";
    std::unique_ptr<Learner> learner = MakeLearner(config);
    learner->Fit(X, y);
    EXPECT_EQ(learner->Kind(), "mean");
    EXPECT_EQ(learner->NumFeatures(), 3);
    EXPECT_DOUBLE_EQ(learner->Predict(X.row(0).transpose()), y.mean());
    EXPECT_DOUBLE_EQ(learner->Predict(Eigen::VectorXd::Constant(3, 1e3)), y.mean());
    const std::unique_ptr<Learner> loaded =
        LoadLearner("mean", learner->UsedSettings(), learner->Save());
    EXPECT_EQ(loaded->Predict(X.row(1).transpose()), learner->Predict(X.row(1).transpose()));
    EXPECT_EQ(loaded->NumFeatures(), 3);
    EXPECT_THROW(learner->Fit(X, y.head(3)), std::invalid_argument);
    EXPECT_THROW(LoadLearner("mean", {}, Parameters{}), std::invalid_argument);
}

}  // namespace
}  // namespace frustum3d
