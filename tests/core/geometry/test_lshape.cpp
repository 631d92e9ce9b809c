// The L-shape rectangle fit in bird's-eye view and the "shape" feature block: known answers on the
// visible faces of rectangles at every heading, each of Zhang et al.'s three criteria against a
// brute-force search, and the fit's quality fields.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "frustum3d/core/features/feature_block.hpp"
#include "frustum3d/core/geometry/lshape.hpp"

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

// ---- Zhang et al.'s three criteria on cars as the LiDAR sees them ----

using Criterion = LShapeConfig::Criterion;
constexpr Criterion kCriteria[] = {Criterion::kArea, Criterion::kCloseness, Criterion::kVariance};

std::string NameOf(Criterion criterion) {
    switch (criterion) {
        case Criterion::kArea:
            return "area";
        case Criterion::kCloseness:
            return "closeness";
        case Criterion::kVariance:
            return "variance";
    }
    return "?";
}

// A rectangle's axis error against the truth's: either edge may be the truth's axis.
double RectangleAxisError(double heading, double truth) {
    return std::min(AxisDifference(heading, truth), AxisDifference(heading, truth + kPi / 2));
}

constexpr double kCarLength = 4.5, kCarWidth = 1.8;

// What hides a part of the car's longest visible face (the long face of an "L", the only face of
// an "I"): nothing, a stretch in its middle (from 30 % of its length on), or its end away from the
// corner.
enum class Occlusion { kNone, kMiddle, kFarEnd };

struct SeenCar {
    Points points;
    int faces = 0;  ///< visible faces: 1 ("I") or 2 ("L")
    /// The visible extent of the faces along the car's heading (0) and across it (1) [m].
    double visible[2] = {0.0, 0.0};
    double spacing = 0.0;  ///< arc length between neighbouring points [m]
};

// A 4.5 x 1.8 m car centred at `centre` with heading `heading` as a LiDAR at the origin sees it:
// only the faces whose outward normal points at the sensor, `n` points spread evenly by arc length
// over their visible parts (half a spacing in from the ends), each moved across its face by noise
// uniform in [-noise, noise]. `hidden` is the share of the longest face the occlusion removes.
SeenCar SeeCar(const Eigen::Vector2d& centre, double heading, int n, double noise,
               Occlusion occlusion = Occlusion::kNone, double hidden = 0.4,
               std::uint64_t seed = 1) {
    const Eigen::Vector2d along(std::cos(heading), std::sin(heading)),
        across(-along.y(), along.x());
    struct Face {
        Eigen::Vector2d a, b;
        int axis;  // 0: runs along the heading
    };
    std::vector<Face> faces;
    for (const double side : {-1.0, 1.0}) {
        const Eigen::Vector2d long_mid = centre + side * 0.5 * kCarWidth * across;
        if ((side * across).dot(-long_mid) > 0.0) {
            faces.push_back(
                {long_mid - 0.5 * kCarLength * along, long_mid + 0.5 * kCarLength * along, 0});
        }
        const Eigen::Vector2d short_mid = centre + side * 0.5 * kCarLength * along;
        if ((side * along).dot(-short_mid) > 0.0) {
            faces.push_back(
                {short_mid - 0.5 * kCarWidth * across, short_mid + 0.5 * kCarWidth * across, 1});
        }
    }
    // The longest face first, with its corner end (the one it shares with the other face) at a.
    std::sort(faces.begin(), faces.end(),
              [](const Face& f, const Face& g) { return f.axis < g.axis; });
    if (faces.size() == 2 &&
        std::min((faces[0].b - faces[1].a).norm(), (faces[0].b - faces[1].b).norm()) < 1e-9) {
        std::swap(faces[0].a, faces[0].b);
    }
    SeenCar car;
    car.faces = int(faces.size());
    const Face& main = faces.front();
    const Eigen::Vector2d d = main.b - main.a;
    std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> parts;
    switch (occlusion) {
        case Occlusion::kNone:
            parts.push_back({main.a, main.b});
            break;
        case Occlusion::kMiddle:
            parts.push_back({main.a, main.a + 0.3 * d});
            parts.push_back({main.a + (0.3 + hidden) * d, main.b});
            break;
        case Occlusion::kFarEnd:
            parts.push_back({main.a, main.b - hidden * d});
            break;
    }
    car.visible[main.axis] = occlusion == Occlusion::kFarEnd ? (1.0 - hidden) * d.norm() : d.norm();
    for (size_t f = 1; f < faces.size(); ++f) {
        parts.push_back({faces[f].a, faces[f].b});
        car.visible[faces[f].axis] = (faces[f].b - faces[f].a).norm();
    }
    double total = 0.0;
    for (const auto& [a, b] : parts) total += (b - a).norm();
    car.spacing = total / n;
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> jitter(-noise, noise);
    car.points.resize(3, n);
    for (int i = 0; i < n; ++i) {
        double t = (i + 0.5) * car.spacing;
        size_t k = 0;
        while (k + 1 < parts.size() && t > (parts[k].second - parts[k].first).norm()) {
            t -= (parts[k].second - parts[k].first).norm();
            ++k;
        }
        const Eigen::Vector2d dir = (parts[k].second - parts[k].first).normalized();
        const double offset = noise > 0.0 ? jitter(rng) : 0.0;
        const Eigen::Vector2d q =
            parts[k].first + t * dir + offset * Eigen::Vector2d(-dir.y(), dir.x());
        car.points.col(i) << float(q.x()), float(q.y()), 0.5f;
    }
    return car;
}

