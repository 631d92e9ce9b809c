// SVR stage: libsvm training, dense prediction equal to libsvm's own, 'scale' gamma, grid search.

#include <gtest/gtest.h>
#include <svm.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <stdexcept>
#include <vector>

#include "frustum3d/core/learners/svr.hpp"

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

// libsvm's own epsilon-SVR on the same rows, for predictions to compare with.
class LibsvmModel {
  public:
    LibsvmModel(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const SvrConfig& config)
        : nodes_(size_t(X.rows()) * 3),
          rows_(size_t(X.rows())),
          targets_(y.data(), y.data() + y.size()) {
        for (int i = 0; i < X.rows(); ++i) {
            nodes_[size_t(i) * 3 + 0] = {1, X(i, 0)};
            nodes_[size_t(i) * 3 + 1] = {2, X(i, 1)};
            nodes_[size_t(i) * 3 + 2] = {-1, 0.0};
            rows_[size_t(i)] = &nodes_[size_t(i) * 3];
        }
        problem_ = svm_problem{int(X.rows()), targets_.data(), rows_.data()};
        param_.svm_type = EPSILON_SVR;
        param_.kernel_type = RBF;
        param_.gamma = config.gamma;
        param_.C = config.C;
        param_.p = config.epsilon;
        param_.eps = config.tolerance;
        param_.cache_size = 100;
        param_.shrinking = 1;
        model_ = svm_train(&problem_, &param_);
    }
    ~LibsvmModel() { svm_free_and_destroy_model(&model_); }
    LibsvmModel(const LibsvmModel&) = delete;
    LibsvmModel& operator=(const LibsvmModel&) = delete;

    double Predict(const Eigen::Vector2d& x) const {
        const svm_node query[3] = {{1, x[0]}, {2, x[1]}, {-1, 0.0}};
        return svm_predict(model_, query);
    }

  private:
    std::vector<svm_node> nodes_;
    std::vector<svm_node*> rows_;
    std::vector<double> targets_;
    svm_problem problem_{};
    svm_parameter param_{};
    svm_model* model_ = nullptr;
};

TEST(Svr, DensePredictionEqualsLibsvm) {
    Eigen::MatrixXd X;
    Eigen::VectorXd y;
    MakeSineData(150, 3, &X, &y);
    SvrConfig config;
    config.gamma = 0.7;
    const Svr svr = Svr::Fit(X, y, config);
    const LibsvmModel libsvm(X, y, config);
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> u(-4.0, 4.0);
    for (int i = 0; i < 100; ++i) {
        const Eigen::Vector2d x(u(rng), u(rng));
        EXPECT_NEAR(svr.Predict(x), libsvm.Predict(x), 1e-9);
    }
}

// Three targets on the same rows with one gamma: one kernel over the union of their support
// vectors gives each target's libsvm prediction.
TEST(Svr, SharedKernelGivesEachModelsLibsvmPrediction) {
    Eigen::MatrixXd X;
    Eigen::VectorXd y;
    MakeSineData(200, 5, &X, &y);
    SvrConfig config;
    config.gamma = 0.4;
    const Eigen::VectorXd targets[3] = {y, X.col(0).array().square().matrix(),
                                        (X.col(0).array() * X.col(1).array()).matrix()};
    std::vector<Svr> models;
    std::vector<std::unique_ptr<LibsvmModel>> references;
    for (const Eigen::VectorXd& target : targets) {
        models.push_back(Svr::Fit(X, target, config));
        references.push_back(std::make_unique<LibsvmModel>(X, target, config));
    }
    const auto shared = SharedRbfKernel::Of({&models[0], &models[1], &models[2]});
    ASSERT_NE(shared, nullptr);
    EXPECT_EQ(shared->NumModels(), 3);
    long total = 0;
    for (const Svr& model : models) total += model.SupportVectors().cols();
    EXPECT_LT(shared->NumSupportVectors(), total);  // rows shared by several targets count once
    EXPECT_LE(shared->NumSupportVectors(), X.rows());
    Eigen::VectorXd scratch, out(3);
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-4.0, 4.0);
    for (int i = 0; i < 200; ++i) {
        // Half the queries are training rows: a kernel value of 1, where rounding is largest.
        const Eigen::Vector2d x =
            i % 2 == 0 ? Eigen::Vector2d(X.row(i).transpose()) : Eigen::Vector2d(u(rng), u(rng));
        shared->Predict(x, &scratch, out);
        for (int m = 0; m < 3; ++m) {
            const double expected = references[size_t(m)]->Predict(x);
            EXPECT_NEAR(out[m], expected, 1e-9 * std::max(1.0, std::abs(expected)))
                << "model " << m << ", query " << i;
        }
    }
    // Another gamma or an empty model: no shared kernel.
    SvrConfig other = config;
    other.gamma = 0.5;
    const Svr different = Svr::Fit(X, y, other);
    EXPECT_EQ(SharedRbfKernel::Of({&models[0], &different}), nullptr);
    EXPECT_EQ(SharedRbfKernel::Of({}), nullptr);
    EXPECT_THROW(shared->Predict(Eigen::Vector3d(1, 2, 3), &scratch, out), std::invalid_argument);
}

