// Step 4's front check: which end of a box is the front. Its cues on a hand-built car whose cabin
// sits behind a long bonnet (mirror images for the two readings), and a check trained on such cars
// that must find the front of held-out ones whatever the learned heading said.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "frustum3d/core/front_choice.hpp"
#include "frustum3d/core/transform.hpp"

namespace frustum3d {
namespace {

constexpr double kPi = std::numbers::pi;

// A car of `points` points along `heading` (object frame), centred at (x, y): a body to the belt
// (0.9 m) over its 4.5 m, and a cabin up to 1.5 m from 0.5 m before the rear end to 1.55 m behind
// the front end: the bonnet is longer than the boot.
Points CarPoints(double heading, double x, double y, int points, std::mt19937_64* rng) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Points car(3, points);
    const double c = std::cos(heading), s = std::sin(heading);
    for (int i = 0; i < points; ++i) {
        const bool cabin = i % 3 == 0;
        const double along = cabin ? -1.75 + 2.45 * u(*rng) : -2.25 + 4.5 * u(*rng);
        const double across = -0.9 + 1.8 * u(*rng);
        const double z = cabin ? 0.9 + 0.6 * u(*rng) : 0.2 + 0.7 * u(*rng);
        car.col(i) << float(x + c * along - s * across), float(y + s * along + c * across),
            float(z);
    }
    return car;
}

ClusterOutline OutlineOfCar(double heading, int points, std::mt19937_64* rng) {
    std::uniform_real_distribution<double> place(-8.0, 8.0);
    ClusterOutline outline;
    OutlineOf(CarPoints(heading, 20.0 + place(*rng), place(*rng), points, rng), 0.3, &outline);
    return outline;
}

TEST(FrontChoice, TheHypothesesAreTheLearnedHeadingAndItsReverse) {
    const auto h = FrontHypotheses(3.0);
    EXPECT_DOUBLE_EQ(h[0], 3.0);
    EXPECT_NEAR(h[1], WrapAngle(3.0 + kPi), 1e-12);
    EXPECT_NEAR(FrontHypotheses(7.0)[0], WrapAngle(7.0), 1e-12);
}

TEST(FrontChoice, OutlineKeepsAnEvenSubsampleAndTheCount) {
    std::mt19937_64 rng(1);
    const Points car = CarPoints(0.0, 10.0, 0.0, 1000, &rng);
    ClusterOutline outline;
    OutlineOf(car, 0.5, &outline);
    EXPECT_EQ(outline.points.cols(), kMaxOutlinePoints);
    EXPECT_EQ(outline.cluster_points, 1000);
    EXPECT_EQ(outline.ego_bearing, 0.5);
    EXPECT_TRUE(outline.points.col(0) == car.col(0));
    EXPECT_TRUE(outline.points.col(1) == car.col(1000 / kMaxOutlinePoints));
    OutlineOf(car.leftCols(5), 0.0, &outline);
    EXPECT_EQ(outline.points.cols(), 5);
    EXPECT_TRUE(outline.points == car.leftCols(5));
}

TEST(FrontChoice, CuesOfTheReverseAreTheMirrorImage) {
    std::mt19937_64 rng(2);
    const double heading = 0.7;
    const ClusterOutline outline = OutlineOfCar(heading, 600, &rng);
    Eigen::Matrix<double, kNumFrontHypotheses, kNumFrontCues> cues;
    FrontCues(outline, heading, &cues);
    // Extents, closeness, the place beside the vehicle, the size and height: the same for both.
    for (const int k : {0, 1, 2, 13, 14, 15, 16, 17})
        EXPECT_NEAR(cues(0, k), cues(1, k), 1e-9) << k;
    // Where the points and the tall part lie along the heading, and the heading itself: mirrored.
    for (const int k : {3, 4, 5, 6, 7, 8, 9, 10, 11, 12}) {
        EXPECT_NEAR(cues(0, k), -cues(1, k), 1e-6) << k;
    }
    // The cabin lies behind the middle, and its gap to the front end (the bonnet, 1.55 m) is
    // longer than to the back end (0.5 m).
    EXPECT_LT(cues(0, 3), -0.05);
    EXPECT_NEAR(cues(0, 8), 1.05, 0.15);
    EXPECT_LT(cues(0, 7), -0.1);  // the front third is lower on average

    ClusterOutline empty;
    EXPECT_THROW(FrontCues(empty, 0.0, &cues), std::invalid_argument);
}

// Rows as Detector::Fit makes them: both readings of each car's learned heading, with their
// angular error. The learned heading is the truth or its reverse at random, so nothing but the
// shape tells the front.
void AddTrainingRows(double truth, double learned, const ClusterOutline& outline,
                     std::vector<Eigen::Matrix<double, 1, kNumFrontCues>>* rows,
                     std::vector<double>* errors) {
    const auto hypotheses = FrontHypotheses(learned);
    Eigen::Matrix<double, kNumFrontHypotheses, kNumFrontCues> cues;
    FrontCues(outline, learned, &cues);
    for (int h = 0; h < kNumFrontHypotheses; ++h) {
        rows->push_back(cues.row(h));
        errors->push_back(std::abs(WrapAngle(hypotheses[size_t(h)] - truth)));
    }
}

TEST(FrontChoice, ALearnedCheckFindsTheFrontOfHeldOutCars) {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> angle(-kPi, kPi);
    std::bernoulli_distribution reversed(0.5);
    std::uniform_int_distribution<int> size(60, 400);
    std::vector<Eigen::Matrix<double, 1, kNumFrontCues>> rows;
    std::vector<double> errors;
    for (int i = 0; i < 400; ++i) {
        const double truth = angle(rng);
        AddTrainingRows(truth, reversed(rng) ? truth + kPi : truth,
                        OutlineOfCar(truth, size(rng), &rng), &rows, &errors);
    }
    Eigen::MatrixXd X(Eigen::Index(rows.size()), kNumFrontCues);
    for (size_t r = 0; r < rows.size(); ++r) X.row(Eigen::Index(r)) = rows[r];
    const Eigen::VectorXd y = Eigen::Map<const Eigen::VectorXd>(errors.data(), X.rows());
    FrontChooser chooser;
    EXPECT_FALSE(chooser.fitted());
    chooser.Fit(X, y, FrontChoiceConfig::DefaultLearner());
    ASSERT_TRUE(chooser.fitted());

    int right = 0, cars = 0;
    for (int i = 0; i < 200; ++i, ++cars) {
        const double truth = angle(rng);
        const double learned = WrapAngle(reversed(rng) ? truth + kPi : truth);
        const ClusterOutline outline = OutlineOfCar(truth, size(rng), &rng);
        const FrontChoice choice = chooser.Choose(learned, outline, 10);
        EXPECT_GE(choice.margin, 0.0);
        // Only ever the learned heading or its reverse: the axis stays.
        EXPECT_NEAR(std::abs(std::sin(choice.heading - learned)), 0.0, 1e-9);
        right += std::abs(WrapAngle(choice.heading - truth)) < 1e-6;
    }
    EXPECT_GE(right, cars * 9 / 10) << right << " of " << cars;

    // Too few points, the check off, or no training: the learned heading as it was.
    const ClusterOutline outline = OutlineOfCar(0.0, 40, &rng);
    EXPECT_EQ(chooser.Choose(kPi / 2, outline, 41).heading, kPi / 2);
    EXPECT_EQ(chooser.Choose(kPi / 2, outline, 41).margin, 0.0);
    EXPECT_EQ(chooser.Choose(kPi / 2, outline, 0).heading, kPi / 2);
    EXPECT_EQ(FrontChooser().Choose(kPi / 2, outline, 10).heading, kPi / 2);
    ClusterOutline counted_but_empty;
    counted_but_empty.cluster_points = 50;
    EXPECT_EQ(chooser.Choose(1.0, counted_but_empty, 10).heading, 1.0);
    EXPECT_EQ(chooser.Choose(1.0, counted_but_empty, 10).margin, 0.0);

    // The model file's path: a chooser rebuilt from its learner's saved parameters chooses alike.
    const FrontChooser rebuilt(LoadLearner(
        chooser.learner()->Kind(), chooser.learner()->UsedSettings(), chooser.learner()->Save()));
    for (int i = 0; i < 20; ++i) {
        const double truth = angle(rng);
        const ClusterOutline car = OutlineOfCar(truth, size(rng), &rng);
        const FrontChoice a = chooser.Choose(truth, car, 10), b = rebuilt.Choose(truth, car, 10);
        EXPECT_EQ(a.heading, b.heading);
        EXPECT_NEAR(a.margin, b.margin, 1e-9);
    }
}

TEST(FrontChoice, BadInputIsRefused) {
    FrontChooser chooser;
    const LearnerConfig learner = FrontChoiceConfig::DefaultLearner();
    EXPECT_THROW(chooser.Fit(Eigen::MatrixXd(0, kNumFrontCues), Eigen::VectorXd(0), learner),
                 std::invalid_argument);
    EXPECT_THROW(chooser.Fit(Eigen::MatrixXd::Zero(4, 3), Eigen::VectorXd::Zero(4), learner),
                 std::invalid_argument);
    EXPECT_THROW(
        chooser.Fit(Eigen::MatrixXd::Zero(4, kNumFrontCues), Eigen::VectorXd::Zero(3), learner),
        std::invalid_argument);
    EXPECT_THROW(FrontChooser(nullptr), std::invalid_argument);
    std::unique_ptr<Learner> other = MakeLearner(learner);
    other->Fit(Eigen::MatrixXd::Random(20, 3), Eigen::VectorXd::Random(20));
    EXPECT_THROW(FrontChooser(std::shared_ptr<const Learner>(std::move(other))),
                 std::invalid_argument);
}

}  // namespace
}  // namespace frustum3d
