// Step 4's front check: which end of a box is the front. Its cues on a hand-built car whose cabin
// sits behind a long bonnet (mirror images for the two readings), and a check trained on such cars
// that must find the front of held-out ones whatever the learned heading said.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "frustum3d/core/detector/front_choice.hpp"
#include "frustum3d/core/geometry/transform.hpp"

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

// The annotation box of CarPoints' car.
Box3D CarBox(double heading, double x, double y) {
    Box3D box;
    box.center = {x, y, 0.75};
    box.l = 4.5;
    box.w = 1.8;
    box.h = 1.5;
    box.yaw = heading;
    return box;
}

struct CarOutline {
    ClusterOutline outline;
    Box3D box;  ///< the car's box, heading the truth
    /// The box as learned: turned end for end or not, the axis and centre unchanged.
    Box3D Learned(double learned) const {
        Box3D b = box;
        b.yaw = learned;
        return b;
    }
};

CarOutline OutlineOfCar(double heading, int points, std::mt19937_64* rng) {
    std::uniform_real_distribution<double> place(-8.0, 8.0);
    CarOutline car;
    const double x = 20.0 + place(*rng), y = place(*rng);
    OutlineOf(CarPoints(heading, x, y, points, rng), 0.3, &car.outline);
    car.box = CarBox(heading, x, y);
    return car;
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

// A car the image's border cuts behind its cabin: the frustum's cluster holds the boot and the
// cabin, the scan's grown points the bonnet. Only the setbacks read the grown points.
TEST(FrontChoice, TheGrownPointsShowTheCutEndToTheSetbacksOnly) {
    std::mt19937_64 rng(8);
    const double heading = 0.4, x = 6.0, y = 4.0;
    const Box3D box = CarBox(heading, x, y);
    const Points all = CarPoints(heading, x, y, 3000, &rng);
    const double c = std::cos(heading), s = std::sin(heading);
    std::vector<Eigen::Index> seen, cut;
    for (Eigen::Index i = 0; i < all.cols(); ++i) {
        const double along = c * (all(0, i) - x) + s * (all(1, i) - y);
        (along < 0.3 ? seen : cut).push_back(i);
    }
    ASSERT_GT(cut.size(), size_t(kMaxOutlinePoints));
    Points cluster(3, Eigen::Index(seen.size()));
    for (size_t k = 0; k < seen.size(); ++k) cluster.col(Eigen::Index(k)) = all.col(seen[k]);
    OutlinePoints grown(3, kMaxOutlinePoints);
    for (Eigen::Index k = 0; k < kMaxOutlinePoints; ++k)
        grown.col(k) = all.col(cut[size_t(k) * cut.size() / kMaxOutlinePoints]);

    ClusterOutline alone, with_grown;
    OutlineOf(cluster, 0.2, &alone);
    OutlineOf(cluster, 0.2, &with_grown, &grown);
    EXPECT_TRUE(with_grown.points == alone.points);  // the other cues' points are the cluster's
    EXPECT_TRUE(with_grown.grown == grown);
    EXPECT_EQ(with_grown.cluster_points, int(seen.size()));
    EXPECT_EQ(alone.grown.cols(), 0);

    // Cut, the front end shows only the cabin's end: no bonnet's setback. Grown, it does.
    const CabinSetbacks cut_short = CabinSetbacksOf(alone, box);
    const CabinSetbacks whole = CabinSetbacksOf(with_grown, box);
    ASSERT_TRUE(cut_short.read && whole.read);
    EXPECT_LT(cut_short.front, 0.5);
    EXPECT_NEAR(whole.front, 1.55, 0.25);
    EXPECT_NEAR(whole.back, 0.5, 0.25);
    EXPECT_NEAR(whole.front_gap, 0.0, 0.15);
    EXPECT_GT(cut_short.front_gap, 1.5);

    // The cues other than the setbacks and gaps (18-21) are those of the cluster alone.
    Eigen::Matrix<double, kNumFrontHypotheses, kNumFrontCues> a, b;
    FrontCues(alone, box, &a);
    FrontCues(with_grown, box, &b);
    EXPECT_TRUE(a.leftCols(18) == b.leftCols(18));
    EXPECT_FALSE(a.rightCols(4) == b.rightCols(4));
}

TEST(FrontChoice, CuesOfTheReverseAreTheMirrorImage) {
    std::mt19937_64 rng(2);
    const double heading = 0.7;
    const CarOutline car = OutlineOfCar(heading, 600, &rng);
    Eigen::Matrix<double, kNumFrontHypotheses, kNumFrontCues> cues;
    FrontCues(car.outline, car.box, &cues);
    // Extents, closeness, the place beside the vehicle, the size and height: the same for both.
    for (const int k : {0, 1, 2, 13, 14, 15, 16, 17})
        EXPECT_NEAR(cues(0, k), cues(1, k), 1e-9) << k;
    // The setbacks and gaps at the front and the back: swapped.
    for (const auto& [front, back] : {std::pair{18, 19}, std::pair{20, 21}}) {
        EXPECT_EQ(cues(0, front), cues(1, back)) << front;
        EXPECT_EQ(cues(0, back), cues(1, front)) << back;
    }
    EXPECT_GT(cues(0, 18), cues(0, 19) + 0.5);  // the bonnet's setback exceeds the boot's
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
    EXPECT_THROW(FrontCues(empty, Box3D{}, &cues), std::invalid_argument);
}

// CarPoints' car in its box: the body reaches 2.25 m to both ends, the cabin ends 0.70 m before
// the front (a bonnet's setback of 1.55 m) and 1.75 m behind the middle (a boot's 0.5 m).
TEST(FrontChoice, CabinSetbacksMeasureTheBonnetAndTheBoot) {
    std::mt19937_64 rng(5);
    const double heading = -2.4, x = 14.0, y = -3.0;
    const Box3D box = CarBox(heading, x, y);
    ClusterOutline outline;
    OutlineOf(CarPoints(heading, x, y, 2000, &rng), 0.0, &outline);
    const CabinSetbacks side = CabinSetbacksOf(outline, box);
    ASSERT_TRUE(side.read);
    // From the outline's 128 points, a cabin of some 20 above 3/4 of the height: ends within
    // about a tenth of its 2.45 m.
    EXPECT_NEAR(side.front, 1.55, 0.25);
    EXPECT_NEAR(side.back, 0.5, 0.25);
    EXPECT_GT(side.front - side.back, 0.6);
    EXPECT_NEAR(side.front_gap, 0.0, 0.15);
    EXPECT_NEAR(side.back_gap, 0.0, 0.15);
    // The box turned end for end reads the same car from its other end.
    Box3D reversed = box;
    reversed.yaw = WrapAngle(heading + kPi);
    const CabinSetbacks turned = CabinSetbacksOf(outline, reversed);
    EXPECT_NEAR(turned.front, side.back, 1e-5);
    EXPECT_NEAR(turned.back, side.front, 1e-5);

    // Seen end-on from the front: the bumper's face and the windscreen only. The front's setback
    // stays; the unseen back reads below zero, its body far from the box's end.
    const double c = std::cos(heading), s = std::sin(heading);
    Points front_view(3, 0);
    const Points all = CarPoints(heading, x, y, 4000, &rng);
    std::vector<Eigen::Index> kept;
    for (Eigen::Index i = 0; i < all.cols(); ++i) {
        const double along = c * (all(0, i) - x) + s * (all(1, i) - y);
        const bool cabin = all(2, i) > 0.9;
        if ((cabin && along > 0.55) || (!cabin && along > 2.1)) kept.push_back(i);
    }
    front_view.resize(3, Eigen::Index(kept.size()));
    for (size_t k = 0; k < kept.size(); ++k) front_view.col(Eigen::Index(k)) = all.col(kept[k]);
    OutlineOf(front_view, 0.0, &outline);
    const CabinSetbacks end_on = CabinSetbacksOf(outline, box);
    ASSERT_TRUE(end_on.read);
    EXPECT_NEAR(end_on.front, 1.55, 0.25);
    EXPECT_LT(end_on.back, 0.0);
    EXPECT_GT(end_on.back_gap, 4.0);
    EXPECT_NEAR(end_on.front_gap, 0.0, 0.15);

    // A taller neighbour beside the box (3 m to its left) is not the car's.
    Points with_neighbour = CarPoints(heading, x, y, 120, &rng);
    const Points neighbour = CarPoints(heading, x - 3.0 * s, y + 3.0 * c, 120, &rng);
    with_neighbour.conservativeResize(3, 240);
    with_neighbour.rightCols(120) = neighbour;
    with_neighbour.rightCols(120).row(2).array() += 0.8f;
    OutlineOf(with_neighbour.leftCols(120), 0.0, &outline);
    const CabinSetbacks alone = CabinSetbacksOf(outline, box);
    ClusterOutline both;
    both.points = with_neighbour.leftCols(120);  // the car's points first ...
    both.points.conservativeResize(3, kMaxOutlinePoints);
    both.points.rightCols(kMaxOutlinePoints - 120) =
        with_neighbour.middleCols(120, kMaxOutlinePoints - 120);  // ... then the neighbour's
    const CabinSetbacks beside = CabinSetbacksOf(both, box);
    EXPECT_EQ(beside.front, alone.front);
    EXPECT_EQ(beside.back, alone.back);

    // Nothing to read: a flat cluster, a body without a cabin, no points in the footprint.
    Points flat = CarPoints(heading, x, y, 50, &rng);
    flat.row(2).setConstant(0.5f);
    OutlineOf(flat, 0.0, &outline);
    CabinSetbacks none = CabinSetbacksOf(outline, box);
    EXPECT_FALSE(none.read);
    EXPECT_EQ(none.front, 0.0);
    EXPECT_EQ(none.back, 0.0);
    EXPECT_EQ(none.front_gap, box.l);
    EXPECT_EQ(none.back_gap, box.l);
    Points body_only = CarPoints(heading, x, y, 60, &rng);
    body_only.col(0).z() = 1.5f;  // one point above the belt: no cabin of two
    for (Eigen::Index i = 1; i < body_only.cols(); ++i)
        body_only(2, i) = std::min(body_only(2, i), 0.6f);
    OutlineOf(body_only, 0.0, &outline);
    EXPECT_FALSE(CabinSetbacksOf(outline, box).read);
    Box3D elsewhere = box;
    elsewhere.center.x() += 20.0;
    OutlineOf(CarPoints(heading, x, y, 50, &rng), 0.0, &outline);
    EXPECT_FALSE(CabinSetbacksOf(outline, elsewhere).read);
}

// Rows as Detector::Fit makes them: both readings of each car's learned heading, with their
// angular error. The learned heading is the truth or its reverse at random, so nothing but the
// shape tells the front.
void AddTrainingRows(double truth, double learned, const CarOutline& car,
                     std::vector<Eigen::Matrix<double, 1, kNumFrontCues>>* rows,
                     std::vector<double>* errors) {
    const auto hypotheses = FrontHypotheses(learned);
    Eigen::Matrix<double, kNumFrontHypotheses, kNumFrontCues> cues;
    FrontCues(car.outline, car.Learned(learned), &cues);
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
        const CarOutline car = OutlineOfCar(truth, size(rng), &rng);
        const FrontChoice choice = chooser.Choose(car.Learned(learned), car.outline, 10);
        EXPECT_GE(choice.margin, 0.0);
        // Only ever the learned heading or its reverse: the axis stays.
        EXPECT_NEAR(std::abs(std::sin(choice.heading - learned)), 0.0, 1e-9);
        right += std::abs(WrapAngle(choice.heading - truth)) < 1e-6;
    }
    EXPECT_GE(right, cars * 9 / 10) << right << " of " << cars;

    // Too few points, the check off, or no training: the learned heading as it was.
    const CarOutline small = OutlineOfCar(0.0, 40, &rng);
    const Box3D sideways = small.Learned(kPi / 2);
    EXPECT_EQ(chooser.Choose(sideways, small.outline, 41).heading, kPi / 2);
    EXPECT_EQ(chooser.Choose(sideways, small.outline, 41).margin, 0.0);
    EXPECT_EQ(chooser.Choose(sideways, small.outline, 0).heading, kPi / 2);
    EXPECT_EQ(FrontChooser().Choose(sideways, small.outline, 10).heading, kPi / 2);
    ClusterOutline counted_but_empty;
    counted_but_empty.cluster_points = 50;
    EXPECT_EQ(chooser.Choose(small.Learned(1.0), counted_but_empty, 10).heading, 1.0);
    EXPECT_EQ(chooser.Choose(small.Learned(1.0), counted_but_empty, 10).margin, 0.0);

    // The model file's path: a chooser rebuilt from its learner's saved parameters chooses alike.
    const FrontChooser rebuilt(LoadLearner(
        chooser.learner()->Kind(), chooser.learner()->UsedSettings(), chooser.learner()->Save()));
    for (int i = 0; i < 20; ++i) {
        const double truth = angle(rng);
        const CarOutline car = OutlineOfCar(truth, size(rng), &rng);
        const FrontChoice a = chooser.Choose(car.box, car.outline, 10),
                          b = rebuilt.Choose(car.box, car.outline, 10);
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
    try {
        FrontChooser chooser_of_three(std::shared_ptr<const Learner>(std::move(other)));
        ADD_FAILURE() << "a learner of 3 cues was taken";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("takes 22 cues, this one 3"), std::string::npos)
            << e.what();
        EXPECT_NE(std::string(e.what()).find("retrain"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace frustum3d
