// The nuScenes detection evaluation: cases computed by hand, the scenarios of the devkit's own unit
// tests (nuscenes-devkit python-sdk/nuscenes/eval/detection/tests/test_algo.py, TestAPSimple,
// TestTPSimple, test_calc_ap, test_calc_tp) with their stated expected values, the filters, the
// summary outputs, and ground truth submitted as predictions on real data (PandaSet 002 in the
// nuScenes schema).
//
// Labels beside unit (tests/CMakeLists.txt; gtest patterns, ':' between):
// ctest-label real-data: NuScenesDetectionPandaset.*

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "frustum3d/core/detector/detection_classes.hpp"
#include "frustum3d/core/geometry/transform.hpp"
#include "frustum3d/datasets/nuscenes.hpp"
#include "frustum3d/datasets/nuscenes_ground_truth.hpp"
#include "frustum3d/eval/nuscenes_detection.hpp"
#include "frustum3d/io/nuscenes_submission.hpp"
#include "testing_support.hpp"

namespace fs = std::filesystem;
using frustum3d::NuScenesBox;
using frustum3d::NuScenesDetectionConfig;
using frustum3d::NuScenesDetectionResult;
using frustum3d::NuScenesEvalSample;
using frustum3d::NuScenesMetricData;
using frustum3d::NuScenesSampleBoxes;
using frustum3d::NuScenesSubmission;