// Zhang et al.'s costs written out again (lower is better) for every orientation the fit tries:
// the area of the bounding rectangle; 1 / sum 1 / max(d, d0) of each point's distance d to its
// nearest edge; the variances of the distances of the two groups of points split by the edge pair
// they are nearer, summed.
std::vector<double> ReferenceCosts(const Points& points, Criterion criterion, double d0,
                                   int steps = 90) {
    const Eigen::Index n = points.cols();
    std::vector<Eigen::Vector2d> xy;
    for (Eigen::Index i = 0; i < n; ++i)
        xy.push_back(points.col(i).head<2>().cast<double>() -
                     points.col(0).head<2>().cast<double>());
    std::vector<double> costs;
    for (int k = 0; k < steps; ++k) {
        const double angle = 0.5 * kPi * k / steps;
        const Eigen::Vector2d e1(std::cos(angle), std::sin(angle)), e2(-e1.y(), e1.x());
        std::vector<double> u, v;
        for (const Eigen::Vector2d& q : xy) {
            u.push_back(q.dot(e1));
            v.push_back(q.dot(e2));
        }
        const auto [u_min, u_max] = std::minmax_element(u.begin(), u.end());
        const auto [v_min, v_max] = std::minmax_element(v.begin(), v.end());
        double cost = 0.0;
        if (criterion == Criterion::kArea) {
            cost = (*u_max - *u_min) * (*v_max - *v_min);
        } else {
            double closeness = 0.0, sum[2] = {0, 0}, squares[2] = {0, 0};
            int count[2] = {0, 0};
            for (size_t i = 0; i < u.size(); ++i) {
                const double du = std::min(*u_max - u[i], u[i] - *u_min);
                const double dv = std::min(*v_max - v[i], v[i] - *v_min);
                closeness += 1.0 / std::max(std::min(du, dv), d0);
                const int g = du <= dv ? 0 : 1;
                const double dist = g == 0 ? du : dv;
                sum[g] += dist;
                squares[g] += dist * dist;
                ++count[g];
            }
            if (criterion == Criterion::kCloseness) {
                cost = 1.0 / closeness;
            } else {
                for (int g = 0; g < 2; ++g) {
                    if (count[g] > 0) {
                        const double mean = sum[g] / count[g];
                        cost += squares[g] / count[g] - mean * mean;
                    }
                }
                cost = std::max(0.0, cost);
            }
        }
        costs.push_back(cost);
    }
    return costs;
}

