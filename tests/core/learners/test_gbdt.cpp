// Boosted trees: the flat forest against XGBoost's own booster trained on the same rows, analytic
// targets (a step the trees must find exactly, a smooth function), early stopping on noise, seeded
// determinism, Save / FromParameters round trips and damaged parameters.

#include <gtest/gtest.h>
#include <xgboost/c_api.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "frustum3d/core/learners/gbdt.hpp"
#include "frustum3d/core/learners/learner.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

using testing::SmoothRegressionData;

double MeanSquaredError(const GbdtForest& forest, const Eigen::MatrixXd& X,
                        const Eigen::VectorXd& y) {
    double sum = 0.0;
    for (int i = 0; i < X.rows(); ++i) {
        sum += std::pow(forest.Predict(X.row(i).transpose()) - y[i], 2);
    }
    return sum / double(X.rows());
}

GbdtConfig FixedRounds(int rounds) {
    GbdtConfig config;
    config.max_rounds = rounds;
    config.early_stopping_rounds = 0;
    config.subsample = 1.0;
    config.colsample_bytree = 1.0;
    return config;
}

TEST(Gbdt, FlatForestGivesXGBoostsOwnPredictions) {
    Eigen::MatrixXd X, X_test;
    Eigen::VectorXd y, y_test;
    SmoothRegressionData(300, 1, &X, &y);
    SmoothRegressionData(100, 2, &X_test, &y_test);
    const GbdtConfig config = FixedRounds(40);
    const GbdtForest forest = GbdtForest::Fit(X, y, config, 1);
    EXPECT_EQ(forest.NumTrees(), 40);

    // The reference: a booster of the same settings, trained and asked through XGBoost itself.
    std::vector<float> rows(X.size()), labels(y.size()), test_rows(X_test.size());
    for (int i = 0; i < X.rows(); ++i) {
        for (int j = 0; j < 3; ++j) rows[size_t(i * 3 + j)] = float(X(i, j));
        labels[size_t(i)] = float(y[i]);
    }
    for (int i = 0; i < X_test.rows(); ++i) {
        for (int j = 0; j < 3; ++j) test_rows[size_t(i * 3 + j)] = float(X_test(i, j));
    }
    DMatrixHandle train = nullptr, test = nullptr;
    ASSERT_EQ(XGDMatrixCreateFromMat(rows.data(), 300, 3, NAN, &train), 0);
    ASSERT_EQ(XGDMatrixSetFloatInfo(train, "label", labels.data(), 300), 0);
    ASSERT_EQ(XGDMatrixCreateFromMat(test_rows.data(), 100, 3, NAN, &test), 0);
    BoosterHandle booster = nullptr;
    ASSERT_EQ(XGBoosterCreate(&train, 1, &booster), 0);
    for (const auto& [name, value] : std::vector<std::pair<std::string, std::string>>{
             {"verbosity", "0"},
             {"tree_method", "hist"},
             {"nthread", "1"},
             {"eta", "0.1"},
             {"max_depth", "6"},
             {"min_child_weight", "2"},
             {"base_score", std::to_string(y.mean())}}) {
        ASSERT_EQ(XGBoosterSetParam(booster, name.c_str(), value.c_str()), 0);
    }
    for (int i = 0; i < 40; ++i) ASSERT_EQ(XGBoosterUpdateOneIter(booster, i, train), 0);
    bst_ulong length = 0;
    const float* expected = nullptr;
    ASSERT_EQ(XGBoosterPredict(booster, test, 0, 0, 0, &length, &expected), 0);
    ASSERT_EQ(length, 100u);
    for (int i = 0; i < 100; ++i) {
        EXPECT_NEAR(forest.Predict(X_test.row(i).transpose()), expected[i], 1e-4) << i;
    }
    // The booster's JSON, as an outside fit hands it back (frustum3d.distributed), is the same
    // forest; fewer trees predict less well, and damaged JSON is refused.
    bst_ulong json_length = 0;
    const char* json = nullptr;
    ASSERT_EQ(XGBoosterSaveModelToBuffer(booster, R"({"format": "json"})", &json_length, &json), 0);
    const std::string model(json, json_length);
    const GbdtForest copied = GbdtForest::FromXGBoostJson(model, 40, y.mean(), 3);
    EXPECT_EQ(copied.NumTrees(), 40);
    for (int i = 0; i < 100; ++i) {
        EXPECT_NEAR(copied.Predict(X_test.row(i).transpose()), expected[i], 1e-4) << i;
    }
    EXPECT_EQ(GbdtForest::FromXGBoostJson(model, 10, y.mean(), 3).NumTrees(), 10);
    EXPECT_THROW(GbdtForest::FromXGBoostJson(model, 41, y.mean(), 3), std::invalid_argument);
    EXPECT_THROW(GbdtForest::FromXGBoostJson(model, 40, y.mean(), 2), std::invalid_argument);
    EXPECT_THROW(GbdtForest::FromXGBoostJson(model.substr(0, 100), 1, 0.0, 3),
                 std::invalid_argument);
    EXPECT_THROW(GbdtForest::FromXGBoostJson(R"({"learner": 1})", 1, 0.0, 3),
                 std::invalid_argument);
    XGBoosterFree(booster);
    XGDMatrixFree(train);
    XGDMatrixFree(test);
}