namespace {

/// A box at (x, y, 1) of size 1 x 1 x 1 and yaw 0, like the devkit tests' defaults (which use
/// attribute vehicle.parked, velocity 0).
NuScenesBox Box(const std::string& sample, double x, double y, double score = -1.0,
                const std::string& name = "car") {
    NuScenesBox box;
    box.sample_token = sample;
    box.translation = {x, y, 1.0};
    box.size = {1.0, 1.0, 1.0};
    box.detection_name = name;
    box.detection_score = score;
    box.attribute_name = frustum3d::DefaultAttribute(name);
    return box;
}

NuScenesBox WithYaw(NuScenesBox box, double yaw) {
    box.rotation = frustum3d::QuaternionToWxyz(frustum3d::QuaternionFromYaw(yaw));
    return box;
}

NuScenesBox WithSize(NuScenesBox box, double w, double l, double h) {
    box.size = {w, l, h};
    return box;
}

using BoxesBySample = std::vector<std::pair<std::string, std::vector<NuScenesBox>>>;

std::vector<NuScenesSampleBoxes> ToSamples(const BoxesBySample& boxes) {
    std::vector<NuScenesSampleBoxes> out;
    for (const auto& [token, list] : boxes) out.push_back({token, list});
    return out;
}

/// Ground truth with the ego at the origin and no bicycle racks.
std::vector<NuScenesEvalSample> Truth(const BoxesBySample& gt) {
    std::vector<NuScenesEvalSample> samples;
    for (const auto& [token, list] : gt) {
        NuScenesEvalSample sample;
        sample.sample_token = token;
        sample.gt = list;
        samples.push_back(std::move(sample));
    }
    return samples;
}

NuScenesSubmission Predictions(const BoxesBySample& pred) {
    NuScenesSubmission submission;
    submission.results = ToSamples(pred);
    return submission;
}

NuScenesDetectionResult Evaluate(const BoxesBySample& gt, const BoxesBySample& pred) {
    return frustum3d::EvaluateNuScenesDetection(Truth(gt), Predictions(pred));
}

const frustum3d::NuScenesClassMetrics& ClassOf(const NuScenesDetectionResult& result,
                                               const std::string& name) {
    for (const auto& c : result.classes) {
        if (c.name == name) return c;
    }
    throw std::logic_error("no class " + name);
}

/// AP of one class at one threshold through accumulate and calc_ap, as the devkit tests do.
double Ap(const BoxesBySample& gt, const BoxesBySample& pred, double dist_th = 2.0,
          const std::string& name = "car") {
    const NuScenesMetricData md =
        frustum3d::NuScenesAccumulate(ToSamples(gt), ToSamples(pred), name, dist_th);
    return frustum3d::NuScenesCalcAp(md, 0.1, 0.1);
}

double TransErr(const BoxesBySample& gt, const BoxesBySample& pred) {
    const NuScenesMetricData md =
        frustum3d::NuScenesAccumulate(ToSamples(gt), ToSamples(pred), "car", 2.0);
    return frustum3d::NuScenesCalcTp(md, 0.1, frustum3d::kTransErr);
}

constexpr double kExact = 1e-12;

/// A perfect AP: numpy's pairwise mean of 90 values of 0.9, divided by 0.9, is 1 only up to
/// rounding, in the devkit as here.
void ExpectPerfectAp(const std::vector<double>& aps, const std::string& name) {
    for (double ap : aps) EXPECT_NEAR(ap, 1.0, 1e-14) << name;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Cases computed by hand.

TEST(NuScenesDetection, PerfectSubmissionScoresOneOnPresentClasses) {
    BoxesBySample gt = {{"s1", {Box("s1", 5, 0), Box("s1", 10, 3), Box("s1", 3, 3, -1, "bus")}},
                        {"s2", {Box("s2", -8, 2), Box("s2", 2, 2, -1, "barrier")}}};
    gt[0].second[0].velocity = {2.0, 1.0};
    BoxesBySample pred = gt;
    for (auto& [token, boxes] : pred) {
        for (auto& box : boxes) box.detection_score = 1.0;
    }
    const NuScenesDetectionResult result = Evaluate(gt, pred);
    for (const char* name : {"car", "bus", "barrier"}) {
        const auto& c = ClassOf(result, name);
        ExpectPerfectAp(c.ap, name);
        EXPECT_EQ(c.tp_errors[frustum3d::kTransErr], 0.0) << name;
        EXPECT_EQ(c.tp_errors[frustum3d::kScaleErr], 0.0) << name;
        EXPECT_EQ(c.tp_errors[frustum3d::kOrientErr], 0.0) << name;
    }
    EXPECT_EQ(ClassOf(result, "car").tp_errors[frustum3d::kVelErr], 0.0);
    EXPECT_EQ(ClassOf(result, "car").tp_errors[frustum3d::kAttrErr], 0.0);
    EXPECT_TRUE(std::isnan(ClassOf(result, "barrier").tp_errors[frustum3d::kVelErr]));
    EXPECT_TRUE(std::isnan(ClassOf(result, "barrier").tp_errors[frustum3d::kAttrErr]));
    // Absent classes: AP 0 and every TP error 1 (the devkit's no_predictions), cones NaN.
    const auto& truck = ClassOf(result, "truck");
    for (double ap : truck.ap) EXPECT_EQ(ap, 0.0);
    for (double e : truck.tp_errors) EXPECT_EQ(e, 1.0);
    const auto& cone = ClassOf(result, "traffic_cone");
    EXPECT_EQ(cone.tp_errors[frustum3d::kTransErr], 1.0);
    EXPECT_TRUE(std::isnan(cone.tp_errors[frustum3d::kOrientErr]));
    EXPECT_NEAR(result.mean_ap, 0.3, kExact);
    // mATE averages 3 zeros and 7 ones: absent classes count as error 1.
    EXPECT_NEAR(result.tp_errors[frustum3d::kTransErr], 0.7, kExact);
    EXPECT_NEAR(result.tp_errors[frustum3d::kOrientErr], 6.0 / 9.0, kExact);  // cone NaN
    EXPECT_NEAR(result.tp_errors[frustum3d::kVelErr], 6.0 / 8.0, kExact);     // cone, barrier
    EXPECT_EQ(result.classes.size(), 10u);
    EXPECT_EQ(ClassOf(result, "car").num_gt, 3u);
}

TEST(NuScenesDetection, NdsOfAPerfectCarOnlySubmission) {
    const BoxesBySample gt = {{"s", {Box("s", 5, 5), Box("s", 15, -5)}}};
    const BoxesBySample pred = {{"s", {Box("s", 5, 5, 0.9), Box("s", 15, -5, 0.8)}}};
    const NuScenesDetectionResult result = Evaluate(gt, pred);
    EXPECT_NEAR(result.mean_ap, 0.1, kExact);
    // trans, scale: car 0 and nine classes 1; orient: eight 1 of nine (cones NaN); velocity and
    // attribute: seven 1 of eight (cones and barriers NaN).
    EXPECT_NEAR(result.tp_errors[0], 0.9, kExact);
    EXPECT_NEAR(result.tp_errors[1], 0.9, kExact);
    EXPECT_NEAR(result.tp_errors[2], 8.0 / 9.0, kExact);
    EXPECT_NEAR(result.tp_errors[3], 7.0 / 8.0, kExact);
    EXPECT_NEAR(result.tp_errors[4], 7.0 / 8.0, kExact);
    const double scores = 0.1 + 0.1 + 1.0 / 9.0 + 0.125 + 0.125;
    EXPECT_NEAR(result.nd_score, (5.0 * 0.1 + scores) / 10.0, kExact);
}

TEST(NuScenesDetection, ShiftedResizedAndRotatedCopies) {
    // One car per sample so that every match has the same error.
    BoxesBySample gt, shifted, resized, rotated;
    for (int i = 0; i < 4; ++i) {
        const std::string s = std::string("s") + std::to_string(i);
        const NuScenesBox g = WithSize(WithYaw(Box(s, 4.0 * i, 10), 0.1 * i), 2, 4, 1.5);
        gt.push_back({s, {g}});
        NuScenesBox p = g;
        p.detection_score = 0.5 + 0.1 * i;
        NuScenesBox q = p;
        q.translation.x() += 0.6;  // fails 0.5 m, passes 1, 2, 4 m
        shifted.push_back({s, {q}});
        q = p;
        q.size = {2.0, 8.0, 1.5};  // double length: aligned IoU 1/2
        resized.push_back({s, {q}});
        rotated.push_back({s, {WithYaw(p, 0.1 * i + 0.3)}});
    }
    const auto shift = ClassOf(Evaluate(gt, shifted), "car");
    EXPECT_EQ(shift.ap[0], 0.0);
    ExpectPerfectAp({shift.ap[1], shift.ap[2], shift.ap[3]}, "car");
    EXPECT_NEAR(shift.mean_ap, 0.75, kExact);
    EXPECT_NEAR(shift.tp_errors[frustum3d::kTransErr], 0.6, 1e-9);
    EXPECT_NEAR(shift.tp_errors[frustum3d::kScaleErr], 0.0, kExact);
    EXPECT_NEAR(shift.tp_errors[frustum3d::kOrientErr], 0.0, 1e-12);

    const auto resize = ClassOf(Evaluate(gt, resized), "car");
    EXPECT_NEAR(resize.tp_errors[frustum3d::kScaleErr], 0.5, kExact);
    EXPECT_NEAR(resize.tp_errors[frustum3d::kTransErr], 0.0, kExact);

    const auto rotate = ClassOf(Evaluate(gt, rotated), "car");
    EXPECT_NEAR(rotate.tp_errors[frustum3d::kOrientErr], 0.3, 1e-9);
    EXPECT_NEAR(rotate.mean_ap, 1.0, kExact);
}

TEST(NuScenesDetection, OrientationPeriodVelocityAndAttribute) {
    auto one = [](const NuScenesBox& g, const NuScenesBox& p) {
        return ClassOf(Evaluate({{"s", {g}}}, {{"s", {p}}}), g.detection_name).tp_errors;
    };
    NuScenesBox car = WithYaw(Box("s", 3, 3), 0.5);
    NuScenesBox pred = WithYaw(Box("s", 3, 3, 0.7), 0.5 + 4.0);  // 4 rad = 2 pi - 2.283 rad
    EXPECT_NEAR(one(car, pred)[frustum3d::kOrientErr], 2.0 * std::numbers::pi - 4.0, 1e-9);
    // Barriers: period pi, so a reversed barrier is exact.
    NuScenesBox barrier = WithYaw(Box("s", 3, 3, -1, "barrier"), 0.5);
    NuScenesBox reversed = WithYaw(Box("s", 3, 3, 0.7, "barrier"), 0.5 + std::numbers::pi + 0.2);
    EXPECT_NEAR(one(barrier, reversed)[frustum3d::kOrientErr], 0.2, 1e-9);

    car.velocity = {3.0, 4.0};
    pred = Box("s", 3, 3, 0.7);
    pred.velocity = {0.0, 0.0};
    pred.attribute_name = "vehicle.moving";
    auto errors = one(car, pred);
    EXPECT_NEAR(errors[frustum3d::kVelErr], 5.0, kExact);
    EXPECT_NEAR(errors[frustum3d::kAttrErr], 1.0, kExact);
    // GT without velocity or attribute: NaN for that match; all NaN -> error 1 (cummean).
    car.velocity = {std::nan(""), std::nan("")};
    car.attribute_name = "";
    errors = one(car, pred);
    EXPECT_EQ(errors[frustum3d::kVelErr], 1.0);
    EXPECT_EQ(errors[frustum3d::kAttrErr], 1.0);
}

TEST(NuScenesDetection, FalsePositivesAndMissesByHand) {
    // 4 cars, 3 found with scores 0.9, 0.8, 0.6 and a FP at 0.7: precision 1, 1, 2/3, 3/4 at
    // recall 0.25, 0.5, 0.5, 0.75 -> interpolated: 1 up to 0.5, then from 2/3 at 0.5 linearly to
    // 3/4 at 0.75, 0 above.
    const BoxesBySample gt = {
        {"s", {Box("s", 0, 0), Box("s", 10, 0), Box("s", 20, 0), Box("s", 30, 0)}}};
    const BoxesBySample pred = {
        {"s",
         {Box("s", 0, 0, 0.9), Box("s", 10, 0, 0.8), Box("s", 50, 0, 0.7), Box("s", 20, 0, 0.6)}}};
    double sum = 0.0;
    for (int i = 11; i <= 100; ++i) {
        const double r = 0.01 * i;
        double p = 0.0;
        if (r < 0.5) {
            p = 1.0;
        } else if (r <= 0.75) {  // np.interp takes the last of equal recalls: 2/3 at 0.5
            p = 2.0 / 3.0 + (r - 0.5) / 0.25 * (0.75 - 2.0 / 3.0);
        }
        sum += std::max(p - 0.1, 0.0);
    }
    EXPECT_NEAR(Ap(gt, pred), sum / 90.0 / 0.9, 1e-9);
    // The FP ranked last instead: precision 1 below recall 0.75, 3/4 at 0.75 (the last of the
    // two points at recall 0.75).
    const BoxesBySample pred_fp_last = {
        {"s",
         {Box("s", 0, 0, 0.9), Box("s", 10, 0, 0.8), Box("s", 50, 0, 0.5), Box("s", 20, 0, 0.6)}}};
    EXPECT_NEAR(Ap(gt, pred_fp_last), (64 * 0.9 + 0.65) / 90.0 / 0.9, 1e-9);
}

TEST(NuScenesDetection, TiesInScoreGoToTheLaterPrediction) {
    // sorted((score, index))[::-1]: among equal scores the later box is matched first.
    const BoxesBySample gt = {{"s", {Box("s", 0, 0)}}};
    const BoxesBySample pred = {{"s", {Box("s", 0.5, 0, 0.5), Box("s", 1.0, 0, 0.5)}}};
    EXPECT_NEAR(TransErr(gt, pred), 1.0, kExact);
    // Precision 1 below recall 1 and 1/2 at recall 1.
    EXPECT_NEAR(Ap(gt, pred), (89 * 0.9 + 0.4) / 90.0 / 0.9, kExact);
}

TEST(NuScenesDetection, RecallBelowTenPercentGivesErrorOne) {
    BoxesBySample gt = {{"s", {}}};
    for (int i = 0; i < 20; ++i) gt[0].second.push_back(Box("s", 3.0 * i, 0));
    const BoxesBySample pred = {{"s", {Box("s", 0.3, 0, 0.9)}}};  // recall 0.05
    const auto car = ClassOf(Evaluate(gt, pred), "car");
    for (double e : car.tp_errors) EXPECT_EQ(e, 1.0);
    for (double ap : car.ap) EXPECT_EQ(ap, 0.0);
    // Recall exactly 0.1 is not above min_recall either.
    gt[0].second.resize(10);
    // (The result is kept in a variable: a range-for over a member of a reference into a
    // temporary would outlive it.)
    const auto at_ten_percent = ClassOf(Evaluate(gt, pred), "car");
    for (double e : at_ten_percent.tp_errors) EXPECT_EQ(e, 1.0);
    // Two of ten (recall 0.2): the errors are measured (ATE 0.3 then 0.3).
    const BoxesBySample two = {{"s", {Box("s", 0.3, 0, 0.9), Box("s", 3.3, 0, 0.8)}}};
    EXPECT_NEAR(ClassOf(Evaluate(gt, two), "car").tp_errors[frustum3d::kTransErr], 0.3, 1e-9);
}

// ---------------------------------------------------------------------------------------------
// The devkit's unit tests (test_algo.py), with their stated expected values. The devkit checks
// AP and TP errors to within 0.01 ("we quantize the curve into 100 bins"); where the exact value
// of the 101-point rule differs from the stated one, both are checked.

TEST(NuScenesDevkitTests, TestAPSimpleNoData) {
    const NuScenesBox car1 = Box("sample1", 1, 1, 1.0);
    const BoxesBySample gts = {{"sample1", {car1}}}, preds = {{"sample1", {car1}}},
                        empty = {{"sample1", {}}};
    EXPECT_EQ(Ap(empty, preds), 0.0);  // no ground truth: all false positives
    EXPECT_EQ(Ap(gts, empty), 0.0);    // no predictions: all misses
    EXPECT_EQ(Ap(empty, empty), 0.0);
}

TEST(NuScenesDevkitTests, TestAPSimpleOneSample) {
    const NuScenesBox car1 = Box("sample1", 1, 1, 1.0), car2 = Box("sample1", 3, 3, 0.7);
    const NuScenesBox bicycle1 = Box("sample1", 5, 5, 1.0, "bicycle");
    EXPECT_NEAR(Ap({{"sample1", {car1}}}, {{"sample1", {car1}}}), 1.0, 0.01);
    EXPECT_NEAR(Ap({{"sample1", {car1, car2}}}, {{"sample1", {car1}}}), 0.4 / 0.9, 0.01);
    EXPECT_NEAR(Ap({{"sample1", {car1, car2}}}, {{"sample1", {car1}}}), 0.4 / 0.9, kExact);
    EXPECT_NEAR(Ap({{"sample1", {car1}}}, {{"sample1", {car1, car2}}}), 1.0, 0.01);
    // FP scored above the TP: stated ((0.8 * 0.4) / 2) / (0.9 * 0.9); exactly 0.2 here.
    const double fp_first = Ap({{"sample1", {car2}}}, {{"sample1", {car1, car2}}});
    EXPECT_NEAR(fp_first, ((0.8 * 0.4) / 2) / (0.9 * 0.9), 0.01);
    EXPECT_NEAR(fp_first, 0.2, kExact);
    EXPECT_NEAR(Ap({{"sample1", {car1}}}, {{"sample1", {car1, bicycle1}}}), 1.0, 0.01);
}

TEST(NuScenesDevkitTests, TestAPSimpleTwoSamples) {
    const NuScenesBox car1 = Box("sample1", 1, 1, 1.0), car2 = Box("sample2", 3, 3, 0.7);
    EXPECT_NEAR(
        Ap({{"sample1", {car1}}, {"sample2", {car2}}}, {{"sample1", {car1}}, {"sample2", {car2}}}),
        1.0, 0.01);
    EXPECT_NEAR(Ap({{"sample1", {car1}}, {"sample2", {}}}, {{"sample1", {car1}}, {"sample2", {}}}),
                1.0, 0.01);
    EXPECT_NEAR(
        Ap({{"sample1", {car1}}, {"sample2", {car2}}}, {{"sample1", {car1}}, {"sample2", {}}}),
        0.4 / 0.9, 0.01);
}

TEST(NuScenesDevkitTests, TestTPSimpleNoPositivesAndPerfect) {
    const NuScenesBox car1 = Box("sample1", 1, 1, 1.0), car2 = Box("sample1", 3, 3, 1.0);
    NuScenesBox bike1 = Box("sample1", 1, 1, 1.0, "bicycle");
    bike1.attribute_name = "cycle.with_rider";
    for (int m = 0; m < 5; ++m) {
        const auto metric = frustum3d::NuScenesTpMetric(m);
        auto tp = [&](const BoxesBySample& g, const BoxesBySample& p) {
            return frustum3d::NuScenesCalcTp(
                frustum3d::NuScenesAccumulate(ToSamples(g), ToSamples(p), "car", 2.0), 0.1, metric);
        };
        EXPECT_EQ(tp({{"sample1", {car1}}}, {{"sample1", {car2}}}), 1.0);   // 2.8 m apart
        EXPECT_EQ(tp({{"sample1", {car1}}}, {{"sample1", {bike1}}}), 1.0);  // another class
        EXPECT_NEAR(tp({{"sample1", {car1}}}, {{"sample1", {car1}}}), 0.0, 0.01);
        NuScenesBox low = car1;
        low.detection_score = 0.3;
        EXPECT_NEAR(tp({{"sample1", {car1}}}, {{"sample1", {low}}}), 0.0, 0.01);
    }
}

TEST(NuScenesDevkitTests, TestTPSimpleOneImage) {
    const std::string s = "sample1";
    const NuScenesBox gt1 = Box(s, 1, 1), gt2 = WithSize(Box(s, 10, 10), 2, 2, 2),
                      gt3 = WithSize(Box(s, 20, 20), 2, 4, 2);
    const NuScenesBox pred1 = Box(s, 1, 1, 1.0), pred2 = WithSize(Box(s, 11, 10, 0.9), 2, 2, 2),
                      pred3 = WithSize(Box(s, 100, 10, 0.8), 2, 2, 2),
                      pred4 = WithSize(Box(s, 20, 20, 0.7), 2, 4, 2),
                      pred5 = WithSize(Box(s, 21, 20, 0.7), 2, 4, 2);
    EXPECT_NEAR(TransErr({{s, {gt2}}}, {{s, {pred2}}}), 1.0, 0.01);
    // Stated ((0 + 0) / 2 + (0 + 0.5) / 2) / (2 * 0.9); the 101-point rule gives the mean of
    // max(0, r - 0.5) over r = 0.11 .. 1, i.e. 12.75 / 90.
    const double two = ((0 + 0) / 2.0 + (0 + 0.5) / 2.0) / (2 * 0.9);
    EXPECT_NEAR(TransErr({{s, {gt1, gt2}}}, {{s, {pred1, pred2}}}), two, 0.01);
    EXPECT_NEAR(TransErr({{s, {gt1, gt2}}}, {{s, {pred1, pred2}}}), 12.75 / 90.0, 1e-12);
    EXPECT_NEAR(TransErr({{s, {gt1, gt2}}}, {{s, {pred1, pred2, pred3}}}), two, 0.01);
    const double three = ((0 + 0) / 2.0 + (0 + 0.5) / 2.0 + (0.5 + 0.33) / 2.0) / (3 * 0.9);
    EXPECT_NEAR(TransErr({{s, {gt1, gt2, gt3}}}, {{s, {pred1, pred2, pred4}}}), three, 0.01);
    EXPECT_NEAR(TransErr({{s, {gt2, gt3}}}, {{s, {pred2, pred5}}}), 1.0, 0.01);
}

TEST(NuScenesDevkitTests, TestTPSimpleTwoImages) {
    const NuScenesBox gt1 = Box("sample1", 1, 1), gt2 = WithSize(Box("sample2", 10, 10), 2, 2, 2);
    const NuScenesBox pred1 = Box("sample1", 1, 1, 1.0),
                      pred2 = WithSize(Box("sample2", 11, 10, 0.9), 2, 2, 2),
                      pred3 = WithSize(Box("sample2", 100, 10, 0.8), 2, 2, 2);
    const double two = ((0 + 0) / 2.0 + (0 + 0.5) / 2.0) / (2 * 0.9);
    EXPECT_NEAR(TransErr({{"sample1", {gt1}}, {"sample2", {gt2}}},
                         {{"sample1", {pred1}}, {"sample2", {pred2}}}),
                two, 0.01);
    EXPECT_NEAR(TransErr({{"sample1", {gt1}}, {"sample2", {gt2}}, {"sample3", {}}},
                         {{"sample1", {pred1}}, {"sample2", {pred2, pred3}}, {"sample3", {}}}),
                two, 0.01);
    NuScenesBox gt3a = WithSize(Box("sample1", 20, 20), 2, 4, 2);
    NuScenesBox gt2a = gt2, gt3b = gt3a;
    gt2a.sample_token = "sample1";
    gt3b.sample_token = "sample2";
    NuScenesBox pred2a = pred2, pred4 = WithSize(Box("sample2", 21, 20, 0.7), 2, 4, 2);
    pred2a.sample_token = "sample1";
    EXPECT_NEAR(TransErr({{"sample1", {gt2a, gt3a}}, {"sample2", {gt3b}}},
                         {{"sample1", {pred2a}}, {"sample2", {pred4}}}),
                1.0, 0.01);
}

TEST(NuScenesDevkitTests, CalcApAndCalcTpArguments) {
    // test_calc_tp: min_recall 1 is never exceeded -> 1. test_calc_ap: bad ranges are refused.
    NuScenesMetricData md = NuScenesMetricData::NoPredictions();
    for (int i = 0; i < frustum3d::kNuScenesCurvePoints; ++i) {
        md.precision[size_t(i)] = 0.5;
        md.confidence[size_t(i)] = 1.0 - 0.01 * i;
        md.errors[0][size_t(i)] = 0.25;
    }
    EXPECT_EQ(frustum3d::NuScenesCalcTp(md, 1.0, frustum3d::kTransErr), 1.0);
    EXPECT_NEAR(frustum3d::NuScenesCalcTp(md, 0.1, frustum3d::kTransErr), 0.25, kExact);
    EXPECT_EQ(md.MaxRecallIndex(), 99);
    EXPECT_THROW(frustum3d::NuScenesCalcAp(md, -0.5, 0.4), std::invalid_argument);
    EXPECT_THROW(frustum3d::NuScenesCalcAp(md, 0.5, -0.8), std::invalid_argument);
    EXPECT_THROW(frustum3d::NuScenesCalcAp(md, 0.7, 1.0), std::invalid_argument);
    EXPECT_THROW(frustum3d::NuScenesCalcAp(md, 1.2, 0.0), std::invalid_argument);
    EXPECT_NEAR(frustum3d::NuScenesCalcAp(md, 0.1, 0.1), 0.4 / 0.9, kExact);
}

// ---------------------------------------------------------------------------------------------
// Filters and checks.

TEST(NuScenesDetection, RangePointAndBikeRackFilters) {
    NuScenesEvalSample sample;
    sample.sample_token = "s";
    sample.ego_translation = {100.0, 200.0, 0.0};
    NuScenesBox near = Box("s", 149.9, 200, -1), far = Box("s", 150.1, 200, -1);
    NuScenesBox ped = Box("s", 100, 245, -1, "pedestrian");  // 45 m > 40 m
    NuScenesBox empty = Box("s", 110, 200, -1);
    empty.num_pts = 0;
    NuScenesBox bike = Box("s", 120, 190, -1, "bicycle");
    NuScenesBox free_bike = Box("s", 90, 190, -1, "bicycle");
    sample.gt = {near, far, ped, empty, bike, free_bike};
    frustum3d::Box3D rack;
    rack.center = {120.0, 190.5, 1.0};
    rack.w = 2.0;
    rack.l = 3.0;
    rack.h = 2.0;
    rack.yaw = 0.3;
    sample.bike_racks = {rack};

    NuScenesSubmission submission;
    NuScenesBox p_bike = bike, p_far = far, p_empty = empty;
    p_bike.detection_score = p_far.detection_score = 0.5;
    p_empty.detection_score = 0.4;
    p_empty.num_pts = -1;  // predictions are not filtered by points
    submission.results = {{"s", {p_bike, p_far, p_empty}}};

    const auto result = frustum3d::EvaluateNuScenesDetection({sample}, submission);
    EXPECT_EQ(result.gt_filter.total, 6u);
    EXPECT_EQ(result.gt_filter.after_range, 4u);       // far car, far pedestrian
    EXPECT_EQ(result.gt_filter.after_points, 3u);      // the empty car
    EXPECT_EQ(result.gt_filter.after_bike_racks, 2u);  // the bike in the rack
    EXPECT_EQ(result.pred_filter.total, 3u);
    EXPECT_EQ(result.pred_filter.after_range, 2u);
    EXPECT_EQ(result.pred_filter.after_bike_racks, 1u);
    EXPECT_EQ(ClassOf(result, "car").num_gt, 1u);
    EXPECT_EQ(ClassOf(result, "car").num_pred, 1u);
    EXPECT_EQ(ClassOf(result, "bicycle").num_gt, 1u);
    EXPECT_EQ(ClassOf(result, "bicycle").num_pred, 0u);
    // The one car prediction sits on the empty car, which is gone: a false positive.
    EXPECT_EQ(ClassOf(result, "car").mean_ap, 0.0);
}

TEST(NuScenesDetection, SubmissionMustMatchTheSplit) {
    const BoxesBySample gt = {{"a", {Box("a", 1, 1)}}, {"b", {}}};
    EXPECT_THROW(Evaluate(gt, {{"a", {}}}), std::invalid_argument);
    EXPECT_THROW(Evaluate(gt, {{"a", {}}, {"b", {}}, {"c", {}}}), std::invalid_argument);
    BoxesBySample many = {{"a", {}}, {"b", {}}};
    for (int i = 0; i < 501; ++i) many[0].second.push_back(Box("a", i, 0, 0.1));
    try {
        Evaluate(gt, many);
        ADD_FAILURE() << "expected an error";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("501 boxes"), std::string::npos) << e.what();
    }
    many[0].second.resize(500);
    EXPECT_NO_THROW(Evaluate(gt, many));
    NuScenesDetectionConfig config;
    config.dist_th_tp = 3.0;
    EXPECT_THROW(config.Validate(), std::invalid_argument);
}

TEST(NuScenesDetection, SummaryJsonAndTable) {
    const BoxesBySample gt = {{"s", {Box("s", 5, 5), Box("s", 2, 2, -1, "traffic_cone")}}};
    const BoxesBySample pred = {{"s", {Box("s", 5, 5, 0.9), Box("s", 2, 2, 0.8, "traffic_cone")}}};
    const auto result = Evaluate(gt, pred);
    const auto json = nlohmann::json::parse(frustum3d::NuScenesSummaryJson(result));
    for (const char* key : {"label_aps", "mean_dist_aps", "mean_ap", "label_tp_errors", "tp_errors",
                            "tp_scores", "nd_score", "eval_time", "cfg", "meta"}) {
        EXPECT_TRUE(json.contains(key)) << key;
    }
    EXPECT_NEAR(json["label_aps"]["car"]["0.5"].get<double>(), 1.0, 1e-14);
    EXPECT_NEAR(json["label_aps"]["car"]["4.0"].get<double>(), 1.0, 1e-14);
    EXPECT_NEAR(json["mean_ap"].get<double>(), 0.2, kExact);
    EXPECT_TRUE(json["label_tp_errors"]["traffic_cone"]["orient_err"].is_null());
    EXPECT_EQ(json["label_tp_errors"]["car"]["trans_err"].get<double>(), 0.0);
    EXPECT_EQ(json["cfg"]["class_range"]["pedestrian"].get<double>(), 40.0);
    EXPECT_EQ(json["cfg"]["dist_fcn"], "center_distance");

    const std::string table = frustum3d::NuScenesSummaryTable(result);
    EXPECT_EQ(table.rfind("mAP: 0.2000\nmATE: ", 0), 0u) << table;
    EXPECT_NE(table.find("\nNDS: "), std::string::npos);
    EXPECT_NE(table.find("\nEval time: "), std::string::npos);
    EXPECT_NE(table.find("Object Class        \tAP    \tATE   \tASE   \tAOE   \tAVE   \tAAE   \n"),
              std::string::npos)
        << table;
    EXPECT_NE(table.find("car                 \t1.000 \t0.000 \t0.000 \t0.000 \t0.000 \t0.000 \n"),
              std::string::npos)
        << table;
    EXPECT_NE(table.find("traffic_cone        \t1.000 \t0.000 \t0.000 \tnan   \tnan   \tnan   \n"),
              std::string::npos)
        << table;
    const auto details = nlohmann::json::parse(frustum3d::NuScenesDetailsJson(result));
    EXPECT_EQ(details.size(), 40u);
    EXPECT_EQ(details["car:2.0"]["precision"].size(), 101u);
    EXPECT_EQ(details["car:2.0"]["recall"][100].get<double>(), 1.0);
}

// ---------------------------------------------------------------------------------------------
// Bit for bit against numpy. The expected lines were computed with numpy 1.24 by a Python
// re-implementation of the devkit's arithmetic (accumulate, calc_ap, calc_tp, DetectionMetrics:
// np.interp, np.mean, np.nanmean, np.linalg.norm, cummean), on a random scene of 4 samples, 7
// classes, 12 GT and 24 predictions with tied scores (yaw taken as atan2 of the rotation matrix,
// as pyquaternion's rotation_matrix gives it). 1000 such random scenes agreed exactly.

namespace {

const char* const kNumpyGt =
    R"({"meta":{},"results":{"s0":[],"s1":[{"sample_token":"s1","translation":[9.0649,-3.1813,1.0],"si)"
    R"(ze":[1.9429,4.283,1.7241],"rotation":[0.9927,0.0,0.0,-0.1203],"velocity":[-1.1198,-1.1662],"det)"
    R"(ection_name":"traffic_cone","detection_score":-1.0,"attribute_name":""},{"sample_token":"s1","t)"
    R"(ranslation":[-19.3048,1.1994,1.0],"size":[0.8792,4.35,2.7296],"rotation":[0.9479,0.0,0.0,-0.318)"
    R"(7],"velocity":[1.7098,2.0646],"detection_name":"bicycle","detection_score":-1.0,"attribute_name)"
    R"(":"cycle.with_rider"},{"sample_token":"s1","translation":[16.2988,11.8461,1.0],"size":[1.6861,1)"
    R"(.0193,1.7312],"rotation":[0.9272,0.0,0.0,-0.3746],"velocity":[-0.3507,-2.5548],"detection_name")"
    R"(:"pedestrian","detection_score":-1.0,"attribute_name":"pedestrian.standing"},{"sample_token":"s)"
    R"(1","translation":[-17.6236,-9.7978,1.0],"size":[2.557,3.0426,2.6812],"rotation":[1.0,0.0,0.0,-0)"
    R"(.0048],"velocity":[-2.6147,-0.2959],"detection_name":"barrier","detection_score":-1.0,"attribut)"
    R"(e_name":""},{"sample_token":"s1","translation":[4.7422,8.208,1.0],"size":[1.9886,1.9028,2.5544])"
    R"(,"rotation":[0.5961,0.0,0.0,0.8029],"velocity":[-0.7213,-0.916],"detection_name":"traffic_cone")"
    R"(,"detection_score":-1.0,"attribute_name":""},{"sample_token":"s1","translation":[16.3496,-19.88)"
    R"(72,1.0],"size":[1.1275,2.7456,1.7814],"rotation":[0.8562,0.0,0.0,-0.5166],"velocity":[2.4877,0.)"
    R"(6987],"detection_name":"pedestrian","detection_score":-1.0,"attribute_name":"pedestrian.moving")"
    R"(}],"s2":[{"sample_token":"s2","translation":[-1.5228,-13.6082,1.0],"size":[0.9899,2.9496,2.0431)"
    R"(],"rotation":[0.8519,0.0,0.0,-0.5237],"velocity":[2.0817,1.25],"detection_name":"pedestrian","d)"
    R"(etection_score":-1.0,"attribute_name":"pedestrian.moving"},{"sample_token":"s2","translation":[)"
    R"(-12.5312,-1.3599,1.0],"size":[2.9879,3.1258,1.0317],"rotation":[0.2271,0.0,0.0,-0.9739],"veloci)"
    R"(ty":[1.5591,-0.8572],"detection_name":"car","detection_score":-1.0,"attribute_name":"vehicle.pa)"
    R"(rked"},{"sample_token":"s2","translation":[-0.8474,-1.0677,1.0],"size":[1.6706,3.1835,1.5811],")"
    R"(rotation":[0.9717,0.0,0.0,-0.2362],"velocity":[0.416,0.0077],"detection_name":"pedestrian","det)"
    R"(ection_score":-1.0,"attribute_name":"pedestrian.moving"}],"s3":[{"sample_token":"s3","translati)"
    R"(on":[-6.7844,8.3929,1.0],"size":[1.6711,0.8812,2.6198],"rotation":[0.5206,0.0,0.0,-0.8538],"vel)"
    R"(ocity":[-1.1217,2.4686],"detection_name":"truck","detection_score":-1.0,"attribute_name":"vehic)"
    R"(le.parked"},{"sample_token":"s3","translation":[3.0058,16.8797,1.0],"size":[0.8797,3.4702,1.101)"
    R"(1],"rotation":[0.4652,0.0,0.0,-0.8852],"velocity":[1.13,-1.3804],"detection_name":"bus","detect)"
    R"(ion_score":-1.0,"attribute_name":"vehicle.moving"},{"sample_token":"s3","translation":[-11.1668)"
    R"(,-8.5297,1.0],"size":[1.5188,3.4041,2.123],"rotation":[0.8544,0.0,0.0,0.5197],"velocity":[-1.70)"
    R"(02,2.8819],"detection_name":"car","detection_score":-1.0,"attribute_name":"vehicle.stopped"}]}})";
const char* const kNumpyPred =
    R"({"meta":{},"results":{"s0":[{"sample_token":"s0","translation":[-18.5529,16.5206,1.0],"size":[1)"
    R"(.0,2.0,1.5],"rotation":[0.9888,0.0,0.0,0.1494],"velocity":[0.0,0.0],"detection_name":"barrier",)"
    R"("detection_score":0.24,"attribute_name":""},{"sample_token":"s0","translation":[15.1797,7.254,1)"
    R"(.0],"size":[1.0,2.0,1.5],"rotation":[0.9888,0.0,0.0,0.1494],"velocity":[0.0,0.0],"detection_nam)"
    R"(e":"car","detection_score":0.86,"attribute_name":"vehicle.parked"},{"sample_token":"s0","transl)"
    R"(ation":[-10.4114,-6.4769,1.0],"size":[1.0,2.0,1.5],"rotation":[0.9888,0.0,0.0,0.1494],"velocity)"
    R"(":[0.0,0.0],"detection_name":"bus","detection_score":0.71,"attribute_name":"vehicle.moving"},{")"
    R"(sample_token":"s0","translation":[-4.309,-6.2264,1.0],"size":[1.0,2.0,1.5],"rotation":[0.9888,0)"
    R"(.0,0.0,0.1494],"velocity":[0.0,0.0],"detection_name":"bus","detection_score":0.94,"attribute_na)"
    R"(me":"vehicle.moving"}],"s1":[{"sample_token":"s1","translation":[8.2573,-2.8574,1.0],"size":[2.)"
    R"(1691,4.1561,2.0105],"rotation":[0.5737,0.0,0.0,0.8191],"velocity":[-2.605,2.7553],"detection_na)"
    R"(me":"traffic_cone","detection_score":0.8,"attribute_name":""},{"sample_token":"s1","translation)"
    R"(":[-19.6499,-1.03,1.0],"size":[0.7715,5.4531,2.2913],"rotation":[0.9908,0.0,0.0,0.135],"velocit)"
    R"(y":[0.0004,-2.5301],"detection_name":"bicycle","detection_score":0.3,"attribute_name":"cycle.wi)"
    R"(thout_rider"},{"sample_token":"s1","translation":[-18.0312,-9.7318,1.0],"size":[3.2631,2.5529,3)"
    R"(.0916],"rotation":[0.9876,0.0,0.0,-0.1571],"velocity":[1.3255,1.0696],"detection_name":"barrier)"
    R"(","detection_score":0.6,"attribute_name":""},{"sample_token":"s1","translation":[15.3551,-20.49)"
    R"(15,1.0],"size":[0.791,2.5073,1.4876],"rotation":[0.2488,0.0,0.0,0.9686],"velocity":[2.1316,0.84)"
    R"(85],"detection_name":"pedestrian","detection_score":0.505553,"attribute_name":"pedestrian.stand)"
    R"(ing"},{"sample_token":"s1","translation":[15.7581,-14.8498,1.0],"size":[1.0,2.0,1.5],"rotation")"
    R"(:[0.9888,0.0,0.0,0.1494],"velocity":[0.0,0.0],"detection_name":"traffic_cone","detection_score")"
    R"(:0.1,"attribute_name":""},{"sample_token":"s1","translation":[-1.664,4.5479,1.0],"size":[1.0,2.)"
    R"(0,1.5],"rotation":[0.9888,0.0,0.0,0.1494],"velocity":[0.0,0.0],"detection_name":"bus","detectio)"
    R"(n_score":0.62,"attribute_name":"vehicle.moving"}],"s2":[{"sample_token":"s2","translation":[-0.)"
    R"(0918,-13.7874,1.0],"size":[1.0663,3.8266,2.317],"rotation":[0.9637,0.0,0.0,0.267],"velocity":[1)"
    R"(.983,1.1132],"detection_name":"pedestrian","detection_score":0.919652,"attribute_name":"pedestr)"
    R"(ian.standing"},{"sample_token":"s2","translation":[-12.5433,-1.7428,1.0],"size":[3.6718,3.021,0)"
    R"(.822],"rotation":[0.3538,0.0,0.0,0.9353],"velocity":[-1.0673,0.6825],"detection_name":"car","de)"
    R"(tection_score":0.878499,"attribute_name":"vehicle.moving"},{"sample_token":"s2","translation":[)"
    R"(6.604,19.0998,1.0],"size":[1.0,2.0,1.5],"rotation":[0.9888,0.0,0.0,0.1494],"velocity":[0.0,0.0])"
    R"(,"detection_name":"truck","detection_score":0.45,"attribute_name":"vehicle.parked"},{"sample_to)"
    R"(ken":"s2","translation":[15.963,-13.2373,1.0],"size":[1.0,2.0,1.5],"rotation":[0.9888,0.0,0.0,0)"
    R"(.1494],"velocity":[0.0,0.0],"detection_name":"pedestrian","detection_score":0.67,"attribute_nam)"
    R"(e":"pedestrian.moving"},{"sample_token":"s2","translation":[4.4799,-1.6191,1.0],"size":[1.0,2.0)"
    R"(,1.5],"rotation":[0.9888,0.0,0.0,0.1494],"velocity":[0.0,0.0],"detection_name":"car","detection)"
    R"(_score":0.03,"attribute_name":"vehicle.parked"},{"sample_token":"s2","translation":[15.4652,3.8)"
    R"(641,1.0],"size":[1.0,2.0,1.5],"rotation":[0.9888,0.0,0.0,0.1494],"velocity":[0.0,0.0],"detectio)"
    R"(n_name":"pedestrian","detection_score":0.26,"attribute_name":"pedestrian.moving"},{"sample_toke)"
    R"(n":"s2","translation":[12.2296,-3.7916,1.0],"size":[1.0,2.0,1.5],"rotation":[0.9888,0.0,0.0,0.1)"
    R"(494],"velocity":[0.0,0.0],"detection_name":"pedestrian","detection_score":0.64,"attribute_name")"
    R"(:"pedestrian.moving"}],"s3":[{"sample_token":"s3","translation":[-7.1715,8.6768,1.0],"size":[1.)"
    R"(5698,0.7921,3.2521],"rotation":[0.4192,0.0,0.0,0.9079],"velocity":[-1.4756,2.6018],"detection_n)"
    R"(ame":"truck","detection_score":0.271005,"attribute_name":"vehicle.parked"},{"sample_token":"s3")"
    R"(,"translation":[-10.0927,-8.8724,1.0],"size":[1.269,4.024,1.9355],"rotation":[0.8833,0.0,0.0,-0)"
    R"(.4688],"velocity":[-1.0281,-0.9938],"detection_name":"car","detection_score":0.774142,"attribut)"
    R"(e_name":"vehicle.stopped"},{"sample_token":"s3","translation":[2.817,13.0895,1.0],"size":[1.0,2)"
    R"(.0,1.5],"rotation":[0.9888,0.0,0.0,0.1494],"velocity":[0.0,0.0],"detection_name":"truck","detec)"
    R"(tion_score":0.18,"attribute_name":"vehicle.parked"},{"sample_token":"s3","translation":[8.0838,)"
    R"(-9.7357,1.0],"size":[1.0,2.0,1.5],"rotation":[0.9888,0.0,0.0,0.1494],"velocity":[0.0,0.0],"dete)"
    R"(ction_name":"bicycle","detection_score":0.24,"attribute_name":"cycle.without_rider"},{"sample_t)"
    R"(oken":"s3","translation":[19.2754,14.1218,1.0],"size":[1.0,2.0,1.5],"rotation":[0.9888,0.0,0.0,)"
    R"(0.1494],"velocity":[0.0,0.0],"detection_name":"bus","detection_score":0.84,"attribute_name":"ve)"
    R"(hicle.moving"},{"sample_token":"s3","translation":[12.1753,17.4565,1.0],"size":[1.0,2.0,1.5],"r)"
    R"(otation":[0.9888,0.0,0.0,0.1494],"velocity":[0.0,0.0],"detection_name":"traffic_cone","detectio)"
    R"(n_score":0.16,"attribute_name":""},{"sample_token":"s3","translation":[5.9215,-11.4108,1.0],"si)"
    R"(ze":[1.0,2.0,1.5],"rotation":[0.9888,0.0,0.0,0.1494],"velocity":[0.0,0.0],"detection_name":"bic)"
    R"(ycle","detection_score":0.93,"attribute_name":"cycle.without_rider"}]}})";