// The kernel matrix computed once (libsvm's precomputed kernel) trains the model libsvm trains
// on the rows themselves: the same support vectors, and predictions equal up to the kernel's
// rounding.
TEST(Svr, SharedGramTrainsLibsvmsModel) {
    Eigen::MatrixXd X, X_test;
    Eigen::VectorXd y, y_test;
    MakeSineData(300, 7, &X, &y);
    MakeSineData(100, 8, &X_test, &y_test);
    SvrConfig config;
    config.gamma = ScaleGamma(X);
    const std::shared_ptr<const RbfGram> gram = RbfGram::Of(X, config.gamma);
    ASSERT_NE(gram, nullptr);
    EXPECT_EQ(gram->Samples(), X.rows());
    const Eigen::VectorXd targets[2] = {y, X.col(1).array().cube().matrix()};
    for (const Eigen::VectorXd& target : targets) {
        const Svr plain = Svr::Fit(X, target, config);
        const Svr shared = Svr::Fit(X, target, config, gram.get());
        ASSERT_EQ(shared.SupportVectors().cols(), plain.SupportVectors().cols());
        EXPECT_EQ(shared.SupportVectors(), plain.SupportVectors());
        EXPECT_EQ(shared.Gamma(), plain.Gamma());
        EXPECT_NEAR(shared.Rho(), plain.Rho(), 1e-9 * std::max(1.0, std::abs(plain.Rho())));
        for (int i = 0; i < X_test.rows(); ++i) {
            const Eigen::VectorXd x = X_test.row(i).transpose();
            const double expected = plain.Predict(x);
            EXPECT_NEAR(shared.Predict(x), expected, 1e-7 * std::max(1.0, std::abs(expected)));
        }
    }
    // A Gram of another gamma or other rows is not used: the plain fit.
    SvrConfig other = config;
    other.gamma = 2.0 * config.gamma;
    const Svr with_mismatch = Svr::Fit(X, y, other, gram.get());
    const Svr reference = Svr::Fit(X, y, other);
    EXPECT_EQ(with_mismatch.Coefficients(), reference.Coefficients());
    EXPECT_EQ(with_mismatch.Rho(), reference.Rho());
    const Svr fewer = Svr::Fit(X_test, y_test, config, gram.get());
    EXPECT_EQ(fewer.Coefficients(), Svr::Fit(X_test, y_test, config).Coefficients());
    // No Gram beyond the size limit, for no rows or gamma <= 0.
    EXPECT_EQ(RbfGram::Of(Eigen::MatrixXd::Zero(RbfGram::kMaxSamples + 1, 1), 1.0), nullptr);
    EXPECT_EQ(RbfGram::Of(Eigen::MatrixXd(0, 2), 1.0), nullptr);
    EXPECT_EQ(RbfGram::Of(X, 0.0), nullptr);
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