TEST(Gbdt, FindsAStepAndLearnsASmoothFunction) {
    // A step in feature 1: depth-1 trees must put the split there and the values on both sides.
    Eigen::MatrixXd X, X_test;
    Eigen::VectorXd y, y_test;
    SmoothRegressionData(400, 3, &X, &y);
    SmoothRegressionData(200, 4, &X_test, &y_test);
    Eigen::VectorXd step(X.rows());
    for (int i = 0; i < X.rows(); ++i) step[i] = X(i, 1) > 0.3 ? 2.0 : -1.0;
    GbdtConfig config = FixedRounds(200);
    config.learning_rate = 0.3;
    config.max_depth = 1;
    const GbdtForest stepper = GbdtForest::Fit(X, step, config, 1);
    Eigen::VectorXd probe = Eigen::VectorXd::Zero(3);
    probe[1] = 1.0;
    EXPECT_NEAR(stepper.Predict(probe), 2.0, 0.02);
    probe[1] = -1.0;
    EXPECT_NEAR(stepper.Predict(probe), -1.0, 0.02);

    // The smooth target: far better than its mean on held-out rows.
    const GbdtForest forest = GbdtForest::Fit(X, y, GbdtConfig{}, 1);
    const double variance = (y_test.array() - y_test.mean()).square().mean();
    EXPECT_LT(MeanSquaredError(forest, X_test, y_test), 0.2 * variance);  // R^2 > 0.8
}

TEST(Gbdt, EarlyStoppingStopsSoonOnNoise) {
    Eigen::MatrixXd X;
    Eigen::VectorXd y;
    SmoothRegressionData(400, 5, &X, &y);
    std::mt19937_64 rng(6);
    std::normal_distribution<double> noise(0.0, 1.0);
    for (int i = 0; i < y.size(); ++i) y[i] = noise(rng);
    GbdtConfig config;
    config.max_rounds = 500;
    const GbdtForest forest = GbdtForest::Fit(X, y, config, 1);
    EXPECT_LT(forest.NumTrees(), 150);
    EXPECT_GE(forest.NumTrees(), 1);
}

TEST(Gbdt, SeededFitIsReproducibleAndRoundTripsExactly) {
    Eigen::MatrixXd X, X_test;
    Eigen::VectorXd y, y_test;
    SmoothRegressionData(300, 7, &X, &y);
    SmoothRegressionData(50, 8, &X_test, &y_test);
    const GbdtForest a = GbdtForest::Fit(X, y, GbdtConfig{}, 2);
    const GbdtForest b = GbdtForest::Fit(X, y, GbdtConfig{}, 1);
    const GbdtForest loaded = GbdtForest::FromParameters(a.Save());
    ASSERT_EQ(a.NumTrees(), b.NumTrees());
    EXPECT_EQ(loaded.NumNodes(), a.NumNodes());
    for (int i = 0; i < X_test.rows(); ++i) {
        const double expected = a.Predict(X_test.row(i).transpose());
        EXPECT_EQ(b.Predict(X_test.row(i).transpose()), expected);
        EXPECT_EQ(loaded.Predict(X_test.row(i).transpose()), expected);
    }
}