const char* const kNumpyExpected = R"(car ap 0.43518518518518517
car ap 0.43518518518518517
car ap 0.73559670781893005
car ap 0.73559670781893005
car tp0 0.50723418229973039
car tp1 0.34296832520006865
car tp2 1.3294533595702507
car tp3 3.1927294793060477
car tp4 0.83322057935739813
truck ap 0.19794238683127574
truck ap 0.19794238683127574
truck ap 0.19794238683127574
truck ap 0.19794238683127574
truck tp0 0.48004751848124438
truck tp1 0.2985554205925674
truck tp2 1.9602306712069757
truck tp3 0.37813681386503489
truck tp4 0
bus ap 0
bus ap 0
bus ap 0
bus ap 0
bus tp0 1
bus tp1 1
bus tp2 1
bus tp3 1
bus tp4 1
trailer ap 0
trailer ap 0
trailer ap 0
trailer ap 0
trailer tp0 1
trailer tp1 1
trailer tp2 1
trailer tp3 1
trailer tp4 1
construction_vehicle ap 0
construction_vehicle ap 0
construction_vehicle ap 0
construction_vehicle ap 0
construction_vehicle tp0 1
construction_vehicle tp1 1
construction_vehicle tp2 1
construction_vehicle tp3 1
construction_vehicle tp4 1
pedestrian ap 0
pedestrian ap 0
pedestrian ap 0.25596707818930042
pedestrian ap 0.25596707818930042
pedestrian tp0 1.366365345430157
pedestrian tp1 0.39513913809934842
pedestrian tp2 1.8922364456956255
pedestrian tp3 0.22793832428941077
pedestrian tp4 1
motorcycle ap 0
motorcycle ap 0
motorcycle ap 0
motorcycle ap 0
motorcycle tp0 1
motorcycle tp1 1
motorcycle tp2 1
motorcycle tp3 1
motorcycle tp4 1
bicycle ap 0
bicycle ap 0
bicycle ap 0
bicycle ap 0.19794238683127574
bicycle tp0 1
bicycle tp1 1
bicycle tp2 1
bicycle tp3 1
bicycle tp4 1
traffic_cone ap 0
traffic_cone ap 0.43621399176954734
traffic_cone ap 0.43621399176954734
traffic_cone ap 0.43621399176954734
traffic_cone tp0 0.87013158200354856
traffic_cone tp1 0.24948185493649469
traffic_cone tp2 nan
traffic_cone tp3 nan
traffic_cone tp4 nan
barrier ap 0.99382716049382747
barrier ap 0.99382716049382747
barrier ap 0.99382716049382747
barrier ap 0.99382716049382747
barrier tp0 0.41290890036423178
barrier tp1 0.39878517225672233
barrier tp2 0.30590163752128846
barrier tp3 nan
barrier tp4 nan
mean_ap 0.22817901234567906
tp_err0 0.86366875285789124
tp_err1 0.66849299110852001
tp_err2 1.1653135682215712
tp_err3 1.0998505771825617
tp_err4 0.85415257241967479
nds 0.17545807453423093
)";

}  // namespace

