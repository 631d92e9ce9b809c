// The nuScenes detection evaluation: cases computed by hand, the scenarios of the devkit's own unit
// tests (nuscenes-devkit python-sdk/nuscenes/eval/detection/tests/test_algo.py, TestAPSimple,
// TestTPSimple, test_calc_ap, test_calc_tp) with their stated expected values, the filters, the
// summary outputs, and ground truth submitted as predictions on real data (PandaSet 002 in the
// nuScenes schema).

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

#include "frustum3d/core/transform.hpp"
#include "frustum3d/datasets/detection_classes.hpp"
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
        for (double ap : c.ap) EXPECT_EQ(ap, 1.0) << name;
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
        const std::string s = "s" + std::to_string(i);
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
    EXPECT_EQ(shift.ap, (std::vector<double>{0.0, 1.0, 1.0, 1.0}));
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
    for (double e : ClassOf(Evaluate(gt, pred), "car").tp_errors) EXPECT_EQ(e, 1.0);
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
    EXPECT_EQ(json["label_aps"]["car"]["0.5"].get<double>(), 1.0);
    EXPECT_EQ(json["label_aps"]["car"]["4.0"].get<double>(), 1.0);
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
        for (double ap : c.ap) EXPECT_EQ(ap, 1.0) << c.name;
        EXPECT_EQ(c.tp_errors[frustum3d::kTransErr], 0.0) << c.name;
        EXPECT_NEAR(c.tp_errors[frustum3d::kScaleErr], 0.0, 1e-12) << c.name;
        EXPECT_NEAR(c.tp_errors[frustum3d::kOrientErr], 0.0, 1e-12) << c.name;
        if (c.name != "traffic_cone") {
            EXPECT_NEAR(c.tp_errors[frustum3d::kVelErr], 0.0, 1e-12) << c.name;
            EXPECT_EQ(c.tp_errors[frustum3d::kAttrErr], 0.0) << c.name;
        }
    }
    EXPECT_NEAR(result.mean_ap, double(present.size()) / 10.0, kExact);
}
