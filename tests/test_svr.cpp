// SVR stage: libsvm training, dense prediction equal to libsvm's own, 'scale' gamma, grid search.

#include <gtest/gtest.h>
#include <svm.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "frustum3d/core/svr.hpp"

namespace frustum3d {
namespace {

void MakeSineData(int n, uint64_t seed, Eigen::MatrixXd* X, Eigen::VectorXd* y) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-3.0, 3.0);
    X->resize(n, 2);
    y->resize(n);
    for (int i = 0; i < n; ++i) {
        (*X)(i, 0) = u(rng);
        (*X)(i, 1) = u(rng);
        (*y)[i] = std::sin((*X)(i, 0)) + 0.5 * (*X)(i, 1);
    }
}

TEST(Svr, ScaleGammaMatchesScikitLearnDefinition) {
    Eigen::MatrixXd X(2, 2);
    X << 0, 2, 4, 6;  // entries 0, 2, 4, 6: mean 3, variance 5
    EXPECT_NEAR(ScaleGamma(X), 1.0 / (2 * 5.0), 1e-15);
    EXPECT_EQ(ScaleGamma(Eigen::MatrixXd::Constant(3, 4, 2.0)), 1.0);
    EXPECT_EQ(ScaleGamma(Eigen::MatrixXd()), 1.0);
}

TEST(Svr, FitsASmoothFunction) {
    Eigen::MatrixXd X, X_test;
    Eigen::VectorXd y, y_test;
    MakeSineData(400, 1, &X, &y);
    MakeSineData(200, 2, &X_test, &y_test);
    const Svr svr = Svr::Fit(X, y, SvrConfig{});
    double squared = 0.0;
    for (int i = 0; i < X_test.rows(); ++i) {
        const double e = svr.Predict(X_test.row(i).transpose()) - y_test[i];
        squared += e * e;
    }
    EXPECT_LT(std::sqrt(squared / X_test.rows()), 0.05);
    EXPECT_GT(svr.SupportVectors().cols(), 0);
    EXPECT_EQ(svr.NumFeatures(), 2);
}

TEST(Svr, DensePredictionEqualsLibsvm) {
    Eigen::MatrixXd X;
    Eigen::VectorXd y;
    MakeSineData(150, 3, &X, &y);
    SvrConfig config;
    config.gamma = 0.7;
    const Svr svr = Svr::Fit(X, y, config);
    // The same problem trained by libsvm directly, then predicted by libsvm.
    std::vector<svm_node> nodes(size_t(X.rows()) * 3);
    std::vector<svm_node*> rows(X.rows());
    std::vector<double> targets(y.data(), y.data() + y.size());
    for (int i = 0; i < X.rows(); ++i) {
        nodes[i * 3 + 0] = {1, X(i, 0)};
        nodes[i * 3 + 1] = {2, X(i, 1)};
        nodes[i * 3 + 2] = {-1, 0.0};
        rows[i] = &nodes[i * 3];
    }
    svm_problem problem{int(X.rows()), targets.data(), rows.data()};
    svm_parameter param{};
    param.svm_type = EPSILON_SVR;
    param.kernel_type = RBF;
    param.gamma = 0.7;
    param.C = config.C;
    param.p = config.epsilon;
    param.eps = config.tolerance;
    param.cache_size = 100;
    param.shrinking = 1;
    svm_model* model = svm_train(&problem, &param);
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> u(-4.0, 4.0);
    for (int i = 0; i < 100; ++i) {
        const Eigen::Vector2d x(u(rng), u(rng));
        const svm_node query[3] = {{1, x[0]}, {2, x[1]}, {-1, 0.0}};
        EXPECT_NEAR(svr.Predict(x), svm_predict(model, query), 1e-9);
    }
    svm_free_and_destroy_model(&model);
}

TEST(Svr, RoundTripsThroughParameters) {
    Eigen::MatrixXd X;
    Eigen::VectorXd y;
    MakeSineData(80, 4, &X, &y);
    const Svr svr = Svr::Fit(X, y, SvrConfig{});
    const Svr copy =
        Svr::FromParameters(svr.SupportVectors(), svr.Coefficients(), svr.Rho(), svr.Gamma());
    const Eigen::Vector2d x(0.3, -1.2);
    EXPECT_EQ(copy.Predict(x), svr.Predict(x));
    EXPECT_THROW(Svr::FromParameters(svr.SupportVectors(), Eigen::VectorXd(1), 0.0, 1.0),
                 std::invalid_argument);
    EXPECT_THROW(Svr::FromParameters(svr.SupportVectors(), svr.Coefficients(), 0.0, -1.0),
                 std::invalid_argument);
}

TEST(Svr, RejectsBadInput) {
    EXPECT_THROW(Svr::Fit(Eigen::MatrixXd(0, 3), Eigen::VectorXd(0), {}), std::invalid_argument);
    EXPECT_THROW(Svr::Fit(Eigen::MatrixXd::Zero(3, 2), Eigen::VectorXd::Zero(2), {}),
                 std::invalid_argument);
    Eigen::MatrixXd X = Eigen::MatrixXd::Zero(3, 2);
    X(1, 1) = std::nan("");
    EXPECT_THROW(Svr::Fit(X, Eigen::VectorXd::Zero(3), {}), std::invalid_argument);
    SvrConfig bad;
    bad.C = -1.0;
    EXPECT_THROW(Svr::Fit(Eigen::MatrixXd::Identity(3, 3), Eigen::VectorXd::Ones(3), bad),
                 std::invalid_argument);
    // A single sample is a valid (constant) model.
    const Svr one = Svr::Fit(Eigen::MatrixXd::Ones(1, 2), Eigen::VectorXd::Constant(1, 5.0), {});
    EXPECT_TRUE(std::isfinite(one.Predict(Eigen::Vector2d(1, 1))));
}

TEST(Svr, GridSearchPrefersTheRightTubeWidth) {
    Eigen::MatrixXd X;
    Eigen::VectorXd y;
    MakeSineData(200, 5, &X, &y);
    SvrGridSearchConfig grid;
    grid.C = {10.0};
    grid.epsilon = {0.01, 1.5};  // a tube wider than most of the signal cannot fit it
    grid.gamma_factor = {1.0};
    grid.folds = 4;
    const auto result = GridSearchSvr(X, y, SvrConfig{}, grid, 2);
    ASSERT_EQ(result.cv_mse.size(), 2u);
    EXPECT_DOUBLE_EQ(result.best.epsilon, 0.01);
    EXPECT_LT(result.cv_mse[0], result.cv_mse[1]);
    EXPECT_NEAR(result.best.gamma, ScaleGamma(X), 1e-15);
    // Deterministic for a seed.
    const auto again = GridSearchSvr(X, y, SvrConfig{}, grid, 1);
    EXPECT_NEAR(again.cv_mse[0], result.cv_mse[0], 1e-12);
}

}  // namespace
}  // namespace frustum3d