TEST(NuScenesDetection, EqualsNumpyBitForBit) {
    const NuScenesSubmission gt = frustum3d::ParseNuScenesSubmission(kNumpyGt, "gt");
    const NuScenesSubmission pred = frustum3d::ParseNuScenesSubmission(kNumpyPred, "pred");
    std::vector<NuScenesEvalSample> samples;
    for (const auto& s : gt.results) {
        NuScenesEvalSample sample;
        sample.sample_token = s.sample_token;
        sample.gt = s.boxes;
        samples.push_back(std::move(sample));
    }
    const NuScenesDetectionResult r = frustum3d::EvaluateNuScenesDetection(samples, pred);
    std::string text;
    char line[128];
    for (const auto& c : r.classes) {
        for (double ap : c.ap) {
            std::snprintf(line, sizeof line, "%s ap %.17g\n", c.name.c_str(), ap);
            text += line;
        }
        for (int m = 0; m < 5; ++m) {
            std::snprintf(line, sizeof line, "%s tp%d %.17g\n", c.name.c_str(), m,
                          c.tp_errors[size_t(m)]);
            text += line;
        }
    }
    std::snprintf(line, sizeof line, "mean_ap %.17g\n", r.mean_ap);
    text += line;
    for (int m = 0; m < 5; ++m) {
        std::snprintf(line, sizeof line, "tp_err%d %.17g\n", m, r.tp_errors[size_t(m)]);
        text += line;
    }
    std::snprintf(line, sizeof line, "nds %.17g\n", r.nd_score);
    text += line;
    EXPECT_EQ(text, kNumpyExpected);
}

