// MinMaxScaler, StandardScaler and Pca: hand-computed cases (scikit-learn's documented PCA
// example), properties on random data, rank-deficient fits, single-sample transforms,
// serialization.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "frustum3d/core/learners/pca.hpp"
#include "frustum3d/core/learners/scaler.hpp"

namespace frustum3d {
namespace {

// Correlated random data: n samples of d features with very different scales and offsets.
Eigen::MatrixXd RandomData(int n, int d, uint32_t seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> normal;
    Eigen::MatrixXd latent(n, d);
    for (int i = 0; i < n; ++i) {
        for (int j = 0; j < d; ++j) latent(i, j) = normal(rng);
    }
    Eigen::MatrixXd mix(d, d);
    for (int i = 0; i < d; ++i) {
        for (int j = 0; j < d; ++j) mix(i, j) = normal(rng) * double(j + 1);
    }
    Eigen::RowVectorXd offset(d);
    for (int j = 0; j < d; ++j) offset[j] = 10.0 * normal(rng);
    return (latent * mix).rowwise() + offset;
}

// --- MinMaxScaler ---------------------------------------------------------------------------

TEST(MinMaxScaler, HandComputedIncludingAConstantColumn) {
    Eigen::MatrixXd X(3, 3);
    X << 1, 10, 5,  //
        3, 20, 5,   //
        2, 15, 5;
    MinMaxScaler scaler;
    scaler.Fit(X);
    Eigen::MatrixXd expected(3, 3);
    expected << 0, 0, 0,  //
        1, 1, 0,          //
        0.5, 0.5, 0;
    EXPECT_TRUE(scaler.Transform(X).isApprox(expected, 1e-15));
    EXPECT_EQ(scaler.scale()[2], 1.0);
    // Out of the training range: no clipping; a constant column shifts by its training value.
    Eigen::MatrixXd test(1, 3);
    test << 5, 0, 7;
    Eigen::RowVector3d out = scaler.Transform(test).row(0);
    EXPECT_NEAR(out[0], 2.0, 1e-15);
    EXPECT_NEAR(out[1], -1.0, 1e-15);
    EXPECT_NEAR(out[2], 2.0, 1e-15);
}

TEST(MinMaxScaler, SingleSampleMatchesTheMatrixOnRowsAndVectors) {
    const Eigen::MatrixXd X = RandomData(30, 6, 1);
    MinMaxScaler scaler;
    scaler.Fit(X.topRows(20));
    const Eigen::MatrixXd all = scaler.Transform(X);
    Eigen::MatrixXd rows(X.rows(), X.cols());
    for (int i = 0; i < X.rows(); ++i) scaler.Transform(X.row(i), rows.row(i));  // strided
    EXPECT_TRUE(rows.isApprox(all, 1e-15));
    const Eigen::VectorXd x = X.row(25).transpose();
    Eigen::VectorXd y(6);
    scaler.Transform(x, y);
    EXPECT_TRUE(y.transpose().isApprox(all.row(25), 1e-15));
    // The training rows land in [0, 1] with both ends reached in every column.
    const Eigen::MatrixXd train = all.topRows(20);
    EXPECT_NEAR(train.minCoeff(), 0.0, 1e-15);
    EXPECT_NEAR(train.maxCoeff(), 1.0, 1e-15);
    EXPECT_TRUE((train.colwise().maxCoeff().array() > 1.0 - 1e-15).all());
}

TEST(MinMaxScaler, FromParametersRoundTripsAndValidates) {
    const Eigen::MatrixXd X = RandomData(10, 4, 2);
    MinMaxScaler fitted;
    fitted.Fit(X);
    const MinMaxScaler loaded = MinMaxScaler::FromParameters(fitted.data_min(), fitted.data_max());
    EXPECT_EQ(loaded.Transform(X), fitted.Transform(X));
    EXPECT_THROW(MinMaxScaler::FromParameters(Eigen::Vector2d(0, 1), Eigen::Vector2d(1, 0)),
                 std::invalid_argument);
    EXPECT_THROW(MinMaxScaler::FromParameters(Eigen::Vector2d(0, 1), Eigen::Vector3d(1, 2, 3)),
                 std::invalid_argument);
    MinMaxScaler unfitted;
    EXPECT_FALSE(unfitted.fitted());
    EXPECT_THROW(unfitted.Transform(X), std::invalid_argument);
    EXPECT_THROW(fitted.Transform(Eigen::MatrixXd(2, 3)), std::invalid_argument);
    EXPECT_THROW(unfitted.Fit(Eigen::MatrixXd(0, 3)), std::invalid_argument);
    Eigen::MatrixXd nan = X;
    nan(1, 1) = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(unfitted.Fit(nan), std::invalid_argument);
}

// --- StandardScaler -------------------------------------------------------------------------

TEST(StandardScaler, HandComputedWithPopulationStd) {
    Eigen::MatrixXd X(4, 2);
    X << 1, 7,  //
        2, 7,   //
        3, 7,   //
        4, 7;
    StandardScaler scaler;
    scaler.Fit(X);
    EXPECT_DOUBLE_EQ(scaler.mean()[0], 2.5);
    EXPECT_DOUBLE_EQ(scaler.scale()[0], std::sqrt(1.25));  // ddof = 0
    EXPECT_DOUBLE_EQ(scaler.mean()[1], 7.0);
    EXPECT_DOUBLE_EQ(scaler.scale()[1], 1.0);  // constant column
    const Eigen::MatrixXd Z = scaler.Transform(X);
    const double s = std::sqrt(1.25);
    EXPECT_NEAR(Z(0, 0), -1.5 / s, 1e-15);
    EXPECT_NEAR(Z(3, 0), 1.5 / s, 1e-15);
    EXPECT_TRUE(Z.col(1).isZero(0.0));
}

TEST(StandardScaler, RandomColumnsGetZeroMeanAndUnitVariance) {
    const Eigen::MatrixXd X = RandomData(200, 5, 3);
    StandardScaler scaler;
    scaler.Fit(X);
    const Eigen::MatrixXd Z = scaler.Transform(X);
    EXPECT_LT(Z.colwise().mean().cwiseAbs().maxCoeff(), 1e-12);
    const Eigen::RowVectorXd variance = Z.array().square().colwise().mean();
    EXPECT_TRUE(variance.isApprox(Eigen::RowVectorXd::Ones(5), 1e-12));
    Eigen::VectorXd z(5);
    scaler.Transform(X.row(17), z);
    EXPECT_TRUE(z.transpose().isApprox(Z.row(17), 1e-14));
}

TEST(StandardScaler, RoundingNoiseColumnIsConstant) {
    Eigen::MatrixXd X(2, 1);
    X << 0.1, std::nextafter(0.1, 1.0);
    StandardScaler scaler;
    scaler.Fit(X);
    EXPECT_EQ(scaler.scale()[0], 1.0);
    EXPECT_LT(scaler.Transform(X).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(StandardScaler, FromParametersRoundTripsAndValidates) {
    const Eigen::MatrixXd X = RandomData(10, 3, 4);
    StandardScaler fitted;
    fitted.Fit(X);
    const StandardScaler loaded = StandardScaler::FromParameters(fitted.mean(), fitted.scale());
    EXPECT_EQ(loaded.Transform(X), fitted.Transform(X));
    EXPECT_THROW(StandardScaler::FromParameters(Eigen::Vector2d(0, 1), Eigen::Vector2d(1, 0)),
                 std::invalid_argument);
    Eigen::VectorXd out(2);
    EXPECT_THROW(fitted.Transform(Eigen::Vector2d(1, 2), out), std::invalid_argument);
}

// --- Pca --------------------------------------------------------------------------------------

// scikit-learn's PCA documentation example: explained_variance_ratio_ = [0.99244289, 0.00755711],
// singular_values_ = [6.30061232, 0.54980396].
TEST(Pca, ScikitLearnDocumentationExample) {
    Eigen::MatrixXd X(6, 2);
    X << -1, -1, -2, -1, -3, -2, 1, 1, 2, 1, 3, 2;
    Pca pca;
    pca.Fit(X, 2);
    ASSERT_EQ(pca.components_count(), 2);
    EXPECT_EQ(pca.rank(), 2);
    // Covariance [[5.6, 3.6], [3.6, 2.4]]: eigenvalues 4 +- sqrt(15.52).
    const Eigen::VectorXd& variance = pca.explained_variance();
    EXPECT_NEAR(variance[0], 4.0 + std::sqrt(15.52), 1e-12);
    EXPECT_NEAR(variance[1], 4.0 - std::sqrt(15.52), 1e-12);
    EXPECT_NEAR(variance[0] / variance.sum(), 0.99244289, 1e-8);
    EXPECT_NEAR(std::sqrt(variance[0] * 5.0), 6.30061232, 1e-8);
    EXPECT_NEAR(std::sqrt(variance[1] * 5.0), 0.54980396, 1e-8);
    // First component along (3.6, lambda1 - 5.6); signs by the largest-magnitude-positive rule.
    const Eigen::Vector2d first = Eigen::Vector2d(3.6, variance[0] - 5.6).normalized();
    EXPECT_TRUE(pca.components().row(0).transpose().isApprox(first, 1e-12));
    EXPECT_TRUE(pca.components().row(1).transpose().isApprox(Eigen::Vector2d(-first.y(), first.x()),
                                                             1e-12));
    // Scores: projections on the components (the data are already centred).
    const Eigen::MatrixXd Z = pca.Transform(X);
    EXPECT_NEAR(Z(2, 0), -3.0 * first.x() - 2.0 * first.y(), 1e-12);
}

TEST(Pca, PropertiesOnRandomData) {
    const int d = 8;
    const Eigen::MatrixXd X = RandomData(60, d, 5);
    Pca pca;
    pca.Fit(X, d);
    const Eigen::MatrixXd& C = pca.components();
    EXPECT_TRUE((C * C.transpose()).isApprox(Eigen::MatrixXd::Identity(d, d), 1e-12));
    const Eigen::VectorXd& variance = pca.explained_variance();
    for (int i = 1; i < d; ++i) EXPECT_GE(variance[i - 1], variance[i]);
    EXPECT_GT(variance[d - 1], 0.0);
    for (int i = 0; i < d; ++i) {
        Eigen::Index lead = 0;
        C.row(i).cwiseAbs().maxCoeff(&lead);
        EXPECT_GT(C(i, lead), 0.0) << "sign convention, component " << i;
    }
    // Scores: zero mean, uncorrelated, with the explained variances (n - 1 denominator).
    const Eigen::MatrixXd Z = pca.Transform(X);
    EXPECT_LT(Z.colwise().mean().cwiseAbs().maxCoeff(), 1e-10);
    const Eigen::MatrixXd score_covariance = Z.transpose() * Z / double(X.rows() - 1);
    EXPECT_TRUE(score_covariance.isApprox(Eigen::MatrixXd(variance.asDiagonal()), 1e-10));
    // All components: exact reconstruction.
    EXPECT_TRUE(pca.InverseTransform(Z).isApprox(X, 1e-12));
    // Single sample = matrix row, also for an unseen sample.
    const Eigen::MatrixXd test = RandomData(5, d, 6);
    const Eigen::MatrixXd Zt = pca.Transform(test);
    Eigen::VectorXd z(d);
    for (int i = 0; i < test.rows(); ++i) {
        pca.Transform(test.row(i), z);
        EXPECT_TRUE(z.transpose().isApprox(Zt.row(i), 1e-12));
    }
    // Fewer components are the leading rows of the full fit.
    Pca three;
    three.Fit(X, 3);
    EXPECT_TRUE(three.components().isApprox(C.topRows(3), 1e-10));
    EXPECT_TRUE(three.Transform(X).isApprox(Z.leftCols(3), 1e-10));
}

TEST(Pca, MoreComponentsThanTheDataSupportAreZero) {
    // 3 samples span at most 2 centred directions, whatever the 5 features.
    const Eigen::MatrixXd X = RandomData(3, 5, 7);
    Pca pca;
    pca.Fit(X, 4);
    EXPECT_EQ(pca.components_count(), 4);
    EXPECT_EQ(pca.rank(), 2);
    EXPECT_TRUE(pca.components().bottomRows(2).isZero(0.0));
    EXPECT_TRUE(pca.explained_variance().tail(2).isZero(0.0));
    const Eigen::MatrixXd Z = pca.Transform(RandomData(4, 5, 8));
    EXPECT_EQ(Z.cols(), 4);
    EXPECT_TRUE(Z.rightCols(2).isZero(0.0));
    // The two real components still reconstruct the training data exactly.
    EXPECT_TRUE(pca.InverseTransform(pca.Transform(X)).isApprox(X, 1e-10));

    // More components than features; and a duplicated column lowers the rank by one.
    Eigen::MatrixXd Y = RandomData(20, 3, 9);
    Y.col(2) = Y.col(0);
    Pca wide;
    wide.Fit(Y, 5);
    EXPECT_EQ(wide.components_count(), 5);
    EXPECT_EQ(wide.rank(), 2);
    EXPECT_TRUE(wide.InverseTransform(wide.Transform(Y)).isApprox(Y, 1e-10));

    // Identical rows: nothing to explain.
    Pca flat;
    flat.Fit(Eigen::RowVector3d(0.1, 2.0, -3.0).replicate(6, 1), 2);
    EXPECT_EQ(flat.rank(), 0);
    EXPECT_TRUE(flat.Transform(RandomData(2, 3, 10)).isZero(0.0));
}

TEST(Pca, FromParametersRoundTripsAndValidates) {
    const Eigen::MatrixXd X = RandomData(30, 6, 11);
    Pca fitted;
    fitted.Fit(X, 3);
    const Pca loaded =
        Pca::FromParameters(fitted.mean(), fitted.components(), fitted.explained_variance());
    EXPECT_EQ(loaded.Transform(X), fitted.Transform(X));
    EXPECT_EQ(loaded.rank(), 3);
    EXPECT_THROW(Pca::FromParameters(fitted.mean(), fitted.components().leftCols(5),
                                     fitted.explained_variance()),
                 std::invalid_argument);
    EXPECT_THROW(Pca::FromParameters(fitted.mean(), fitted.components(), Eigen::VectorXd(2)),
                 std::invalid_argument);
    Pca pca;
    EXPECT_THROW(pca.Fit(X, 0), std::invalid_argument);
    EXPECT_THROW(pca.Fit(Eigen::MatrixXd(0, 4), 2), std::invalid_argument);
    EXPECT_FALSE(pca.fitted());
    EXPECT_THROW(pca.Transform(X), std::invalid_argument);
    Eigen::VectorXd out(3);
    EXPECT_THROW(fitted.Transform(Eigen::VectorXd::Zero(5), out), std::invalid_argument);
}

}  // namespace
}  // namespace frustum3d