// The orientation the fit chose, as an index of the 90 tried (its heading mod pi/2).
int ChosenStep(const BevRectangle& rect, int steps = 90) {
    const double step = 0.5 * kPi / steps;
    return int(std::lround(std::fmod(rect.heading, 0.5 * kPi) / step)) % steps;
}

bool AllFinite(const BevRectangle& r) {
    for (const double v :
         {r.center.x(), r.center.y(), r.heading, r.length, r.width, r.edge_distance, r.edge_share,
          r.face_extent[0], r.face_extent[1], r.contrast}) {
        if (!std::isfinite(v)) return false;
    }
    return true;
}

// The axis tolerance for n points spread over the faces, with noise of +-2 cm across them. The
// search tries whole degrees, so the best orientation is up to half a step (0.0087 rad) from the
// truth's; the noise lets an edge tilt by up to atan(2 x 2 cm / lever) over the lever it rests on.
// The shortest face span here is the 1.8 m rear cut by 40 % (1.08 m). With 30 points an edge
// rests on the whole span; with 10 (about 0.6 m apart) the criterion can rest it on a pair of
// them, half the span; with 5 (about 1.3 m apart, one or two per face) on a quarter of it.
double AxisTolerance(int n) {
    const double half_step = 0.25 * kPi / 90.0, lever = n >= 30 ? 1.08 : n >= 10 ? 0.54 : 0.27;
    return half_step + std::atan(0.04 / lever);
}

struct Scene {
    Eigen::Vector2d centre;
    double heading;
};

// 24 headings over a full turn, each at 12 bearings over a full turn and ranges of 8 to 30 m.
std::vector<Scene> HeadingsAndBearings() {
    std::vector<Scene> scenes;
    for (int k = 0; k < 24; ++k) {
        for (int b = 0; b < 12; ++b) {
            const double bearing = -kPi + (b + 0.5) * kPi / 6.0, range = 8.0 + 2.0 * b;
            scenes.push_back({range * Eigen::Vector2d(std::cos(bearing), std::sin(bearing)),
                              -kPi + (k + 0.37) * kPi / 12.0});
        }
    }
    return scenes;
}

// Cars seen end-on or broadside from 24 bearings (one face: an "I"): the heading within 0.03 rad
// of the ray or of its normal, at 8 to 19.5 m.
std::vector<Scene> OneFaceScenes() {
    std::vector<Scene> scenes;
    for (int b = 0; b < 24; ++b) {
        for (int k = 0; k < 12; ++k) {
            const double bearing = -kPi + (b + 0.5) * kPi / 12.0, range = 8.0 + 0.5 * b;
            scenes.push_back({range * Eigen::Vector2d(std::cos(bearing), std::sin(bearing)),
                              bearing + (k % 4) * kPi / 2 + 0.03 * (k / 4 - 1)});
        }
    }
    return scenes;
}