// ---------------------------------------------------------------------------------------------
// Real data: the ground truth of PandaSet 002 (nuScenes schema) submitted as predictions.

TEST(NuScenesDetectionPandaset, GroundTruthAsSubmissionScoresPerfectly) {
    FRUSTUM3D_REQUIRE_SHARED("data/nuscenes-pandaset");
    frustum3d::DatasetOptions options;
    options.version = "v1.0-pandaset";
    const frustum3d::NuScenesDataset dataset(
        (frustum3d::testing::SharedDir() / "data/nuscenes-pandaset").string(), options);
    const auto samples = frustum3d::NuScenesEvalSamples(dataset);
    ASSERT_EQ(samples.size(), 50u);

    // Only the boxes the devkit keeps: within range and with points; score 1; velocity 0 where
    // the ground truth has none (JSON has no NaN); the annotated attribute or the default.
    const NuScenesDetectionConfig config;
    NuScenesSubmission submission;
    submission.meta.use_lidar = true;
    std::set<std::string> present;
    for (const auto& sample : samples) {
        NuScenesSampleBoxes boxes{sample.sample_token, {}};
        for (const auto& g : sample.gt) {
            double range = 0.0;
            for (const auto& [name, r] : config.class_range) {
                if (name == g.detection_name) range = r;
            }
            const Eigen::Vector3d d = g.translation - sample.ego_translation;
            if (!(std::sqrt(d.x() * d.x() + d.y() * d.y()) < range) || g.num_pts == 0) continue;
            NuScenesBox p = g;
            p.detection_score = 1.0;
            p.num_pts = -1;
            if (!p.velocity.allFinite()) p.velocity.setZero();
            if (p.attribute_name.empty())
                p.attribute_name = frustum3d::DefaultAttribute(p.detection_name);
            present.insert(p.detection_name);
            boxes.boxes.push_back(p);
        }
        submission.results.push_back(std::move(boxes));
    }
    // Through the file format and back.
    const fs::path path = frustum3d::testing::ScratchDir("nuscenes_pandaset_gt") / "gt.json";
    frustum3d::WriteNuScenesSubmission(path.string(), submission);
    frustum3d::NuScenesSubmissionCheck check;
    check.sample_tokens = dataset.SampleTokens();
    const NuScenesSubmission read = frustum3d::ReadNuScenesSubmission(path.string(), check);

    const NuScenesDetectionResult result = frustum3d::EvaluateNuScenesDetection(samples, read);
    std::cout << frustum3d::NuScenesSummaryTable(result);
    std::cout << "GT boxes " << result.gt_filter.total << " -> range "
              << result.gt_filter.after_range << " -> points " << result.gt_filter.after_points
              << " -> racks " << result.gt_filter.after_bike_racks << "\n";
    EXPECT_EQ(present, (std::set<std::string>{"car", "truck", "trailer", "construction_vehicle",
                                              "pedestrian", "motorcycle", "traffic_cone"}));
    EXPECT_EQ(result.pred_filter.after_bike_racks, result.gt_filter.after_bike_racks);
    for (const auto& c : result.classes) {
        if (!present.contains(c.name)) {
            EXPECT_EQ(c.mean_ap, 0.0) << c.name;
            continue;
        }
        ExpectPerfectAp(c.ap, c.name);
        EXPECT_EQ(c.tp_errors[frustum3d::kTransErr], 0.0) << c.name;
        EXPECT_NEAR(c.tp_errors[frustum3d::kScaleErr], 0.0, 1e-12) << c.name;
        if (c.name != "traffic_cone") {  // cones: no orientation, velocity or attribute
            EXPECT_NEAR(c.tp_errors[frustum3d::kOrientErr], 0.0, 1e-12) << c.name;
            EXPECT_NEAR(c.tp_errors[frustum3d::kVelErr], 0.0, 1e-12) << c.name;
            EXPECT_EQ(c.tp_errors[frustum3d::kAttrErr], 0.0) << c.name;
        }
    }
    EXPECT_NEAR(result.mean_ap, double(present.size()) / 10.0, kExact);
}