TEST(Gbdt, RefusesBadInputAndDamagedParameters) {
    Eigen::MatrixXd X;
    Eigen::VectorXd y;
    SmoothRegressionData(60, 9, &X, &y);
    EXPECT_THROW(GbdtForest::Fit(X, y.head(10), GbdtConfig{}, 1), std::invalid_argument);
    EXPECT_THROW(GbdtForest::Fit(Eigen::MatrixXd(0, 3), Eigen::VectorXd(0), GbdtConfig{}, 1),
                 std::invalid_argument);
    Eigen::MatrixXd with_nan = X;
    with_nan(4, 1) = NAN;
    EXPECT_THROW(GbdtForest::Fit(with_nan, y, GbdtConfig{}, 1), std::invalid_argument);

    const Parameters good = GbdtForest::Fit(X, y, FixedRounds(5), 1).Save();
    Parameters broken = good;
    broken.vectors.erase("node_left");
    EXPECT_THROW(GbdtForest::FromParameters(broken), std::invalid_argument);
    // A child pointing back would loop forever: refused.
    broken = good;
    for (Eigen::Index i = 0; i < broken.vectors["node_feature"].size(); ++i) {
        if (broken.vectors["node_feature"][i] >= 0) {
            broken.vectors["node_left"][i] = 0;
            break;
        }
    }
    EXPECT_THROW(GbdtForest::FromParameters(broken), std::invalid_argument);
    broken = good;
    broken.vectors["tree_roots"][0] = 1e6;
    EXPECT_THROW(GbdtForest::FromParameters(broken), std::invalid_argument);
    broken = good;
    broken.vectors["node_value"].conservativeResize(2);
    EXPECT_THROW(GbdtForest::FromParameters(broken), std::invalid_argument);
}

// The reference: walk each tree's nodes as XGBoost does, NaN its default way.
double WalkNodes(const GbdtForest& forest, const std::vector<int32_t>& roots, double base,
                 const Eigen::VectorXd& x) {
    double sum = base;
    for (const int32_t root : roots) {
        const GbdtForest::Node* node = &forest.nodes()[size_t(root)];
        while (node->feature >= 0) {
            const float value = float(x[node->feature]);
            const bool left = std::isnan(value) ? node->default_left : value < node->threshold;
            node = &forest.nodes()[size_t(left ? node->left : node->right)];
        }
        sum += node->value;
    }
    return sum;
}

// Appends a random tree: each node splits with probability `split` until `depth` runs out.
void AppendRandomTree(std::mt19937* random, int depth, double split, int features,
                      std::vector<GbdtForest::Node>* nodes) {
    const size_t at = nodes->size();
    nodes->emplace_back();
    if (depth == 0 || std::uniform_real_distribution<double>(0, 1)(*random) > split) {
        (*nodes)[at].value = float(std::normal_distribution<double>(0, 1)(*random));
        return;
    }
    GbdtForest::Node node;
    node.feature = int32_t(std::uniform_int_distribution<int>(0, features - 1)(*random));
    node.threshold = float(std::normal_distribution<double>(0, 1)(*random));
    node.default_left = (*random)() % 2 == 0;
    node.left = int32_t(nodes->size());
    AppendRandomTree(random, depth - 1, split, features, nodes);
    node.right = int32_t(nodes->size());
    AppendRandomTree(random, depth - 1, split, features, nodes);
    (*nodes)[at] = node;
}