// Every criterion is the exact minimum of its cost over the tried orientations (a brute-force
// search), its contrast is 1 - best / worst, and for the closeness and variance criteria the
// axis is the car's within AxisTolerance for 5, 10 and 30 points, with and without occlusion, for
// "L" and "I" views. The area criterion recovers the axis of an "I" only: the smallest rectangle
// around an "L" is tilted (LShape.AreaCriterionTiltsTheRectangleOfAnL).
TEST(LShape, EachCriterionOnCarsAtEveryHeadingAndBearing) {
    const std::vector<Scene> mixed = HeadingsAndBearings(), one_face = OneFaceScenes();
    for (const Criterion criterion : kCriteria) {
        LShapeConfig config;
        config.criterion = criterion;
        for (const int n : {5, 10, 30}) {
            const double tolerance = AxisTolerance(n);
            for (const Occlusion occlusion :
                 {Occlusion::kNone, Occlusion::kMiddle, Occlusion::kFarEnd}) {
                int l_cases = 0, l_within = 0, i_cases = 0, area_not_larger = 0;
                double l_worst = 0.0;
                for (const bool i_view : {false, true}) {
                    const std::vector<Scene>& scenes = i_view ? one_face : mixed;
                    for (size_t s = 0; s < scenes.size(); ++s) {
                        const Scene& scene = scenes[s];
                        const SeenCar car = SeeCar(scene.centre, scene.heading, n, 0.02, occlusion,
                                                   0.4, 1000 * n + s);
                        const std::string where = NameOf(criterion) + " n " + std::to_string(n) +
                                                  " occlusion " + std::to_string(int(occlusion)) +
                                                  " scene " + std::to_string(s) +
                                                  (i_view ? " (I)" : "");
                        if (i_view) {
                            ASSERT_EQ(car.faces, 1) << where;
                        }
                        const BevRectangle rect = FitLShape(car.points, config);
                        ASSERT_TRUE(rect.valid) << where;
                        ASSERT_TRUE(AllFinite(rect)) << where;
                        EXPECT_EQ(rect.points, n) << where;
                        EXPECT_GE(rect.heading, 0.0) << where;
                        EXPECT_LT(rect.heading, kPi) << where;
                        EXPECT_GE(rect.length, rect.width) << where;
                        EXPECT_EQ(rect.face_points[0] + rect.face_points[1], n) << where;
                        EXPECT_GE(rect.edge_share, 0.0) << where;
                        EXPECT_LE(rect.edge_share, 1.0) << where;
                        // The brute-force search over the same orientations.
                        const std::vector<double> costs =
                            ReferenceCosts(car.points, criterion, config.min_distance);
                        const auto [best, worst] = std::minmax_element(costs.begin(), costs.end());
                        EXPECT_LE(costs[size_t(ChosenStep(rect))], *best + 1e-9 * *worst) << where;
                        EXPECT_NEAR(rect.contrast, 1.0 - *best / *worst, 1e-8) << where;
                        EXPECT_GE(rect.contrast, 0.0) << where;
                        EXPECT_LE(rect.contrast, 1.0) << where;

                        const double error = RectangleAxisError(rect.heading, scene.heading);
                        if (car.faces == 1) {
                            ++i_cases;
                            EXPECT_LT(error, tolerance) << where;
                        } else {
                            ++l_cases;
                            l_within += error < tolerance;
                            l_worst = std::max(l_worst, error);
                            const int truth_step =
                                int(std::lround(std::fmod(scene.heading + 2.0 * kPi, 0.5 * kPi) /
                                                (0.5 * kPi / 90.0))) %
                                90;
                            const std::vector<double> areas =
                                ReferenceCosts(car.points, Criterion::kArea, config.min_distance);
                            area_not_larger +=
                                rect.length * rect.width <= areas[size_t(truth_step)] + 1e-6;
                        }
                    }
                }
                EXPECT_GE(i_cases, 288);
                EXPECT_GE(l_cases, 200);
                const std::string what =
                    NameOf(criterion) + " n " + std::to_string(n) + " occlusion " +
                    std::to_string(int(occlusion)) + ": " + std::to_string(l_within) + " of " +
                    std::to_string(l_cases) + " L views within " + std::to_string(tolerance) +
                    ", worst " + std::to_string(l_worst);
                if (l_within < l_cases) std::printf("[ measured ] %s\n", what.c_str());
                if (criterion == Criterion::kVariance ||
                    (criterion == Criterion::kCloseness &&
                     (n > 5 || occlusion == Occlusion::kNone))) {
                    EXPECT_EQ(l_within, l_cases) << what;
                } else if (criterion == Criterion::kCloseness) {
                    // Five points and a gap: at least four points are extremes of any rectangle
                    // (distance 0), so the score hangs on the fifth, and a rectangle that happens
                    // to put it within d0 of an edge beats the true one (whose points lie up to
                    // 2 cm off it). Measured: 241 and 250 of 264 within the tolerance.
                    EXPECT_GE(l_within, 0.9 * l_cases) << what;
                } else {
                    // The area criterion: the smallest rectangle around an L is tilted toward its
                    // diagonal (about atan(1.8 / 4.5) = 0.38 rad, more when its far end is cut;
                    // measured: 132 of 264 within the tolerance for 5 points, none for more):
                    // only its optimality is asserted (each rectangle no larger than the one on
                    // the car's axis, below).
                    EXPECT_EQ(area_not_larger, l_cases) << what;
                }
            }
        }
    }
}