// ---------------------------------------------------------------------------------------------
// Velocity (AVE, vel_err) and attribute (AAE, attr_err) against the devkit's rules:
// common/utils.py velocity_l2 (np.linalg.norm of pred.velocity - gt.velocity, both (vx, vy)),
// attr_acc (NaN when the GT attribute_name is '', else float(names equal)), cummean (running
// mean ignoring NaN, 0 before the first number, ones when all NaN); detection/algo.py accumulate
// (match errors as cummean in descending score order, interpolated onto the 101 recall points
// through the confidence) and calc_tp (mean over indices round(100 * min_recall) + 1 up to
// max_recall_ind inclusive, 1 when that range is empty); evaluate.py (traffic_cone: attr, vel,
// orient NaN; barrier: attr, vel NaN); data_classes.py DetectionMetrics (np.nanmean over
// classes, score max(0, 1 - error), NDS = (5 mAP + sum of scores) / 10).
//
// A pattern used below: two GT cars, both matched exactly, the first with score 0.9 and error
// a, the second with score 0.6 and error b. The cumulative means are a and (a + b) / 2 at recall
// 0.5 and 1; confidence is linear in recall between them and the error linear in confidence, so
// the error curve is a up to recall 0.5 and the line from a to (a + b) / 2 over (0.5, 1]. The
// mean over r = 0.11 .. 1 (90 points: 40 at or below 0.5, 50 above) is
//   (40 a + sum_{j=1..50} [a + (j / 50) ((a + b) / 2 - a)]) / 90
//   = (90 a + 25.5 ((a + b) / 2 - a)) / 90.

namespace {

/// One TP metric of one class at the TP threshold (2 m) through accumulate and calc_tp.
double TpErr(const BoxesBySample& gt, const BoxesBySample& pred, frustum3d::NuScenesTpMetric m,
             const std::string& name = "car") {
    const NuScenesMetricData md =
        frustum3d::NuScenesAccumulate(ToSamples(gt), ToSamples(pred), name, 2.0);
    return frustum3d::NuScenesCalcTp(md, 0.1, m);
}

NuScenesBox WithVelocity(NuScenesBox box, double vx, double vy) {
    box.velocity = {vx, vy};
    return box;
}

NuScenesBox WithAttribute(NuScenesBox box, const std::string& attribute) {
    box.attribute_name = attribute;
    return box;
}

/// The two-match pattern's calc_tp value for errors a (score 0.9) then b (score 0.6).
double TwoMatchTp(double a, double b) { return (90.0 * a + 25.5 * ((a + b) / 2.0 - a)) / 90.0; }

}  // namespace

TEST(NuScenesVelocityAttribute, VelocityErrorIsTheL2NormOfTheXyVelocityDifference) {
    // One exact match, so every recall point holds that match's error.
    auto ave = [](double gvx, double gvy, double pvx, double pvy) {
        const BoxesBySample gt = {{"s", {WithVelocity(Box("s", 4, 4), gvx, gvy)}}};
        const BoxesBySample pred = {{"s", {WithVelocity(Box("s", 4, 4, 0.8), pvx, pvy)}}};
        return TpErr(gt, pred, frustum3d::kVelErr);
    };
    // Same speed 5 m/s, other direction: |(4 - 3, 3 - 4)| = sqrt(2), not the speed difference 0.
    EXPECT_NEAR(ave(3, 4, 4, 3), std::sqrt(2.0), 1e-12);
    // Reversed: |(-3 - 3, 0)| = 6, not 0.
    EXPECT_NEAR(ave(3, 0, -3, 0), 6.0, 1e-12);
    // Both components: |(-1 - 2, 5 - 1)| = |(-3, 4)| = 5.
    EXPECT_NEAR(ave(2, 1, -1, 5), 5.0, 1e-12);
    // Static GT, prediction 0.3 m/s: 0.3. (Class errors above 1, as 6 and 5 here, are kept:
    // only the score of the mean over classes is clipped.)
    EXPECT_NEAR(ave(0, 0, 0, 0.3), 0.3, 1e-12);

    // The same through the whole evaluation, for a pedestrian: only AVE changes.
    const BoxesBySample gt = {{"s", {WithVelocity(Box("s", 6, -2, -1, "pedestrian"), 1.0, 0.5)}}};
    const BoxesBySample pred = {
        {"s", {WithVelocity(Box("s", 6, -2, 0.7, "pedestrian"), -0.5, 2.5)}}};  // |(-1.5, 2)|
    const auto ped = ClassOf(Evaluate(gt, pred), "pedestrian");
    EXPECT_NEAR(ped.tp_errors[frustum3d::kVelErr], 2.5, 1e-12);
    EXPECT_EQ(ped.tp_errors[frustum3d::kTransErr], 0.0);
    EXPECT_EQ(ped.tp_errors[frustum3d::kAttrErr], 0.0);  // pedestrian.moving on both
}

