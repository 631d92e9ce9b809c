// The L-shape rectangle fit in bird's-eye view, the amodal centre built on it, and the "shape"
// feature block: known answers on the visible faces of rectangles at every heading.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "frustum3d/core/feature_block.hpp"
#include "frustum3d/core/lshape.hpp"

namespace frustum3d {
namespace {

constexpr double kPi = std::numbers::pi;

// The faces of a length x width rectangle centred at `centre` with heading `heading` that a
// sensor at the origin sees (their outward normal points at it), sampled every `step` metres,
// with Gaussian noise `sigma` across the face.
Points VisibleFaces(const Eigen::Vector2d& centre, double heading, double length, double width,
                    double step, double sigma, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> noise(0.0, sigma);
    const Eigen::Vector2d along(std::cos(heading), std::sin(heading)),
        across(-along.y(), along.x());
    std::vector<Eigen::Vector2d> list;
    for (const double side : {-1.0, 1.0}) {
        // Long faces (normal +-across) and short faces (normal +-along).
        const Eigen::Vector2d long_centre = centre + side * 0.5 * width * across;
        if ((side * across).dot(-long_centre) > 0.0) {
            for (double s = -0.5 * length; s <= 0.5 * length; s += step)
                list.push_back(long_centre + s * along + noise(rng) * across);
        }
        const Eigen::Vector2d short_centre = centre + side * 0.5 * length * along;
        if ((side * along).dot(-short_centre) > 0.0) {
            for (double s = -0.5 * width; s <= 0.5 * width; s += step)
                list.push_back(short_centre + s * across + noise(rng) * along);
        }
    }
    Points points(3, Eigen::Index(list.size()));
    for (size_t i = 0; i < list.size(); ++i)
        points.col(Eigen::Index(i)) << float(list[i].x()), float(list[i].y()), 0.5f;
    return points;
}

// Angle difference mod pi, in [0, pi/2].
double AxisDifference(double a, double b) {
    double d = std::fmod(std::abs(a - b), kPi);
    return std::min(d, kPi - d);
}

TEST(LShape, RecoversTheHeadingAndExtentOfTwoVisibleFaces) {
    int two_face_cases = 0;
    for (int k = 0; k < 24; ++k) {
        const double heading = -kPi + (k + 0.3) * kPi / 12.0;
        const Eigen::Vector2d centre(15.0 * std::cos(0.4 * k), 15.0 * std::sin(0.4 * k));
        const Points points = VisibleFaces(centre, heading, 4.5, 1.8, 0.05, 0.0, 1);
        const BevRectangle rect = FitLShape(points);
        ASSERT_TRUE(rect.valid);
        EXPECT_GE(rect.heading, 0.0);
        EXPECT_LT(rect.heading, kPi);
        // Two faces seen: the full rectangle, to the 1 degree search step.
        const bool two_faces = rect.width > 1.0;
        two_face_cases += two_faces;
        if (two_faces) {
            EXPECT_LT(AxisDifference(rect.heading, heading), 0.02) << "k " << k;
            EXPECT_NEAR(rect.length, 4.5, 0.1) << "k " << k;
            EXPECT_NEAR(rect.width, 1.8, 0.1) << "k " << k;
            EXPECT_LT((rect.center - centre).norm(), 0.1) << "k " << k;
        } else {
            // One face: a thin rectangle along it, the heading up to pi/2.
            EXPECT_LT(std::min(AxisDifference(rect.heading, heading),
                               AxisDifference(rect.heading, heading + kPi / 2)),
                      0.02)
                << "k " << k;
        }
    }
    EXPECT_GE(two_face_cases, 12);
}

TEST(LShape, NoisyFacesStayWithinAFewDegrees) {
    const double heading = 0.6;
    const Eigen::Vector2d centre(12.0, 5.0);
    const Points points = VisibleFaces(centre, heading, 4.6, 1.9, 0.05, 0.03, 2);
    const BevRectangle rect = FitLShape(points);
    EXPECT_LT(AxisDifference(rect.heading, heading), 3.0 * kPi / 180.0);
    EXPECT_NEAR(rect.length, 4.6, 0.25);
}

TEST(LShape, DegenerateInput) {
    EXPECT_FALSE(FitLShape(Points(3, 0)).valid);
    Points one(3, 1);
    one << 1.f, 2.f, 3.f;
    EXPECT_FALSE(FitLShape(one).valid);
    Points same(3, 5);
    same.colwise() = Eigen::Vector3f(1.f, 2.f, 0.f);
    const BevRectangle rect = FitLShape(same);
    EXPECT_TRUE(rect.valid);
    EXPECT_NEAR(rect.length, 0.0, 1e-9);
    EXPECT_NEAR((rect.center - Eigen::Vector2d(1.0, 2.0)).norm(), 0.0, 1e-6);
}

TEST(LShape, AmodalCentreGrowsAwayFromTheSensor) {
    // A car 20 m ahead, broadside (heading +y): only its near long face (x = 19.1) is seen.
    BevRectangle seen;
    seen.valid = true;
    seen.center = {19.1, 0.0};
    seen.heading = kPi / 2;
    seen.length = 4.5;
    seen.width = 0.0;
    const Eigen::Vector2d c = AmodalCentre(seen, Eigen::Vector2d::Zero(), 4.5, 1.8);
    EXPECT_NEAR(c.x(), 20.0, 1e-9);  // pushed back by half the prior width
    EXPECT_NEAR(c.y(), 0.0, 1e-9);
    // A sensor on the other side pushes the other way; a rectangle already of full size stays.
    EXPECT_NEAR(AmodalCentre(seen, Eigen::Vector2d(40.0, 0.0), 4.5, 1.8).x(), 18.2, 1e-9);
    seen.width = 2.0;
    EXPECT_NEAR(AmodalCentre(seen, Eigen::Vector2d::Zero(), 4.5, 1.8).x(), 19.1, 1e-9);
    EXPECT_EQ(AmodalCentre(BevRectangle{}, Eigen::Vector2d::Zero(), 4.5, 1.8),
              Eigen::Vector2d::Zero());
}

TEST(ShapeBlock, RawValuesDescribeTheRectangle) {
    const auto block = MakeFeatureBlock("shape", FeatureConfig{});
    ASSERT_EQ(block->RawSize(), 8);
    const double heading = 0.3;
    const Eigen::Vector2d centre(20.0, 3.0);
    const Points points = VisibleFaces(centre, heading, 4.5, 1.8, 0.05, 0.0, 3);
    Eigen::VectorXd raw(8);
    FeatureContext context;  // the sensor at the origin
    block->Compute(points, context, nullptr, raw);
    const BevRectangle rect = FitLShape(points);
    EXPECT_NEAR(raw[0], std::sin(2.0 * rect.heading), 1e-12);
    EXPECT_NEAR(raw[1], std::cos(2.0 * rect.heading), 1e-12);
    EXPECT_NEAR(raw[2], rect.length, 1e-12);
    EXPECT_NEAR(raw[3], rect.width, 1e-12);
    const Eigen::Vector2d centroid = points.topRows<2>().cast<double>().rowwise().mean();
    EXPECT_NEAR(raw[4], (rect.center - centroid).x(), 1e-9);
    // The nearest corner is the visible one, nearer the sensor than the centroid.
    const Eigen::Vector2d corner = centroid + Eigen::Vector2d(raw[6], raw[7]);
    EXPECT_LT(corner.norm(), centroid.norm());
    EXPECT_LT(corner.norm(), centre.norm() - 1.0);
    // One point: all zeros, no NaN.
    block->Compute(points.leftCols(1), context, nullptr, raw);
    EXPECT_TRUE(raw.isZero());
}

}  // namespace
}  // namespace frustum3d