// The smallest rectangle around the two faces of an L whose corner and ends are not sampled
// exactly is the one on its diagonal: the area criterion's known weakness.
TEST(LShape, AreaCriterionTiltsTheRectangleOfAnL) {
    const double heading = 0.6;
    const SeenCar car = SeeCar({14.0, -6.0}, heading, 60, 0.0);
    ASSERT_EQ(car.faces, 2);
    LShapeConfig config;
    config.criterion = Criterion::kArea;
    const BevRectangle rect = FitLShape(car.points, config);
    const std::vector<double> costs = ReferenceCosts(car.points, Criterion::kArea, 0.01);
    const int truth_step = int(std::lround(std::fmod(heading, 0.5 * kPi) / (0.5 * kPi / 90)));
    EXPECT_LT(rect.length * rect.width, costs[size_t(truth_step)] - 0.1);
    EXPECT_GT(RectangleAxisError(rect.heading, heading), 0.2);
    // The two other criteria find the axis.
    for (const Criterion criterion : {Criterion::kCloseness, Criterion::kVariance}) {
        config.criterion = criterion;
        EXPECT_LT(RectangleAxisError(FitLShape(car.points, config).heading, heading), 0.01)
            << NameOf(criterion);
    }
}

// Headings on the search's grid (whole degrees) and no noise: every point lies on an edge.
TEST(LShape, NoiseFreePointsLieOnTheEdges) {
    for (const Criterion criterion : kCriteria) {
        LShapeConfig config;
        config.criterion = criterion;
        int cases = 0;
        for (int k = 0; k < 24; ++k) {
            for (int b = 0; b < 12; ++b) {
                const double heading = (-173 + 15 * k) * kPi / 180.0;
                const double bearing = (-165 + 30 * b) * kPi / 180.0, range = 9.0 + 1.5 * b;
                const Eigen::Vector2d centre =
                    range * Eigen::Vector2d(std::cos(bearing), std::sin(bearing));
                const SeenCar car = SeeCar(centre, heading, 60, 0.0);
                // The area criterion tilts the rectangle of an L (the test above).
                if (criterion == Criterion::kArea && car.faces == 2) continue;
                ++cases;
                const BevRectangle rect = FitLShape(car.points, config);
                const std::string where =
                    NameOf(criterion) + " k " + std::to_string(k) + " b " + std::to_string(b);
                EXPECT_LT(RectangleAxisError(rect.heading, heading), 1e-4) << where;
                EXPECT_EQ(rect.edge_share, 1.0) << where;
                EXPECT_LT(rect.edge_distance, 1e-4) << where;
            }
        }
        EXPECT_GE(cases, 20) << NameOf(criterion);
    }
}