TEST(NuScenesVelocityAttribute, TwoSpeedErrorsAreCumulativeMeansInScoreOrder) {
    // Speed errors 1 (GT (0, 0), pred (1, 0)) and 3 (GT (2, 0), pred (2, 3)).
    const NuScenesBox g1 = Box("s", 0, 0), g2 = WithVelocity(Box("s", 10, 0), 2, 0);
    const BoxesBySample gt = {{"s", {g1, g2}}};
    // Error 1 scored 0.9, error 3 scored 0.6: cummean 1, 2; curve 1 up to recall 0.5, then 2r.
    //   (40 * 1 + sum_{r=0.51..1} 2r) / 90 = (40 + 75.5) / 90 = 115.5 / 90.
    const BoxesBySample first_small = {
        {"s", {WithVelocity(Box("s", 0, 0, 0.9), 1, 0), WithVelocity(Box("s", 10, 0, 0.6), 2, 3)}}};
    EXPECT_NEAR(TpErr(gt, first_small, frustum3d::kVelErr), 115.5 / 90.0, 1e-9);
    EXPECT_NEAR(TwoMatchTp(1, 3), 115.5 / 90.0, 1e-12);
    // The scores swapped: cummean 3, 2; curve 3 up to 0.5, then 4 - 2r.
    //   (40 * 3 + sum_{r=0.51..1} (4 - 2r)) / 90 = (120 + 124.5) / 90 = 244.5 / 90.
    const BoxesBySample first_large = {
        {"s", {WithVelocity(Box("s", 0, 0, 0.6), 1, 0), WithVelocity(Box("s", 10, 0, 0.9), 2, 3)}}};
    EXPECT_NEAR(TpErr(gt, first_large, frustum3d::kVelErr), 244.5 / 90.0, 1e-9);
    // The plain mean of the two errors (2) is neither.
    // The listing order of the predictions does not matter, only their scores.
    const BoxesBySample reordered = {{"s", {first_small[0].second[1], first_small[0].second[0]}}};
    EXPECT_NEAR(TpErr(gt, reordered, frustum3d::kVelErr), 115.5 / 90.0, 1e-9);
}

TEST(NuScenesVelocityAttribute, AttributeMismatchOnOneOfTwoMatches) {
    const NuScenesBox g1 = Box("s", 0, 0), g2 = Box("s", 10, 0);  // both vehicle.parked
    const BoxesBySample gt = {{"s", {g1, g2}}};
    // Right attribute at 0.9, wrong (vehicle.moving) at 0.6: attr_err 0 then 1, cummean 0, 0.5;
    // curve 0 up to 0.5, then r - 0.5: sum_{j=1..50} 0.01 j = 12.75, so 12.75 / 90.
    const BoxesBySample wrong_last = {
        {"s", {Box("s", 0, 0, 0.9), WithAttribute(Box("s", 10, 0, 0.6), "vehicle.moving")}}};
    EXPECT_NEAR(TpErr(gt, wrong_last, frustum3d::kAttrErr), 12.75 / 90.0, 1e-9);
    EXPECT_NEAR(TwoMatchTp(0, 1), 12.75 / 90.0, 1e-12);
    // Wrong first: cummean 1, 0.5; curve 1 up to 0.5, then 1.5 - r: (90 - 12.75) / 90.
    const BoxesBySample wrong_first = {
        {"s", {WithAttribute(Box("s", 0, 0, 0.9), "vehicle.moving"), Box("s", 10, 0, 0.6)}}};
    EXPECT_NEAR(TpErr(gt, wrong_first, frustum3d::kAttrErr), 77.25 / 90.0, 1e-9);
    // An empty predicted attribute is a mismatch where the GT has one (names differ).
    const BoxesBySample empty_last = {
        {"s", {Box("s", 0, 0, 0.9), WithAttribute(Box("s", 10, 0, 0.6), "")}}};
    EXPECT_NEAR(TpErr(gt, empty_last, frustum3d::kAttrErr), 12.75 / 90.0, 1e-9);
    // The attribute does not touch the other errors.
    EXPECT_EQ(TpErr(gt, wrong_first, frustum3d::kVelErr), 0.0);
    EXPECT_EQ(TpErr(gt, wrong_first, frustum3d::kTransErr), 0.0);
    // Through the evaluation: car AAE 77.25 / 90; mAAE = (77.25 / 90 + 7 * 1) / 8 (cones and
    // barriers NaN, the 7 other classes absent: 1).
    const auto result = Evaluate(gt, wrong_first);
    EXPECT_NEAR(ClassOf(result, "car").tp_errors[frustum3d::kAttrErr], 77.25 / 90.0, 1e-9);
    EXPECT_NEAR(result.tp_errors[frustum3d::kAttrErr], (77.25 / 90.0 + 7.0) / 8.0, 1e-9);
}

TEST(NuScenesVelocityAttribute, GtWithoutAttributeOrVelocityIsLeftOutOfTheCumulativeMean) {
    // attr_acc is NaN when the GT has no attribute name (about 0.4 % of nuScenes annotations);
    // velocity_l2 is NaN when the GT velocity is unknown. cummean skips NaN and is 0 until the
    // first number.
    const NuScenesBox plain = Box("s", 10, 0);
    const BoxesBySample no_attr_first = {{"s", {WithAttribute(Box("s", 0, 0), ""), plain}}};
    const BoxesBySample wrong = {
        {"s", {Box("s", 0, 0, 0.9), WithAttribute(Box("s", 10, 0, 0.6), "vehicle.moving")}}};
    // attr_err NaN then 1: cummean 0, 1; curve 0 up to 0.5 then 2 (r - 0.5): 25.5 / 90.
    EXPECT_NEAR(TpErr(no_attr_first, wrong, frustum3d::kAttrErr), 25.5 / 90.0, 1e-9);
    // attr_err 1 then NaN: cummean 1, 1 -> 1 (NaN counted as correct would give 77.25 / 90).
    const BoxesBySample no_attr_last = {{"s", {Box("s", 0, 0), WithAttribute(plain, "")}}};
    const BoxesBySample wrong_first = {
        {"s", {WithAttribute(Box("s", 0, 0, 0.9), "vehicle.moving"), Box("s", 10, 0, 0.6)}}};
    EXPECT_NEAR(TpErr(no_attr_last, wrong_first, frustum3d::kAttrErr), 1.0, 1e-12);

    // Velocity: GT velocity unknown on the first match, error 2 on the second: cummean 0, 2;
    // curve 0 up to 0.5 then 4 (r - 0.5): 51 / 90.
    const double nan = std::nan("");
    const BoxesBySample no_vel_first = {
        {"s", {WithVelocity(Box("s", 0, 0), nan, nan), WithVelocity(plain, 0, 2)}}};
    const BoxesBySample still = {{"s", {Box("s", 0, 0, 0.9), Box("s", 10, 0, 0.6)}}};
    EXPECT_NEAR(TpErr(no_vel_first, still, frustum3d::kVelErr), 51.0 / 90.0, 1e-9);
    // Unknown on the second: cummean 2, 2 -> 2.
    const BoxesBySample no_vel_last = {
        {"s", {WithVelocity(Box("s", 0, 0), 0, 2), WithVelocity(plain, nan, nan)}}};
    EXPECT_NEAR(TpErr(no_vel_last, still, frustum3d::kVelErr), 2.0, 1e-12);
}

TEST(NuScenesVelocityAttribute, TopMatchBelowMinRecallStillCountsThroughTheCumulativeMean) {
    // 10 cars all matched exactly, scores 1, 0.95, ..., 0.55; only the top one has a speed error,
    // 10 m/s. cummean after k matches: 10 / k at recall k / 10. The point at recall 0.1 (value
    // 10) is excluded, but the cumulative means beyond it still carry the top match: between
    // recall k / 10 and (k + 1) / 10 the curve is linear from 10 / k to 10 / (k + 1), so
    //   sum_{i=11..100} = sum_{k=1..9} sum_{j=1..10} [10 / k + (j / 10) (10 / (k + 1) - 10 / k)]
    //                   = sum_{k=1..9} [45 / k + 55 / (k + 1)] = 45 H9 + 55 (H10 - 1),
    // divided by 90 (about 2.5933). A mean of the raw errors of the matches beyond 10 % recall
    // would be 0; including the point at 0.1 would give (10 + that sum) / 91.
    BoxesBySample gt = {{"s", {}}}, pred = {{"s", {}}};
    for (int k = 0; k < 10; ++k) {
        gt[0].second.push_back(Box("s", 5.0 * k, 0));
        NuScenesBox p = Box("s", 5.0 * k, 0, 1.0 - 0.05 * k);
        if (k == 0) p.velocity = {10.0, 0.0};
        pred[0].second.push_back(p);
    }
    double h9 = 0.0;
    for (int k = 1; k <= 9; ++k) h9 += 1.0 / k;
    const double h10 = h9 + 0.1;
    const double expected = (45.0 * h9 + 55.0 * (h10 - 1.0)) / 90.0;
    EXPECT_NEAR(TpErr(gt, pred, frustum3d::kVelErr), expected, 1e-9);
    EXPECT_NEAR(expected, 2.5932980599647, 1e-12);
    // The same for attributes: the top match wrong, 1 / k instead of 10 / k.
    pred[0].second[0].velocity = {0.0, 0.0};
    pred[0].second[0].attribute_name = "vehicle.stopped";
    EXPECT_NEAR(TpErr(gt, pred, frustum3d::kAttrErr), expected / 10.0, 1e-9);
    EXPECT_EQ(TpErr(gt, pred, frustum3d::kVelErr), 0.0);
}