TEST(Gbdt, PerfectLayoutGivesTheNodeWalksSumOnUnevenTrees) {
    constexpr int kFeatures = 5;
    for (const int depth : {0, 3, 6, 12}) {  // 12 is past the perfect layout: nodes are walked
        std::mt19937 random(uint32_t(depth) + 1);
        std::vector<GbdtForest::Node> nodes;
        std::vector<int32_t> roots;
        for (int t = 0; t < 19; ++t) {  // two full groups of eight trees and a remainder
            roots.push_back(int32_t(nodes.size()));
            AppendRandomTree(&random, depth, t == 0 ? 1.0 : 0.8, kFeatures, &nodes);
        }
        const GbdtForest forest = GbdtForest::FromNodes(nodes, roots, 0.5, kFeatures);
        EXPECT_EQ(forest.Depth(), depth);  // the first tree is full
        std::normal_distribution<double> normal(0, 1);
        for (int trial = 0; trial < 200; ++trial) {
            Eigen::VectorXd x(kFeatures);
            for (int f = 0; f < kFeatures; ++f) x[f] = normal(random);
            if (trial % 10 == 0) x[trial % kFeatures] = NAN;         // NaN follows default_left
            if (trial % 10 == 1) x[0] = double(nodes[0].threshold);  // equal goes right
            EXPECT_DOUBLE_EQ(forest.Predict(x), WalkNodes(forest, roots, 0.5, x))
                << "depth " << depth << ", trial " << trial;
        }
    }
}

TEST(Gbdt, LearnerRegistryServesIt) {
    Eigen::MatrixXd X;
    Eigen::VectorXd y;
    SmoothRegressionData(200, 10, &X, &y);
    LearnerConfig config;
    config.kind = "gbdt";
    config.gbdt.max_rounds = 50;
    std::unique_ptr<Learner> learner = MakeLearner(config);
    learner->Fit(X, y);
    EXPECT_EQ(learner->Kind(), "gbdt");
    EXPECT_EQ(learner->NumFeatures(), 3);
    EXPECT_LE(learner->UsedSettings().at("rounds"), 50);
    const std::unique_ptr<Learner> loaded =
        LoadLearner("gbdt", learner->UsedSettings(), learner->Save());
    EXPECT_EQ(loaded->Predict(X.row(3).transpose()), learner->Predict(X.row(3).transpose()));
    EXPECT_EQ(loaded->UsedSettings(), learner->UsedSettings());
}

// An installed fit hook gets every "gbdt" learner's fit with its rows and settings; removing it
// restores the library's own fit.
TEST(Gbdt, FitHookReceivesEveryLearnerFit) {
    Eigen::MatrixXd X;
    Eigen::VectorXd y;
    SmoothRegressionData(200, 10, &X, &y);
    LearnerConfig config;
    config.kind = "gbdt";
    config.gbdt.max_rounds = 30;
    int calls = 0;
    const GbdtFitHook previous =
        SetGbdtFitHook([&](const Eigen::MatrixXd& rows, const Eigen::VectorXd& targets,
                           const GbdtConfig& gbdt, int threads) {
            ++calls;
            EXPECT_EQ(rows.rows(), X.rows());
            EXPECT_EQ(gbdt.max_rounds, 30);
            GbdtConfig fewer = gbdt;
            fewer.max_rounds = 3;
            fewer.early_stopping_rounds = 0;
            return GbdtForest::Fit(rows, targets, fewer, threads);
        });
    EXPECT_FALSE(previous);
    std::unique_ptr<Learner> hooked = MakeLearner(config);
    hooked->Fit(X, y);
    EXPECT_EQ(calls, 1);
    EXPECT_EQ(hooked->UsedSettings().at("rounds"), 3);  // the hook's forest
    EXPECT_TRUE(SetGbdtFitHook({}));                    // the hook it replaces
    std::unique_ptr<Learner> own = MakeLearner(config);
    own->Fit(X, y);
    EXPECT_EQ(calls, 1);
    EXPECT_GT(own->UsedSettings().at("rounds"), 3);
}

}  // namespace
}  // namespace frustum3d