// Both faces seen: face_extent / face_points are the visible faces' lengths and point counts, in
// the rectangle's order (along its heading first), also when the rectangle's long edge is the
// car's width (its long side mostly hidden).
TEST(LShape, FacesAreTheVisibleLengthsInRectangleOrder) {
    const int n = 200;
    int cases = 0;
    for (const double hidden : {0.0, 0.3, 0.8}) {
        for (const int bearing_deg : {-150, -60, 15, 100}) {
            for (const int offset_deg : {40, 130, -50, -140}) {
                const double bearing = bearing_deg * kPi / 180.0;
                const double heading = (bearing_deg + offset_deg) * kPi / 180.0;
                const SeenCar car =
                    SeeCar(12.0 * Eigen::Vector2d(std::cos(bearing), std::sin(bearing)), heading, n,
                           0.0, Occlusion::kFarEnd, hidden);
                const std::string where = "hidden " + std::to_string(hidden) + " bearing " +
                                          std::to_string(bearing_deg) + " offset " +
                                          std::to_string(offset_deg);
                ASSERT_EQ(car.faces, 2) << where;
                ++cases;
                for (const Criterion criterion : {Criterion::kCloseness, Criterion::kVariance}) {
                    LShapeConfig config;
                    config.criterion = criterion;
                    const BevRectangle rect = FitLShape(car.points, config);
                    // The rectangle's first edge is the car's length unless its visible part is
                    // the shorter one (0.9 m of 4.5 against the 1.8 m rear).
                    const bool swapped = car.visible[0] < car.visible[1];
                    EXPECT_EQ(swapped, hidden == 0.8);
                    EXPECT_LT(AxisDifference(rect.heading, heading + (swapped ? kPi / 2 : 0.0)),
                              1e-4)
                        << where;
                    const double total = car.visible[0] + car.visible[1];
                    for (int f = 0; f < 2; ++f) {
                        const double visible = car.visible[swapped ? 1 - f : f];
                        // The first and last points of a face lie half a spacing or more in.
                        EXPECT_NEAR(rect.face_extent[f], visible - car.spacing, car.spacing)
                            << where << " face " << f;
                        EXPECT_NEAR(rect.face_points[f], n * visible / total, 2.0)
                            << where << " face " << f;
                    }
                    EXPECT_NEAR(rect.length, std::max(car.visible[0], car.visible[1]), car.spacing)
                        << where;
                    EXPECT_NEAR(rect.width, std::min(car.visible[0], car.visible[1]), car.spacing)
                        << where;
                }
            }
        }
    }
    EXPECT_EQ(cases, 48);
}

// A round blob has no orientation that stands out; a clean L has one.
TEST(LShape, ContrastIsHigherForACleanLThanForABlob) {
    const SeenCar car = SeeCar({15.0, 4.0}, 0.5, 60, 0.01);
    ASSERT_EQ(car.faces, 2);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Points blob(3, 60);
    for (Eigen::Index i = 0; i < blob.cols(); ++i) {
        const double r = 1.2 * std::sqrt(u(rng)), a = 2.0 * kPi * u(rng);
        blob.col(i) << float(15.0 + r * std::cos(a)), float(4.0 + r * std::sin(a)), 0.5f;
    }
    for (const Criterion criterion : kCriteria) {
        LShapeConfig config;
        config.criterion = criterion;
        const BevRectangle l_shape = FitLShape(car.points, config), round = FitLShape(blob, config);
        for (const BevRectangle& rect : {l_shape, round}) {
            EXPECT_GE(rect.contrast, 0.0) << NameOf(criterion);
            EXPECT_LE(rect.contrast, 1.0) << NameOf(criterion);
        }
        EXPECT_GT(l_shape.contrast, round.contrast + 0.2) << NameOf(criterion);
        std::printf("[ measured ] contrast %s: L %.3f, blob %.3f\n", NameOf(criterion).c_str(),
                    l_shape.contrast, round.contrast);
    }
}

// `points` counts the searched points: every stride-th of a larger cluster, the stride the least
// that keeps them within max_points (clamped to [2, kMaxLShapePoints]).
TEST(LShape, PointsCountsTheSearchedSubsample) {
    const SeenCar car = SeeCar({12.0, 5.0}, 0.4, 600, 0.02);
    struct Case {
        int total, max_points, searched;
    };
    for (const Case& c : {Case{100, 256, 100}, Case{256, 256, 256}, Case{257, 256, 129},
                          Case{300, 256, 150}, Case{600, 256, 200}, Case{600, 1000, 200},
                          Case{25, 10, 9}, Case{30, 10, 10}, Case{7, 0, 2}, Case{7, -5, 2}}) {
        LShapeConfig config;
        config.max_points = c.max_points;
        const BevRectangle rect = FitLShape(car.points.leftCols(c.total), config);
        EXPECT_TRUE(rect.valid);
        EXPECT_EQ(rect.points, c.searched) << c.total << " points, max " << c.max_points;
        EXPECT_EQ(rect.face_points[0] + rect.face_points[1], c.searched);
    }
}