TEST(NuScenesVelocityAttribute, ErrorsAreTakenAtTheTwoMetreThreshold) {
    // Speed error 0.5 and the wrong attribute on one car. 1.5 m off: matched at 2 m, so AVE 0.5,
    // AAE 1, ATE 1.5. Exactly 2 m off: matched at 4 m only (match needs distance < 2), so the
    // 2 m curve has no match and every TP error is 1 (no_predictions), not 0.5.
    const BoxesBySample gt = {{"s", {Box("s", 10, 10)}}};
    NuScenesBox p = WithAttribute(WithVelocity(Box("s", 11.5, 10, 0.8), 0.5, 0), "vehicle.moving");
    const auto near = ClassOf(Evaluate(gt, {{"s", {p}}}), "car");
    EXPECT_NEAR(near.tp_errors[frustum3d::kVelErr], 0.5, 1e-12);
    EXPECT_EQ(near.tp_errors[frustum3d::kAttrErr], 1.0);
    EXPECT_NEAR(near.tp_errors[frustum3d::kTransErr], 1.5, 1e-12);
    EXPECT_EQ(near.ap[0], 0.0);
    EXPECT_EQ(near.ap[1], 0.0);
    ExpectPerfectAp({near.ap[2], near.ap[3]}, "car");

    p.translation.x() = 12.0;
    const auto far = ClassOf(Evaluate(gt, {{"s", {p}}}), "car");
    for (double e : far.tp_errors) EXPECT_EQ(e, 1.0);
    EXPECT_EQ(far.ap[2], 0.0);
    ExpectPerfectAp({far.ap[3]}, "car");
    // The 4 m curve did measure them: its error curves hold 0.5 (velocity) and 1 (attribute).
    EXPECT_NEAR(far.curves[3].errors[frustum3d::kVelErr][50], 0.5, 1e-12);
    EXPECT_NEAR(frustum3d::NuScenesCalcTp(far.curves[3], 0.1, frustum3d::kVelErr), 0.5, 1e-12);
}

TEST(NuScenesVelocityAttribute, ConeAndBarrierVelocityAndAttributeAreNaNAndLeftOutOfTheMeans) {
    // A car (speed error 0.5, right attribute), a cone 0.3 m off with speed error 10 and yaw
    // error 1, a barrier reversed (+pi + 0.2) with speed error 8. All three detected at every
    // threshold (AP 1).
    const NuScenesBox car = WithAttribute(WithVelocity(Box("s", 5, 5), 1, 0), "vehicle.moving");
    const NuScenesBox cone = Box("s", 2, 2, -1, "traffic_cone");
    const NuScenesBox barrier = WithYaw(Box("s", -3, 4, -1, "barrier"), 0.5);
    NuScenesBox p_car = WithVelocity(car, 1.5, 0);
    p_car.detection_score = 0.9;
    NuScenesBox p_cone = WithYaw(WithVelocity(Box("s", 2.3, 2, 0.8, "traffic_cone"), 10, 0), 1.0);
    NuScenesBox p_barrier =
        WithVelocity(WithYaw(Box("s", -3, 4, 0.7, "barrier"), 0.5 + std::numbers::pi + 0.2), 0, 8);
    const auto result =
        Evaluate({{"s", {car, cone, barrier}}}, {{"s", {p_car, p_cone, p_barrier}}});

    const auto& c = ClassOf(result, "car");
    EXPECT_NEAR(c.tp_errors[frustum3d::kVelErr], 0.5, 1e-12);
    EXPECT_EQ(c.tp_errors[frustum3d::kAttrErr], 0.0);
    const auto& tc = ClassOf(result, "traffic_cone");
    EXPECT_NEAR(tc.tp_errors[frustum3d::kTransErr], 0.3, 1e-12);
    EXPECT_NEAR(tc.tp_errors[frustum3d::kScaleErr], 0.0, 1e-12);
    EXPECT_TRUE(std::isnan(tc.tp_errors[frustum3d::kOrientErr]));
    EXPECT_TRUE(std::isnan(tc.tp_errors[frustum3d::kVelErr]));
    EXPECT_TRUE(std::isnan(tc.tp_errors[frustum3d::kAttrErr]));
    // The cone's curve measured the speed error (10); the class rule, not the data, makes it NaN.
    EXPECT_NEAR(tc.curves[2].errors[frustum3d::kVelErr][50], 10.0, 1e-12);
    const auto& b = ClassOf(result, "barrier");
    EXPECT_NEAR(b.tp_errors[frustum3d::kOrientErr], 0.2, 1e-9);  // period pi
    EXPECT_TRUE(std::isnan(b.tp_errors[frustum3d::kVelErr]));
    EXPECT_TRUE(std::isnan(b.tp_errors[frustum3d::kAttrErr]));
    // Barrier GT has no attribute: the curve alone would say 1 (cummean of all NaN), which would
    // enter mAAE; the class rule makes it NaN instead.
    EXPECT_EQ(b.curves[2].errors[frustum3d::kAttrErr][50], 1.0);
    // Absent classes: 1 each (7 with all five metrics).
    EXPECT_NEAR(result.mean_ap, 0.3, 1e-12);
    // mATE (0 + 0.3 + 0 + 7) / 10; mASE 7 / 10; mAOE (0 + 0.2 + 7) / 9 (cone NaN);
    // mAVE (0.5 + 7) / 8 and mAAE (0 + 7) / 8 (cone and barrier NaN).
    EXPECT_NEAR(result.tp_errors[frustum3d::kTransErr], 0.73, 1e-9);
    EXPECT_NEAR(result.tp_errors[frustum3d::kScaleErr], 0.7, 1e-9);
    EXPECT_NEAR(result.tp_errors[frustum3d::kOrientErr], 0.8, 1e-9);
    EXPECT_NEAR(result.tp_errors[frustum3d::kVelErr], 0.9375, 1e-12);
    EXPECT_NEAR(result.tp_errors[frustum3d::kAttrErr], 0.875, 1e-12);
    // NDS = (5 * 0.3 + 0.27 + 0.3 + 0.2 + 0.0625 + 0.125) / 10 = 0.24575.
    EXPECT_NEAR(result.nd_score, 0.24575, 1e-9);
    // The summary JSON writes the NaN as null.
    const auto json = nlohmann::json::parse(frustum3d::NuScenesSummaryJson(result));
    EXPECT_TRUE(json["label_tp_errors"]["barrier"]["vel_err"].is_null());
    EXPECT_TRUE(json["label_tp_errors"]["traffic_cone"]["attr_err"].is_null());
    EXPECT_NEAR(json["tp_errors"]["vel_err"].get<double>(), 0.9375, 1e-12);
}

TEST(NuScenesVelocityAttribute, NdsByHandWithVelocityAttributesAndAFalsePositive) {
    // Two cars, matched exactly: score 0.9 with speed error 1 and the right attribute, score 0.6
    // with speed error 3 and the wrong attribute; a false positive far away at 0.3.
    const BoxesBySample gt = {
        {"s1",
         {Box("s1", 0, 0), WithAttribute(WithVelocity(Box("s1", 10, 0), 2, 0), "vehicle.moving")}}};
    const BoxesBySample pred = {{"s1",
                                 {WithVelocity(Box("s1", 0, 0, 0.9), 1, 0),
                                  WithVelocity(Box("s1", 10, 0, 0.6), 2, 3),  // vehicle.parked
                                  Box("s1", 30, 0, 0.3)}}};
    const NuScenesDetectionResult result = Evaluate(gt, pred);
    const auto& car = ClassOf(result, "car");
    // AP (all thresholds): precision 1 below recall 1 and 2/3 at recall 1 (the last of the
    // points at recall 1): (89 * 0.9 + (2/3 - 0.1)) / 90 / 0.9.
    const double ap = (89 * 0.9 + (2.0 / 3.0 - 0.1)) / 90.0 / 0.9;
    for (double a : car.ap) EXPECT_NEAR(a, ap, 1e-9);
    // The false positive only moves the confidence at recall 1 to 0.3, below the last match's
    // 0.6: the error there is the last cumulative mean, as without it.
    const double ave = 115.5 / 90.0, aae = 12.75 / 90.0;  // the two-match pattern
    EXPECT_NEAR(car.tp_errors[frustum3d::kVelErr], ave, 1e-9);
    EXPECT_NEAR(car.tp_errors[frustum3d::kAttrErr], aae, 1e-9);
    EXPECT_EQ(car.tp_errors[frustum3d::kTransErr], 0.0);
    EXPECT_EQ(car.tp_errors[frustum3d::kScaleErr], 0.0);
    EXPECT_EQ(car.tp_errors[frustum3d::kOrientErr], 0.0);

    const double map = ap / 10.0;
    const double mate = 0.9, mase = 0.9, maoe = 8.0 / 9.0;
    const double mave = (ave + 7.0) / 8.0;  // about 1.035 > 1: score max(0, 1 - 1.035) = 0
    const double maae = (aae + 7.0) / 8.0;
    EXPECT_NEAR(result.mean_ap, map, 1e-9);
    EXPECT_NEAR(result.tp_errors[frustum3d::kVelErr], mave, 1e-9);
    EXPECT_GT(result.tp_errors[frustum3d::kVelErr], 1.0);
    EXPECT_EQ(result.tp_scores[frustum3d::kVelErr], 0.0);
    EXPECT_NEAR(result.tp_errors[frustum3d::kAttrErr], maae, 1e-9);
    EXPECT_NEAR(result.tp_scores[frustum3d::kAttrErr], 1.0 - maae, 1e-9);
    const double nds = (5.0 * map + (1 - mate) + (1 - mase) + (1 - maoe) + 0.0 + (1 - maae)) / 10.0;
    EXPECT_NEAR(result.nd_score, nds, 1e-9);
    // Without the clip the velocity term would pull NDS down by (mave - 1) / 10.
    EXPECT_GT(result.nd_score, nds - (mave - 1.0) / 10.0 + 1e-4);
}
