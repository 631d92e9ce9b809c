// Step 4's axis check: the heading's axis from the cluster's rectangle. The hypotheses (the learned
// axis, the rectangle's long and short edge), their cues on a hand-built car, and a check trained
// on cars whose learned axis is random that must find the true edge of held-out ones.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "frustum3d/core/detector/axis_choice.hpp"
#include "frustum3d/core/geometry/transform.hpp"

namespace frustum3d {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kCarLength = 4.5, kCarWidth = 1.8, kCarHeight = 1.5;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A 4.5 x 1.8 m car in the object frame (x along the frustum's ray, the sensor at the origin),
// centred at (x, y) with heading `heading`, as the LiDAR sees it: `n` points spread evenly by arc
// length over the faces whose outward normal points at the sensor, moved across their face by
// noise uniform in +-2 cm, at heights of 0.3 to 1.4 m.
Points SeenCar(double x, double y, double heading, int n, std::mt19937_64* rng) {
    const Eigen::Vector2d centre(x, y), along(std::cos(heading), std::sin(heading)),
        across(-along.y(), along.x());
    std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> faces;
    for (const double side : {-1.0, 1.0}) {
        const Eigen::Vector2d long_mid = centre + side * 0.5 * kCarWidth * across;
        if ((side * across).dot(-long_mid) > 0.0) {
            faces.push_back(
                {long_mid - 0.5 * kCarLength * along, long_mid + 0.5 * kCarLength * along});
        }
        const Eigen::Vector2d short_mid = centre + side * 0.5 * kCarLength * along;
        if ((side * along).dot(-short_mid) > 0.0) {
            faces.push_back(
                {short_mid - 0.5 * kCarWidth * across, short_mid + 0.5 * kCarWidth * across});
        }
    }
    double total = 0.0;
    for (const auto& [a, b] : faces) total += (b - a).norm();
    std::uniform_real_distribution<double> noise(-0.02, 0.02), height(0.3, 1.4);
    Points points(3, n);
    for (int i = 0; i < n; ++i) {
        double t = (i + 0.5) * total / n;
        size_t k = 0;
        while (k + 1 < faces.size() && t > (faces[k].second - faces[k].first).norm()) {
            t -= (faces[k].second - faces[k].first).norm();
            ++k;
        }
        const Eigen::Vector2d dir = (faces[k].second - faces[k].first).normalized();
        const Eigen::Vector2d q =
            faces[k].first + t * dir + noise(*rng) * Eigen::Vector2d(-dir.y(), dir.x());
        points.col(i) << float(q.x()), float(q.y()), float(height(*rng));
    }
    return points;
}

Box3D CarBox(double x, double y, double yaw) {
    Box3D box;
    box.center = {x, y, 0.5 * kCarHeight};
    box.l = kCarLength;
    box.w = kCarWidth;
    box.h = kCarHeight;
    box.yaw = yaw;
    return box;
}

// The 2D box of `box` as angles from a camera at 1.7 m above the ground at the origin looking
// along the ray (image x right = -y, image y down = -z): left, top, right, bottom.
std::array<double, 4> BoxAnglesOf(const Box3D& box) {
    double left = 1e9, right = -1e9, top = 1e9, bottom = -1e9;
    for (const Eigen::Vector3d& c : BoxCorners(box)) {
        left = std::min(left, -c.y() / c.x());
        right = std::max(right, -c.y() / c.x());
        top = std::min(top, (1.7 - c.z()) / c.x());
        bottom = std::max(bottom, (1.7 - c.z()) / c.x());
    }
    return {std::atan(left), std::atan(top), std::atan(right), std::atan(bottom)};
}

struct Object {
    ClusterOutline outline;
    Box3D truth;
    Box3D learned;  ///< the truth's place and size, a random heading
};

// A car 8 to 30 m down the ray at any heading, 20 to 120 points, its learned heading random, and
// its 2D box when `box_angles`.
Object RandomObject(std::mt19937_64* rng, bool box_angles = true) {
    std::uniform_real_distribution<double> angle(-kPi, kPi), range(8.0, 30.0), offset(-0.6, 0.6);
    std::uniform_int_distribution<int> count(20, 120);
    Object object;
    const double heading = angle(*rng), x = range(*rng), y = offset(*rng);
    const int n = count(*rng);
    OutlineOf(SeenCar(x, y, heading, n, rng), 0.0, &object.outline);
    object.truth = CarBox(x, y, heading);
    object.learned = CarBox(x, y, angle(*rng));
    if (box_angles) object.outline.box_angles = BoxAnglesOf(object.truth);
    return object;
}

// Rows as Detector::FitAxis makes them: the three hypotheses of each object, each with its axis
// error mod pi.
void CuesAndErrors(const std::vector<Object>& objects, const AxisChoiceConfig& config,
                   Eigen::MatrixXd* cues, Eigen::VectorXd* errors) {
    cues->resize(Eigen::Index(objects.size()) * kNumAxisHypotheses, kNumAxisCues);
    errors->resize(cues->rows());
    Eigen::Matrix<double, kNumAxisHypotheses, kNumAxisCues> block;
    for (size_t i = 0; i < objects.size(); ++i) {
        const Object& o = objects[i];
        const BevRectangle rect = FitLShapeXY(o.outline.points.topRows<2>(), config.lshape);
        AxisCues(o.outline, rect, o.learned, &block);
        const auto axes = AxisHypotheses(o.learned.yaw, rect);
        const auto at = Eigen::Index(i) * kNumAxisHypotheses;
        cues->middleRows(at, kNumAxisHypotheses) = block;
        for (int h = 0; h < kNumAxisHypotheses; ++h)
            (*errors)[at + h] = HeadingDifferenceModPi(axes[size_t(h)], o.truth.yaw);
    }
}

// A chooser fitted once on 500 objects (seed 21), with the default learner.
const AxisChooser& TrainedChooser() {
    static const AxisChooser chooser = [] {
        std::mt19937_64 rng(21);
        std::vector<Object> objects;
        for (int i = 0; i < 500; ++i) objects.push_back(RandomObject(&rng));
        Eigen::MatrixXd cues;
        Eigen::VectorXd errors;
        CuesAndErrors(objects, AxisChoiceConfig{}, &cues, &errors);
        AxisChooser fitted;
        fitted.Fit(cues, errors, AxisChoiceConfig::DefaultLearner());
        return fitted;
    }();
    return chooser;
}

TEST(AxisChoice, HeadingOnAxisTakesTheDirectionNearerTheYaw) {
    EXPECT_DOUBLE_EQ(HeadingOnAxis(0.3, 0.2), 0.3);
    EXPECT_DOUBLE_EQ(HeadingOnAxis(0.3, 3.0), 0.3 - kPi);
    EXPECT_DOUBLE_EQ(HeadingOnAxis(0.3 + kPi, 0.2), 0.3);  // the axis given the other way
    EXPECT_DOUBLE_EQ(HeadingOnAxis(2.5, -0.5), 2.5 - kPi);
    EXPECT_DOUBLE_EQ(HeadingOnAxis(0.0, 3.0), kPi);  // wrapped to (-pi, pi]: pi, not -pi
    EXPECT_DOUBLE_EQ(HeadingOnAxis(0.0, -3.0), kPi);
    EXPECT_DOUBLE_EQ(HeadingOnAxis(0.5 * kPi, -1.4), -0.5 * kPi);
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> any(-10.0, 10.0);
    for (int i = 0; i < 2000; ++i) {
        const double axis = any(rng), yaw = any(rng);
        const double h = HeadingOnAxis(axis, yaw);
        EXPECT_GT(h, -kPi);
        EXPECT_LE(h, kPi);
        EXPECT_LT(HeadingDifferenceModPi(h, axis), 1e-9) << axis << " " << yaw;
        // The nearer of the two directions on the axis: within a quarter turn of the yaw.
        EXPECT_LE(HeadingDifference(h, yaw), 0.5 * kPi + 1e-9) << axis << " " << yaw;
        EXPECT_LE(HeadingDifference(h, yaw), HeadingDifference(WrapAngle(h + kPi), yaw) + 1e-12);
    }
}

TEST(AxisChoice, HypothesesAreTheLearnedAxisAndTheTwoEdges) {
    BevRectangle rect;
    rect.valid = true;
    rect.heading = 2.0;
    const auto h = AxisHypotheses(-2.0, rect);
    EXPECT_NEAR(h[0], kPi - 2.0, 1e-12);
    EXPECT_NEAR(h[1], 2.0, 1e-12);
    EXPECT_NEAR(h[2], 2.0 - 0.5 * kPi, 1e-12);
    std::mt19937_64 rng(2);
    std::uniform_real_distribution<double> any(-7.0, 7.0), edge(0.0, kPi);
    for (int i = 0; i < 1000; ++i) {
        const double yaw = any(rng);
        rect.heading = edge(rng);
        const auto axes = AxisHypotheses(yaw, rect);
        for (const double a : axes) {
            EXPECT_GE(a, 0.0);
            EXPECT_LT(a, kPi);
        }
        EXPECT_LT(HeadingDifferenceModPi(axes[0], yaw), 1e-9);
        EXPECT_LT(HeadingDifferenceModPi(axes[1], rect.heading), 1e-9);
        EXPECT_NEAR(HeadingDifferenceModPi(axes[1], axes[2]), 0.5 * kPi, 1e-9);
    }
}

TEST(AxisChoice, CuesDescribeEachHypothesisInItsOwnFrame) {
    std::mt19937_64 rng(3);
    const double heading = 0.7, x = 15.0, y = 0.3;
    ClusterOutline outline;
    OutlineOf(SeenCar(x, y, heading, 80, &rng), 0.0, &outline);
    const AxisChoiceConfig config;
    const BevRectangle rect = FitLShapeXY(outline.points.topRows<2>(), config.lshape);
    ASSERT_TRUE(rect.valid);
    ASSERT_LT(HeadingDifferenceModPi(rect.heading, heading), 0.05);  // both faces seen: the length
    const Box3D learned = CarBox(x, y, -0.4);
    Eigen::Matrix<double, kNumAxisHypotheses, kNumAxisCues> cues;
    AxisCues(outline, rect, learned, &cues);
    const auto axes = AxisHypotheses(learned.yaw, rect);
    const double range = std::hypot(x, y);
    for (int h = 0; h < kNumAxisHypotheses; ++h) {
        const double phi = axes[size_t(h)];
        EXPECT_EQ(cues(h, 4), double(h));  // which hypothesis
        // The same for every hypothesis: the count, the fit's quality, the range, truncation.
        EXPECT_DOUBLE_EQ(cues(h, 0), std::log1p(80.0));
        EXPECT_EQ(cues(h, 1), rect.contrast);
        EXPECT_EQ(cues(h, 2), rect.edge_distance);
        EXPECT_EQ(cues(h, 3), rect.edge_share);
        EXPECT_NEAR(cues(h, 17), range, 1e-12);
        EXPECT_EQ(cues(h, 18), 0.0);
        // Its direction to the ray, and how wide a box of the learned size on it is across the ray.
        EXPECT_NEAR(cues(h, 10), std::sin(2.0 * phi), 1e-12);
        EXPECT_NEAR(cues(h, 11), std::cos(2.0 * phi), 1e-12);
        const double lateral =
            kCarLength * std::abs(std::sin(phi)) + kCarWidth * std::abs(std::cos(phi));
        EXPECT_NEAR(cues(h, 12), lateral, 1e-12);
        EXPECT_NEAR(cues(h, 16), lateral / kCarHeight, 1e-12);
        // No 2D box: its cues are 0, and the has-box cue says so.
        for (const int k : {13, 14, 15, 19}) EXPECT_EQ(cues(h, k), 0.0) << h << " " << k;
        EXPECT_TRUE(cues.row(h).allFinite()) << h;
    }
    // The long edge's extents are the rectangle's; the short edge's the same, swapped.
    EXPECT_NEAR(cues(1, 5), rect.length, 1e-5);
    EXPECT_NEAR(cues(1, 6), rect.width, 1e-5);
    EXPECT_NEAR(cues(2, 5), cues(1, 6), 1e-5);
    EXPECT_NEAR(cues(2, 6), cues(1, 5), 1e-5);
    EXPECT_NEAR(cues(1, 5), kCarLength, 0.15);
    EXPECT_NEAR(cues(1, 6), kCarWidth, 0.15);
    // The visible faces along and across each edge, and the share of points on the one along it.
    EXPECT_EQ(cues(1, 7), rect.face_extent[0]);
    EXPECT_EQ(cues(1, 8), rect.face_extent[1]);
    EXPECT_EQ(cues(2, 7), rect.face_extent[1]);
    EXPECT_EQ(cues(2, 8), rect.face_extent[0]);
    EXPECT_DOUBLE_EQ(cues(1, 9), double(rect.face_points[0]) / rect.points);
    EXPECT_DOUBLE_EQ(cues(2, 9), double(rect.face_points[1]) / rect.points);
    EXPECT_DOUBLE_EQ(cues(1, 9) + cues(2, 9), 1.0);
    EXPECT_GT(cues(1, 7), 3.0);  // the long face shows
    // The learned axis (-0.4, about 1.1 rad off the length) reads a wider extent across it.
    EXPECT_GT(cues(0, 6), cues(1, 6) + 1.0);

    // A learned heading on the rectangle's long edge (the other way round): the same cues as the
    // long edge's but the hypothesis' index.
    Eigen::Matrix<double, kNumAxisHypotheses, kNumAxisCues> same;
    AxisCues(outline, rect, CarBox(x, y, rect.heading - kPi), &same);
    for (int k = 0; k < kNumAxisCues; ++k) {
        if (k == 4) continue;  // the hypothesis' index
        EXPECT_NEAR(same(0, k), same(1, k), 1e-6) << k;
    }
}

TEST(AxisChoice, TheTwoDBoxCuesAreFiniteWhenTheBoxIsKnown) {
    std::mt19937_64 rng(4);
    ClusterOutline outline;
    OutlineOf(SeenCar(20.0, -0.2, 1.2, 60, &rng), 0.1, &outline);
    outline.box_angles = {-0.05, -0.02, 0.05, 0.03};
    outline.truncated = true;
    const BevRectangle rect = FitLShapeXY(outline.points.topRows<2>(), LShapeConfig{});
    Box3D learned = CarBox(20.0, -0.2, 0.0);
    learned.h = 0.05;  // below 0.1: the height ratio divides by 0.1
    Eigen::Matrix<double, kNumAxisHypotheses, kNumAxisCues> cues;
    AxisCues(outline, rect, learned, &cues);
    const double range = std::hypot(20.0, 0.2);
    const double image_width = std::tan(0.05) - std::tan(-0.05);
    const double image_height = std::tan(0.03) - std::tan(-0.02);
    for (int h = 0; h < kNumAxisHypotheses; ++h) {
        EXPECT_NEAR(cues(h, 13), range * image_width, 1e-12);
        EXPECT_NEAR(cues(h, 14), cues(h, 12) - range * image_width, 1e-12);
        EXPECT_NEAR(cues(h, 15), image_width / image_height, 1e-12);
        EXPECT_NEAR(cues(h, 16), cues(h, 12) / 0.1, 1e-12);
        EXPECT_EQ(cues(h, 18), 1.0);  // truncated
        EXPECT_EQ(cues(h, 19), 1.0);  // with a 2D box
        EXPECT_TRUE(cues.row(h).allFinite()) << h;
    }
    // The learned axis along the ray (yaw 0): the box is its width wide across it.
    EXPECT_NEAR(cues(0, 12), kCarWidth, 1e-12);
    EXPECT_NEAR(cues(0, 10), 0.0, 1e-12);
    EXPECT_NEAR(cues(0, 11), 1.0, 1e-12);
    // A 2D box of no height is no box: its cues are 0.
    outline.box_angles = {-0.05, 0.01, 0.05, 0.01};
    AxisCues(outline, rect, learned, &cues);
    EXPECT_EQ(cues(0, 15), 0.0);
    EXPECT_EQ(cues(0, 13), 0.0);
    EXPECT_EQ(cues(0, 19), 0.0);
    EXPECT_TRUE(cues.allFinite());
    // An invalid rectangle is refused.
    EXPECT_THROW(AxisCues(outline, BevRectangle{}, learned, &cues), std::invalid_argument);
}

TEST(AxisChoice, AnUnfittedChooserKeepsTheLearnedHeading) {
    std::mt19937_64 rng(5);
    const Object object = RandomObject(&rng);
    const AxisChooser chooser;
    EXPECT_FALSE(chooser.fitted());
    const AxisChoice choice = chooser.Choose(object.learned, object.outline, AxisChoiceConfig{});
    EXPECT_EQ(choice.heading, object.learned.yaw);
    EXPECT_EQ(choice.source, HeadingSource::kLearned);
}

// Trained on cars whose learned axis is random (so only the shape tells the axis), the check
// takes the rectangle's edge that is the true axis for most held-out cars, and turns the heading
// onto it in the direction nearer the learned one.
TEST(AxisChoice, ALearnedCheckFindsTheTrueEdgeOfHeldOutCars) {
    const AxisChooser& chooser = TrainedChooser();
    ASSERT_TRUE(chooser.fitted());
    EXPECT_EQ(chooser.learner()->NumFeatures(), kNumAxisCues);
    const AxisChoiceConfig config;
    std::mt19937_64 rng(22);
    int objects = 0, true_edge = 0, axis_right = 0, learned_right = 0, kept = 0;
    for (int i = 0; i < 300; ++i) {
        const Object o = RandomObject(&rng);
        const BevRectangle rect = FitLShapeXY(o.outline.points.topRows<2>(), config.lshape);
        ASSERT_TRUE(rect.valid);
        const auto axes = AxisHypotheses(o.learned.yaw, rect);
        // The edge that is the car's axis (nearer it mod pi).
        const HeadingSource truth_edge = HeadingDifferenceModPi(axes[1], o.truth.yaw) <=
                                                 HeadingDifferenceModPi(axes[2], o.truth.yaw)
                                             ? HeadingSource::kShapeLong
                                             : HeadingSource::kShapeShort;
        const AxisChoice choice = chooser.Choose(o.learned, o.outline, config);
        ++objects;
        true_edge += choice.source == truth_edge;
        axis_right += HeadingDifferenceModPi(choice.heading, o.truth.yaw) < 0.1;
        learned_right += HeadingDifferenceModPi(o.learned.yaw, o.truth.yaw) < 0.1;
        EXPECT_GT(choice.heading, -kPi);
        EXPECT_LE(choice.heading, kPi);
        if (choice.source == HeadingSource::kLearned) {
            ++kept;
            EXPECT_EQ(choice.heading, o.learned.yaw);
            continue;
        }
        ASSERT_TRUE(choice.source == HeadingSource::kShapeLong ||
                    choice.source == HeadingSource::kShapeShort);
        const double axis = axes[choice.source == HeadingSource::kShapeLong ? 1 : 2];
        EXPECT_EQ(choice.heading, HeadingOnAxis(axis, o.learned.yaw));
        EXPECT_LT(HeadingDifferenceModPi(choice.heading, axis), 1e-9);
        EXPECT_LE(HeadingDifference(choice.heading, o.learned.yaw), 0.5 * kPi + 1e-9);
    }
    std::printf(
        "[ measured ] the true edge for %d of %d cars, the axis within 0.1 rad for %d "
        "(the learned one for %d), the learned axis kept for %d\n",
        true_edge, objects, axis_right, learned_right, kept);
    EXPECT_GE(true_edge, objects * 8 / 10) << true_edge << " of " << objects;
    EXPECT_GE(axis_right, objects * 8 / 10) << axis_right << " of " << objects;
}

TEST(AxisChoice, MinPointsKeepsTheLearnedHeading) {
    const AxisChooser& chooser = TrainedChooser();
    std::mt19937_64 rng(23);
    AxisChoiceConfig config;
    // A car the check turns (its learned axis is far off).
    Object o;
    AxisChoice turned;
    for (int i = 0; i < 100; ++i) {
        o = RandomObject(&rng);
        turned = chooser.Choose(o.learned, o.outline, config);
        if (turned.source != HeadingSource::kLearned) break;
    }
    ASSERT_NE(turned.source, HeadingSource::kLearned);
    const int n = o.outline.cluster_points;
    config.min_points = n;  // enough
    EXPECT_EQ(chooser.Choose(o.learned, o.outline, config).source, turned.source);
    EXPECT_EQ(chooser.Choose(o.learned, o.outline, config).heading, turned.heading);
    for (const int min_points : {n + 1, 1000, 0}) {  // too few points; the check off
        config.min_points = min_points;
        const AxisChoice choice = chooser.Choose(o.learned, o.outline, config);
        EXPECT_EQ(choice.source, HeadingSource::kLearned) << min_points;
        EXPECT_EQ(choice.heading, o.learned.yaw) << min_points;
    }
    // Counted points but under two in the outline: no rectangle, the learned heading.
    config.min_points = 5;
    ClusterOutline counted_but_one = o.outline;
    counted_but_one.points.conservativeResize(3, 1);
    const AxisChoice one = chooser.Choose(o.learned, counted_but_one, config);
    EXPECT_EQ(one.source, HeadingSource::kLearned);
    EXPECT_EQ(one.heading, o.learned.yaw);
}

// Older observation stores have no 2D box: the outline's angles are NaN and so are three cues
// (AxisCues: "NaN cues without one"). The check must still train on them.
TEST(AxisChoice, FitsOnCuesOfOutlinesWithoutATwoDBox) {
    std::mt19937_64 rng(24);
    std::vector<Object> objects;
    for (int i = 0; i < 150; ++i) objects.push_back(RandomObject(&rng, false));
    Eigen::MatrixXd cues;
    Eigen::VectorXd errors;
    CuesAndErrors(objects, AxisChoiceConfig{}, &cues, &errors);
    ASSERT_TRUE((cues.col(19).array() == 0.0).all());  // no 2D box anywhere
    ASSERT_TRUE(cues.allFinite());
    AxisChooser chooser;
    EXPECT_NO_THROW(chooser.Fit(cues, errors, AxisChoiceConfig::DefaultLearner()));
    EXPECT_TRUE(chooser.fitted());
}

TEST(AxisChoice, BadInputIsRefused) {
    AxisChooser chooser;
    const LearnerConfig learner = AxisChoiceConfig::DefaultLearner();
    EXPECT_THROW(chooser.Fit(Eigen::MatrixXd(0, kNumAxisCues), Eigen::VectorXd(0), learner),
                 std::invalid_argument);
    EXPECT_THROW(
        chooser.Fit(Eigen::MatrixXd::Zero(6, kNumAxisCues - 1), Eigen::VectorXd::Zero(6), learner),
        std::invalid_argument);
    EXPECT_THROW(
        chooser.Fit(Eigen::MatrixXd::Zero(6, kNumAxisCues), Eigen::VectorXd::Zero(5), learner),
        std::invalid_argument);
    EXPECT_FALSE(chooser.fitted());

    EXPECT_THROW(AxisChooser(nullptr), std::invalid_argument);
    LearnerConfig mean;
    mean.kind = "mean";
    std::unique_ptr<Learner> other = MakeLearner(mean);
    other->Fit(Eigen::MatrixXd::Random(20, 5), Eigen::VectorXd::Random(20));
    try {
        AxisChooser chooser_of_five(std::shared_ptr<const Learner>(std::move(other)));
        ADD_FAILURE() << "a learner of 5 cues was taken";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("takes " + std::to_string(kNumAxisCues) +
                                             " cues, this one 5"),
                  std::string::npos)
            << e.what();
    }

    // A learner of the right width is taken; one that rates every hypothesis alike (the mean)
    // keeps the learned heading (ties go to it).
    std::unique_ptr<Learner> flat = MakeLearner(mean);
    flat->Fit(Eigen::MatrixXd::Random(30, kNumAxisCues), Eigen::VectorXd::Random(30));
    const AxisChooser rebuilt(std::shared_ptr<const Learner>(std::move(flat)));
    EXPECT_TRUE(rebuilt.fitted());
    std::mt19937_64 rng(25);
    const Object o = RandomObject(&rng);
    const AxisChoice choice = rebuilt.Choose(o.learned, o.outline, AxisChoiceConfig{});
    EXPECT_EQ(choice.source, HeadingSource::kLearned);
    EXPECT_EQ(choice.heading, o.learned.yaw);
}

TEST(AxisChoice, ConfigChecks) {
    EXPECT_NO_THROW(CheckAxisChoiceConfig(AxisChoiceConfig{}));
    AxisChoiceConfig off;
    off.min_points = 0;  // the check off is a valid setting
    EXPECT_NO_THROW(CheckAxisChoiceConfig(off));
    constexpr double inf = std::numeric_limits<double>::infinity();
    const std::vector<std::pair<std::string, void (*)(AxisChoiceConfig*)>> bad = {
        {"folds 1", [](AxisChoiceConfig* c) { c->folds = 1; }},
        {"folds 0", [](AxisChoiceConfig* c) { c->folds = 0; }},
        {"min_points -1", [](AxisChoiceConfig* c) { c->min_points = -1; }},
        {"min_objects 0", [](AxisChoiceConfig* c) { c->min_objects = 0; }},
        {"angle_steps 0", [](AxisChoiceConfig* c) { c->lshape.angle_steps = 0; }},
        {"max_points 1", [](AxisChoiceConfig* c) { c->lshape.max_points = 1; }},
        {"min_distance 0", [](AxisChoiceConfig* c) { c->lshape.min_distance = 0.0; }},
        {"min_distance inf", [](AxisChoiceConfig* c) { c->lshape.min_distance = inf; }},
        {"edge_band 0", [](AxisChoiceConfig* c) { c->lshape.edge_band = 0.0; }},
        {"edge_band -0.1", [](AxisChoiceConfig* c) { c->lshape.edge_band = -0.1; }},
        {"edge_band NaN", [](AxisChoiceConfig* c) { c->lshape.edge_band = kNaN; }},
        {"edge_band inf", [](AxisChoiceConfig* c) { c->lshape.edge_band = inf; }},
    };
    for (const auto& [name, spoil] : bad) {
        AxisChoiceConfig config;
        spoil(&config);
        EXPECT_THROW(CheckAxisChoiceConfig(config), std::invalid_argument) << name;
    }
}

TEST(AxisChoice, HeadingSourceNames) {
    EXPECT_STREQ(HeadingSourceName(HeadingSource::kPrior), "prior");
    EXPECT_STREQ(HeadingSourceName(HeadingSource::kLearned), "learned");
    EXPECT_STREQ(HeadingSourceName(HeadingSource::kShapeLong), "shape-long");
    EXPECT_STREQ(HeadingSourceName(HeadingSource::kShapeShort), "shape-short");
    EXPECT_STREQ(HeadingSourceName(HeadingSource::kMotion), "motion");
}

}  // namespace
}  // namespace frustum3d