// A cluster beyond the cap is searched on its even subsample: the orientation and the quality are
// those of the subsample alone, the extent still covers every point.
TEST(LShape, MoreThan256PointsAreSubsampled) {
    const SeenCar car = SeeCar({-10.0, 14.0}, 2.2, 300, 0.02);
    Points every_other(3, 150);
    for (Eigen::Index i = 0; i < 150; ++i) every_other.col(i) = car.points.col(2 * i);
    for (const Criterion criterion : kCriteria) {
        LShapeConfig config;
        config.criterion = criterion;
        const BevRectangle all = FitLShape(car.points, config);
        const BevRectangle sub = FitLShape(every_other, config);
        EXPECT_EQ(all.points, 150);
        EXPECT_EQ(all.heading, sub.heading) << NameOf(criterion);
        EXPECT_EQ(all.contrast, sub.contrast) << NameOf(criterion);
        EXPECT_EQ(all.edge_share, sub.edge_share) << NameOf(criterion);
        EXPECT_EQ(all.edge_distance, sub.edge_distance) << NameOf(criterion);
        EXPECT_EQ(all.face_points[0], sub.face_points[0]) << NameOf(criterion);
        EXPECT_EQ(all.face_extent[0], sub.face_extent[0]) << NameOf(criterion);
        EXPECT_EQ(all.face_extent[1], sub.face_extent[1]) << NameOf(criterion);
        EXPECT_GE(all.length, sub.length - 1e-9) << NameOf(criterion);
        EXPECT_GE(all.width, sub.width - 1e-9) << NameOf(criterion);
        // The extent over every point: each of them lies inside the rectangle.
        const Eigen::Vector2d e1(std::cos(all.heading), std::sin(all.heading)), e2(-e1.y(), e1.x());
        for (Eigen::Index i = 0; i < car.points.cols(); ++i) {
            const Eigen::Vector2d q = car.points.col(i).head<2>().cast<double>() - all.center;
            EXPECT_LE(std::abs(q.dot(e1)), 0.5 * all.length + 1e-5) << i;
            EXPECT_LE(std::abs(q.dot(e2)), 0.5 * all.width + 1e-5) << i;
        }
    }
}

TEST(LShape, DegenerateInputForEveryCriterion) {
    Points one(3, 1);
    one << 1.f, 2.f, 3.f;
    Points same(3, 5);
    same.colwise() = Eigen::Vector3f(-4.f, 7.f, 0.f);
    // Collinear: 20 points 0.2 m apart along 40 degrees (on the search's grid) and along 0.5 rad
    // (off it: within half a step).
    Points on_grid(3, 20), off_grid(3, 20);
    for (Eigen::Index i = 0; i < 20; ++i) {
        const double t = 0.2 * double(i);
        const double a = 40.0 * kPi / 180.0;
        on_grid.col(i) << float(10.0 + t * std::cos(a)), float(-3.0 + t * std::sin(a)), 0.f;
        off_grid.col(i) << float(10.0 + t * std::cos(0.5)), float(-3.0 + t * std::sin(0.5)), 0.f;
    }
    for (const Criterion criterion : kCriteria) {
        LShapeConfig config;
        config.criterion = criterion;
        const std::string name = NameOf(criterion);
        EXPECT_FALSE(FitLShape(Points(3, 0), config).valid) << name;
        EXPECT_FALSE(FitLShape(one, config).valid) << name;
        EXPECT_EQ(FitLShape(one, config).points, 0) << name;

        const BevRectangle point = FitLShape(same, config);
        EXPECT_TRUE(point.valid) << name;
        EXPECT_TRUE(AllFinite(point)) << name;
        EXPECT_EQ(point.length, 0.0) << name;
        EXPECT_EQ(point.width, 0.0) << name;
        EXPECT_NEAR((point.center - Eigen::Vector2d(-4.0, 7.0)).norm(), 0.0, 1e-6) << name;
        EXPECT_EQ(point.edge_share, 1.0) << name;
        EXPECT_EQ(point.edge_distance, 0.0) << name;
        EXPECT_EQ(point.contrast, 0.0) << name;  // every orientation costs the same
        EXPECT_EQ(point.points, 5) << name;

        for (const auto& [line, angle, tolerance] :
             {std::tuple{&on_grid, 40.0 * kPi / 180.0, 1e-4},
              std::tuple{&off_grid, 0.5, 0.25 * kPi / 90.0 + 1e-4}}) {
            const BevRectangle rect = FitLShape(*line, config);
            EXPECT_TRUE(rect.valid) << name;
            EXPECT_TRUE(AllFinite(rect)) << name;
            EXPECT_LT(AxisDifference(rect.heading, angle), tolerance) << name;
            EXPECT_NEAR(rect.length, 3.8, 1e-3) << name;
            EXPECT_LT(rect.width, 3.8 * std::sin(tolerance) + 1e-5) << name;
            EXPECT_EQ(rect.edge_share, 1.0) << name;
            EXPECT_NEAR(rect.center.x(), 10.0 + 1.9 * std::cos(angle), 2e-2) << name;
            EXPECT_NEAR(rect.center.y(), -3.0 + 1.9 * std::sin(angle), 2e-2) << name;
        }

        // Two points are corners of the rectangle at every orientation: the area criterion
        // takes the segment; for the two others every orientation ties (all distances 0), the
        // first tried (0) wins and the rectangle is the pair's axis-aligned box, contrast 0.
        const BevRectangle pair = FitLShape(on_grid.leftCols(2), config);
        EXPECT_TRUE(pair.valid) << name;
        EXPECT_NEAR(std::hypot(pair.length, pair.width), 0.2, 1e-5) << name;
        if (criterion == Criterion::kArea) {
            EXPECT_NEAR(pair.length, 0.2, 1e-5) << name;
            EXPECT_NEAR(pair.width, 0.0, 1e-5) << name;
        } else {
            EXPECT_EQ(pair.heading, 0.0) << name;  // cos 40 deg > sin 40 deg: x is the long side
            EXPECT_EQ(pair.contrast, 0.0) << name;
            EXPECT_NEAR(pair.length, 0.2 * std::cos(40.0 * kPi / 180.0), 1e-5) << name;
        }
    }
}

// The same input twice, and through either entry point, gives bit for bit the same rectangle.
TEST(LShape, DeterministicAndTheSameThroughEitherEntryPoint) {
    const SeenCar car = SeeCar({8.0, -9.0}, -1.1, 80, 0.03, Occlusion::kMiddle);
    for (const Criterion criterion : kCriteria) {
        LShapeConfig config;
        config.criterion = criterion;
        const BevRectangle a = FitLShape(car.points, config), b = FitLShape(car.points, config);
        const Eigen::Matrix2Xf xy = car.points.topRows<2>();
        const BevRectangle c = FitLShapeXY(xy, config);
        for (const BevRectangle& r : {b, c}) {
            EXPECT_TRUE(AllFinite(r)) << NameOf(criterion);
            EXPECT_EQ(r.valid, a.valid);
            EXPECT_EQ(r.center, a.center);
            EXPECT_EQ(r.heading, a.heading);
            EXPECT_EQ(r.length, a.length);
            EXPECT_EQ(r.width, a.width);
            EXPECT_EQ(r.edge_distance, a.edge_distance);
            EXPECT_EQ(r.edge_share, a.edge_share);
            EXPECT_EQ(r.face_extent[0], a.face_extent[0]);
            EXPECT_EQ(r.face_extent[1], a.face_extent[1]);
            EXPECT_EQ(r.face_points[0], a.face_points[0]);
            EXPECT_EQ(r.face_points[1], a.face_points[1]);
            EXPECT_EQ(r.contrast, a.contrast);
            EXPECT_EQ(r.points, a.points);
        }
    }
}

}  // namespace
}  // namespace frustum3d
