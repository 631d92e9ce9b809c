// KITTI object evaluation: the devkit's rules on hand-computed cases (ignored ground truth and
// detections, DontCare regions, thresholds, R11 vs R40, AOS), the camera-frame IoUs against
// hand values, the devkit's polygons and the project's LiDAR-frame Box3D, the folder reader and
// reports, and ground truth evaluated as detections on the 12 real frames in ../shared/data/kitti.
//
// Labels beside unit (tests/CMakeLists.txt; gtest patterns, ':' between):
// ctest-label real-data: KittiEvalReports.JsonAndTableCarryEveryNumber:KittiEvalReal.*

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "frustum3d/core/geometry/box3d.hpp"
#include "frustum3d/datasets/kitti.hpp"
#include "frustum3d/eval/kitti_eval.hpp"
#include "frustum3d/io/errors.hpp"
#include "io_support.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;
using Frames = std::vector<std::vector<KittiLabel>>;

constexpr KittiDifficulty kEasy = KittiDifficulty::kEasy;
constexpr KittiDifficulty kModerate = KittiDifficulty::kModerate;
constexpr KittiDifficulty kHard = KittiDifficulty::kHard;
constexpr KittiInterpolation kR11 = KittiInterpolation::kR11;
constexpr KittiInterpolation kR40 = KittiInterpolation::kR40;
constexpr KittiMetric kAllMetrics[] = {KittiMetric::kBbox, KittiMetric::kBev, KittiMetric::k3d,
                                       KittiMetric::kAos};
constexpr KittiDifficulty kAllDifficulties[] = {kEasy, kModerate, kHard};

KittiLabel MakeLabel(const std::string& type, const Box2D& bbox, const Eigen::Vector3d& location,
                     double l, double w, double h, double ry = 0.0) {
    KittiLabel label;
    label.type = type;
    label.bbox = bbox;
    label.location = location;
    label.l = l;
    label.w = w;
    label.h = h;
    label.rotation_y = ry;
    // alpha = ry - atan2(x, z), the observation angle the labels carry.
    label.alpha = ry - std::atan2(location.x(), location.z());
    return label;
}

// An easy car (50 px high, not occluded or truncated), valid on every difficulty.
KittiLabel EasyCar(double x = -5.0) {
    return MakeLabel("Car", {100, 150, 200, 200}, {x, 1.6, 20.0}, 4.0, 1.8, 1.5, 0.3);
}

KittiLabel Scored(KittiLabel label, double score) {
    label.score = score;
    return label;
}

// `n` frames with one easy car each, and the cars detected with score 1.
void PerfectCars(int n, Frames* gt, Frames* det) {
    gt->assign(size_t(n), {EasyCar()});
    det->assign(size_t(n), {Scored(EasyCar(), 1.0)});
}

void ExpectAllAp(const KittiEvalResult& result, const std::string& cls, KittiMetric metric,
                 double expected, const char* why) {
    for (KittiDifficulty d : kAllDifficulties) {
        EXPECT_NEAR(result.Ap(cls, metric, d, kR11), expected, 1e-9)
            << why << ": " << cls << " " << kKittiMetricNames[size_t(metric)] << " R11 "
            << kKittiDifficultyNames[size_t(d)];
        EXPECT_NEAR(result.Ap(cls, metric, d, kR40), expected, 1e-9)
            << why << ": " << cls << " " << kKittiMetricNames[size_t(metric)] << " R40 "
            << kKittiDifficultyNames[size_t(d)];
    }
}

// ---------------------------------------------------------------------------- perfect / caps

TEST(KittiEval, PerfectDetectionsGiveApHundredForEveryClassMetricAndDifficulty) {
    Frames gt, det;
    for (int f = 0; f < 45; ++f) {
        std::vector<KittiLabel> frame = {
            EasyCar(),
            MakeLabel("Pedestrian", {300, 150, 330, 200}, {0.0, 1.6, 20.0}, 0.8, 0.6, 1.7),
            MakeLabel("Cyclist", {500, 150, 560, 200}, {5.0, 1.6, 20.0}, 1.8, 0.6, 1.7, 1.2)};
        gt.push_back(frame);
        std::vector<KittiLabel> scored;
        for (size_t i = 0; i < frame.size(); ++i) {
            scored.push_back(Scored(frame[i], 0.5 + 0.01 * double(f) + 0.001 * double(i)));
        }
        det.push_back(scored);
    }
    const KittiEvalResult result = EvaluateKitti(gt, det);
    ASSERT_EQ(result.classes.size(), 3u);
    EXPECT_TRUE(result.aos_computed);
    EXPECT_EQ(result.num_frames, 45);
    for (const char* cls : {"Car", "Pedestrian", "Cyclist"}) {
        for (KittiMetric metric : kAllMetrics) ExpectAllAp(result, cls, metric, 100.0, "perfect");
    }
    EXPECT_EQ(result.classes[0].num_gt, (std::array<int, 3>{45, 45, 45}));
    const KittiPrCurve& curve = result.classes[0].curves[0][1];
    EXPECT_EQ(curve.thresholds.size(), 41u);
    EXPECT_EQ(curve.precision.size(), 41u);
    EXPECT_DOUBLE_EQ(curve.recall.back(), 1.0);
    EXPECT_EQ(curve.tp.back(), 45);
    EXPECT_EQ(curve.fp.back(), 0);
    // Case-insensitive class lookup, as the devkit compares names.
    EXPECT_DOUBLE_EQ(result.Ap("car", KittiMetric::k3d, kHard, kR40), 100.0);
}

// AP of one class and metric on every difficulty, R11 and R40 separately.
void ExpectAp(const KittiEvalResult& result, const std::string& cls, KittiMetric metric, double r11,
              double r40, const char* why) {
    for (KittiDifficulty d : kAllDifficulties) {
        EXPECT_NEAR(result.Ap(cls, metric, d, kR11), r11, 1e-9)
            << why << ": " << kKittiMetricNames[size_t(metric)] << " "
            << kKittiDifficultyNames[size_t(d)];
        EXPECT_NEAR(result.Ap(cls, metric, d, kR40), r40, 1e-9)
            << why << ": " << kKittiMetricNames[size_t(metric)] << " "
            << kKittiDifficultyNames[size_t(d)];
    }
}

TEST(KittiEval, FewerThan41ObjectsCapTheApOfPerfectDetections) {
    // getThresholds keeps one threshold per true positive while the recall step 1/n is larger
    // than the sample step 1/40, so n perfect detections fill samples 0 .. n-1 of the 41 and the
    // rest stay 0: R40 = (n - 1) / 40, R11 = (samples 0, 4, .. below n) / 11.
    Frames gt, det;
    PerfectCars(2, &gt, &det);
    KittiEvalResult result = EvaluateKitti(gt, det);
    for (KittiMetric metric : kAllMetrics) {
        ExpectAp(result, "Car", metric, 100.0 / 11.0, 2.5, "2 objects");
    }
    EXPECT_EQ(result.classes[0].curves[0][0].thresholds.size(), 2u);

    PerfectCars(6, &gt, &det);  // the 6 easy cars of the real frames
    result = EvaluateKitti(gt, det);
    ExpectAp(result, "Car", KittiMetric::kBbox, 200.0 / 11.0, 12.5, "6 objects");

    PerfectCars(40, &gt, &det);
    result = EvaluateKitti(gt, det);
    ExpectAp(result, "Car", KittiMetric::k3d, 1000.0 / 11.0, 97.5, "40 objects");

    PerfectCars(41, &gt, &det);
    result = EvaluateKitti(gt, det);
    ExpectAp(result, "Car", KittiMetric::k3d, 100.0, 100.0, "41 objects");
}

TEST(KittiEval, ClassesWithoutValidGroundTruthHaveNoAp) {
    Frames gt, det;
    PerfectCars(45, &gt, &det);
    det[0].push_back(
        Scored(MakeLabel("Pedestrian", {300, 150, 330, 200}, {0, 1.6, 20}, 0.8, 0.6, 1.7), 1.0));
    const KittiEvalResult result = EvaluateKitti(gt, det);
    // The devkit prints 0 here; there is nothing to recall, so we say so.
    for (KittiDifficulty d : kAllDifficulties) {
        EXPECT_TRUE(std::isnan(result.Ap("Pedestrian", KittiMetric::kBbox, d, kR40)));
        EXPECT_TRUE(std::isnan(result.Ap("Cyclist", KittiMetric::kAos, d, kR11)));
    }
    EXPECT_EQ(result.classes[1].num_gt, (std::array<int, 3>{0, 0, 0}));
    EXPECT_THROW(result.Ap("Van", KittiMetric::kBbox, kEasy, kR40), std::invalid_argument);
    EXPECT_THROW(result.Ap("Car", KittiMetric::kBbox, KittiDifficulty::kNone, kR40),
                 std::invalid_argument);
}

// ---------------------------------------------------------------- false positives and misses

// A car far from the ground-truth cars, in the image and in 3D.
KittiLabel StrayCar(double score) {
    return Scored(MakeLabel("Car", {900, 150, 1000, 200}, {12.0, 1.6, 40.0}, 4.0, 1.8, 1.5), score);
}

TEST(KittiEval, FalsePositiveWithTheHighestScoreCostsPrecisionAtEverySample) {
    Frames gt, det;
    PerfectCars(45, &gt, &det);
    det[7].push_back(StrayCar(2.0));
    KittiEvalResult result = EvaluateKitti(gt, det);
    // Counted at every threshold: precision 45/46 at the last one, and max over later samples
    // spreads that value to all 41.
    for (KittiMetric metric : kAllMetrics) {
        ExpectAp(result, "Car", metric, 100.0 * 45 / 46, 100.0 * 45 / 46, "top FP");
    }
    EXPECT_EQ(result.classes[0].curves[0][0].fp.back(), 1);

    // Thresholds come from true positives only: an FP below the lowest TP score never counts.
    det[7].back().score = 0.1;
    result = EvaluateKitti(gt, det);
    for (KittiMetric metric : kAllMetrics) {
        ExpectAp(result, "Car", metric, 100.0, 100.0, "FP below every threshold");
    }
}

TEST(KittiEval, MissesAndR11VersusR40ByHand) {
    // 80 cars, the first 40 found with distinct scores. With n = 80 getThresholds keeps TP 0 and
    // every odd TP (recall 2k/80 = k/40): the 40 found give 21 thresholds with precision 1, so
    // samples 0..20 are 1 and 21..40 are 0.
    Frames gt(80, {EasyCar()}), det(80);
    for (int k = 0; k < 40; ++k) det[size_t(k)] = {Scored(EasyCar(), 1.0 - k / 1000.0)};
    KittiEvalResult result = EvaluateKitti(gt, det);
    // R40: samples 1..20 -> 20/40; R11: samples 0, 4, .., 20 -> 6/11.
    for (KittiMetric metric : kAllMetrics) {
        ExpectAp(result, "Car", metric, 600.0 / 11.0, 50.0, "half missed");
    }
    const KittiPrCurve& curve = result.classes[0].curves[2][1];
    EXPECT_EQ(curve.thresholds.size(), 21u);
    EXPECT_DOUBLE_EQ(curve.recall.back(), 0.5);
    EXPECT_EQ(curve.fn.back(), 40);
    EXPECT_DOUBLE_EQ(curve.precision[20], 1.0);
    EXPECT_DOUBLE_EQ(curve.precision[21], 0.0);

    // All 80 found, plus one FP scored between TP 39 and TP 40. Sample k >= 1 sits at TP 2k - 1
    // (2k TPs); the FP counts from TP 40 on, i.e. samples k >= 21 with precision 2k / (2k + 1),
    // whose maximum over later samples is 80/81. Samples 0..20 keep precision 1.
    for (int k = 40; k < 80; ++k) det[size_t(k)] = {Scored(EasyCar(), 1.0 - k / 1000.0)};
    det[3].push_back(StrayCar(0.9605));
    result = EvaluateKitti(gt, det);
    const double r40 = (20.0 + 20.0 * 80.0 / 81.0) / 40.0 * 100.0;  // 99.3827
    const double r11 = (6.0 + 5.0 * 80.0 / 81.0) / 11.0 * 100.0;    // 99.4388
    for (KittiMetric metric : kAllMetrics) ExpectAp(result, "Car", metric, r11, r40, "mid FP");
    const KittiPrCurve& mid = result.classes[0].curves[0][0];
    ASSERT_EQ(mid.thresholds.size(), 41u);
    EXPECT_EQ(mid.tp[20], 40);
    EXPECT_EQ(mid.fp[20], 0);
    EXPECT_EQ(mid.tp[21], 42);
    EXPECT_EQ(mid.fp[21], 1);
}

// ---------------------------------------------------------------- ignored boxes and regions

TEST(KittiEval, DetectionInsideADontCareRegionIsIgnoredForBboxOnly) {
    Frames gt, det;
    PerfectCars(45, &gt, &det);
    KittiLabel region =
        MakeLabel("DontCare", {600, 150, 700, 250}, {-1000, -1000, -1000}, -1, -1, -1, -10);
    region.alpha = -10;
    region.truncation = -1;
    region.occlusion = -1;
    gt[0].push_back(region);
    // Inside the region (intersection / detection area = 1), far from every car in 3D.
    det[0].push_back(
        Scored(MakeLabel("Car", {610, 160, 690, 240}, {12, 1.6, 40}, 4.0, 1.8, 1.5), 2.0));
    KittiEvalResult result = EvaluateKitti(gt, det);
    ExpectAp(result, "Car", KittiMetric::kBbox, 100.0, 100.0, "on DontCare");
    ExpectAp(result, "Car", KittiMetric::kAos, 100.0, 100.0, "on DontCare");
    // The devkit's BEV / 3D overlap with a DontCare label (no 3D box) is 0: an FP there.
    ExpectAp(result, "Car", KittiMetric::kBev, 100.0 * 45 / 46, 100.0 * 45 / 46, "BEV");
    ExpectAp(result, "Car", KittiMetric::k3d, 100.0 * 45 / 46, 100.0 * 45 / 46, "3D");

    // Normalised by the detection's area: a detection covering the whole region but 6 times
    // larger overlaps it by 1/6 and stays a false positive.
    det[0].back().bbox = {500, 100, 800, 300};
    result = EvaluateKitti(gt, det);
    ExpectAp(result, "Car", KittiMetric::kBbox, 100.0 * 45 / 46, 100.0 * 45 / 46, "covers");
}

TEST(KittiEval, VanDetectedAsCarIsIgnoredNotAFalsePositive) {
    Frames gt, det;
    PerfectCars(45, &gt, &det);
    const KittiLabel van =
        MakeLabel("Van", {700, 150, 800, 220}, {10, 1.6, 30}, 5.0, 2.0, 2.2, -0.4);
    gt[0].push_back(van);
    // An undetected Van is no miss either.
    KittiEvalResult result = EvaluateKitti(gt, det);
    for (KittiMetric metric : kAllMetrics) ExpectAp(result, "Car", metric, 100, 100, "Van missed");

    KittiLabel as_car = Scored(van, 2.0);
    as_car.type = "Car";
    det[0].push_back(as_car);
    result = EvaluateKitti(gt, det);
    for (KittiMetric metric : kAllMetrics) ExpectAp(result, "Car", metric, 100, 100, "Van as Car");

    // A Truck is not a neighbouring class of Car: the same detection is a false positive.
    gt[0].back().type = "Truck";
    result = EvaluateKitti(gt, det);
    for (KittiMetric metric : kAllMetrics) {
        ExpectAp(result, "Car", metric, 100.0 * 45 / 46, 100.0 * 45 / 46, "Truck as Car");
    }
}

TEST(KittiEval, GroundTruthBeyondTheDifficultyIsIgnored) {
    Frames gt, det;
    PerfectCars(45, &gt, &det);
    // Occlusion 1: ignored on easy, valid on moderate and hard.
    KittiLabel occluded = MakeLabel("Car", {700, 150, 800, 220}, {10, 1.6, 30}, 4.0, 1.8, 1.5, 0.2);
    occluded.occlusion = 1;
    gt[0].push_back(occluded);
    det[0].push_back(Scored(occluded, 2.0));
    KittiEvalResult result = EvaluateKitti(gt, det);
    EXPECT_EQ(result.classes[0].num_gt, (std::array<int, 3>{45, 46, 46}));
    for (KittiMetric metric : kAllMetrics) ExpectAp(result, "Car", metric, 100, 100, "detected");

    // Undetected: a miss where it is valid (recall 45/46 reaches sample 39 of 40 only), nothing
    // on easy.
    det[0].pop_back();
    result = EvaluateKitti(gt, det);
    EXPECT_DOUBLE_EQ(result.Ap("Car", KittiMetric::kBbox, kEasy, kR40), 100.0);
    EXPECT_LT(result.Ap("Car", KittiMetric::kBbox, kModerate, kR40), 100.0);
    EXPECT_EQ(result.classes[0].curves[0][1].fn.back(), 1);
    EXPECT_EQ(result.classes[0].curves[0][0].fn.back(), 0);
}

TEST(KittiEval, DetectionBelowTheMinimumHeightIsIgnored) {
    Frames gt, det;
    PerfectCars(45, &gt, &det);
    // 30 px high: below easy's 40 px (ignored), above moderate's and hard's 25 px (an FP).
    det[0].push_back(
        Scored(MakeLabel("Car", {900, 150, 1000, 180}, {12, 1.6, 40}, 4.0, 1.8, 1.5), 2.0));
    const KittiEvalResult result = EvaluateKitti(gt, det);
    for (KittiMetric metric : kAllMetrics) {
        EXPECT_DOUBLE_EQ(result.Ap("Car", metric, kEasy, kR40), 100.0);
        EXPECT_DOUBLE_EQ(result.Ap("Car", metric, kEasy, kR11), 100.0);
        EXPECT_NEAR(result.Ap("Car", metric, kModerate, kR40), 100.0 * 45 / 46, 1e-9);
        EXPECT_NEAR(result.Ap("Car", metric, kHard, kR11), 100.0 * 45 / 46, 1e-9);
    }
}

TEST(KittiEval, LowDetectionOfAnotherClassAbsorbsAGroundTruthBoxAsInTheDevkit) {
    // cleanData tests the height before the class: a low Pedestrian detection is "ignored", not
    // "other class", when Car is evaluated, so it may take a car's ground truth (neither TP nor
    // FN in the counts). Odd, but the devkit's and its Python port's rule.
    Frames gt, det;
    PerfectCars(45, &gt, &det);
    const KittiLabel car = MakeLabel("Car", {700, 150, 800, 195}, {10, 1.6, 30}, 4.0, 1.8, 1.5);
    gt[0].push_back(car);  // 45 px: valid on easy
    KittiLabel low = Scored(car, 1.0);
    low.type = "Pedestrian";
    low.bbox.y2 = 189;  // 39 px, IoU 39/45 with the car
    det[0].push_back(low);
    const KittiEvalResult result = EvaluateKitti(gt, det);
    EXPECT_EQ(result.classes[0].num_gt[0], 46);
    const KittiPrCurve& easy = result.classes[0].curves[0][0];
    EXPECT_EQ(easy.tp.back(), 45);
    EXPECT_EQ(easy.fn.back(), 0);
    EXPECT_DOUBLE_EQ(easy.recall.back(), 1.0);
    // On moderate (25 px) the Pedestrian detection is of another class: the car is a miss.
    const KittiPrCurve& moderate = result.classes[0].curves[0][1];
    EXPECT_EQ(moderate.fn.back(), 1);
    EXPECT_DOUBLE_EQ(moderate.recall.back(), 45.0 / 46.0);
    // getThresholds still divides by all 46 valid objects: 45 true positives reach sample 39 of
    // 40 either way, so the AP is the same, R40 39/40.
    EXPECT_DOUBLE_EQ(result.Ap("Car", KittiMetric::kBbox, kEasy, kR40), 97.5);
    EXPECT_DOUBLE_EQ(result.Ap("Car", KittiMetric::kBbox, kModerate, kR40), 97.5);
}

// ------------------------------------------------------------------------------------- AOS

TEST(KittiEval, OrientationFlippedByPiGivesZeroSimilarity) {
    Frames gt, det;
    PerfectCars(45, &gt, &det);
    det[0][0].alpha += kPi;
    KittiEvalResult result = EvaluateKitti(gt, det);
    // (1 + cos pi) / 2 = 0 for that match: similarity 44 over 45 positives at every threshold.
    ExpectAp(result, "Car", KittiMetric::kAos, 100.0 * 44 / 45, 100.0 * 44 / 45, "one flipped");
    ExpectAp(result, "Car", KittiMetric::kBbox, 100.0, 100.0, "boxes unchanged");
    ExpectAp(result, "Car", KittiMetric::k3d, 100.0, 100.0, "boxes unchanged");

    for (auto& frame : det) frame[0].alpha += kPi;
    det[0][0].alpha -= kPi;  // the first one was flipped already
    result = EvaluateKitti(gt, det);
    ExpectAp(result, "Car", KittiMetric::kAos, 0.0, 0.0, "all flipped");

    // A half turn of pi/2 gives (1 + 0) / 2.
    for (auto& frame : det) frame[0].alpha = gt[0][0].alpha + 0.5 * kPi;
    result = EvaluateKitti(gt, det);
    ExpectAp(result, "Car", KittiMetric::kAos, 50.0, 50.0, "quarter turn");
}

TEST(KittiEval, AlphaMinusTenTurnsAosOff) {
    Frames gt, det;
    PerfectCars(45, &gt, &det);
    det[3][0].alpha = -10;  // the devkit's "no orientation"
    const KittiEvalResult result = EvaluateKitti(gt, det);
    EXPECT_FALSE(result.aos_computed);
    EXPECT_TRUE(std::isnan(result.Ap("Car", KittiMetric::kAos, kEasy, kR40)));
    EXPECT_TRUE(result.classes[0].curves[3][0].precision.empty());
    EXPECT_DOUBLE_EQ(result.Ap("Car", KittiMetric::kBbox, kEasy, kR40), 100.0);
    EXPECT_EQ(FormatKittiEvalTable(result).find("aos"), std::string::npos);
}

// ------------------------------------------------------------------------------ thresholds

TEST(KittiEval, LooseOverlapsAcceptWhatTheDefaultsReject) {
    Frames gt, det;
    PerfectCars(45, &gt, &det);
    // Every detection moved 1 m along its heading (cos ry, 0, -sin ry): BEV and 3D IoU
    // (4 - 1) / (4 + 1) = 0.6, between the strict 0.7 and the loose 0.5.
    for (auto& frame : det) {
        const double ry = frame[0].rotation_y;
        frame[0].location += Eigen::Vector3d(std::cos(ry), 0.0, -std::sin(ry));
    }
    const double bev = KittiBevIou(gt[0][0], det[0][0]);
    EXPECT_NEAR(bev, 0.6, 1e-12);
    EXPECT_NEAR(Kitti3dIou(gt[0][0], det[0][0]), 0.6, 1e-12);
    const KittiEvalResult strict = EvaluateKitti(gt, det);
    const KittiEvalResult loose = EvaluateKitti(gt, det, KittiEvalConfig::Loose());
    EXPECT_DOUBLE_EQ(strict.Ap("Car", KittiMetric::kBev, kModerate, kR40), 0.0);
    EXPECT_DOUBLE_EQ(loose.Ap("Car", KittiMetric::kBev, kModerate, kR40), 100.0);
    EXPECT_DOUBLE_EQ(strict.Ap("Car", KittiMetric::k3d, kHard, kR11), 0.0);
    EXPECT_DOUBLE_EQ(loose.Ap("Car", KittiMetric::k3d, kHard, kR11), 100.0);
    EXPECT_DOUBLE_EQ(strict.Ap("Car", KittiMetric::kBbox, kModerate, kR40), 100.0);
    EXPECT_EQ(loose.classes[0].spec.min_overlap, (std::array<double, 3>{0.7, 0.5, 0.5}));
    EXPECT_EQ(loose.classes[1].spec.min_overlap, (std::array<double, 3>{0.5, 0.25, 0.25}));
    EXPECT_EQ(loose.classes[2].spec.min_overlap, (std::array<double, 3>{0.5, 0.25, 0.25}));
}

TEST(KittiEval, RejectsUnusableInput) {
    Frames gt, det;
    PerfectCars(3, &gt, &det);
    Frames fewer(det.begin(), det.end() - 1);
    EXPECT_THROW(EvaluateKitti(gt, fewer), std::invalid_argument);
    Frames unscored = det;
    unscored[1][0].score.reset();
    try {
        EvaluateKitti(gt, unscored);
        ADD_FAILURE() << "no error for a detection without a score";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("frame 1 detection 0 has no score"), std::string::npos)
            << e.what();
    }
    Frames nan_score = det;
    nan_score[0][0].score = std::nan("");
    EXPECT_THROW(EvaluateKitti(gt, nan_score), std::invalid_argument);
    Frames nan_gt = gt;
    nan_gt[2][0].location.z() = INFINITY;
    EXPECT_THROW(EvaluateKitti(nan_gt, det), std::invalid_argument);

    KittiEvalConfig config;
    config.classes.clear();
    EXPECT_THROW(EvaluateKitti(gt, det, config), std::invalid_argument);
    config = {};
    config.classes.push_back({"car", {}, {0.7, 0.7, 0.7}});
    EXPECT_THROW(EvaluateKitti(gt, det, config), std::invalid_argument);
    config = {};
    config.classes[0].name = "DontCare";
    EXPECT_THROW(EvaluateKitti(gt, det, config), std::invalid_argument);
    config = {};
    config.classes[1].min_overlap[2] = 1.5;
    EXPECT_THROW(EvaluateKitti(gt, det, config), std::invalid_argument);

    // No frames at all is a valid, empty evaluation.
    const KittiEvalResult empty = EvaluateKitti({}, {});
    EXPECT_TRUE(std::isnan(empty.Ap("Car", KittiMetric::kBbox, kEasy, kR11)));
}

// -------------------------------------------------------------------------------- geometry

TEST(KittiEvalGeometry, ImageOverlapIsIouOrAreaOfTheFirstBox) {
    const Box2D a{0, 0, 10, 10}, b{5, 0, 15, 10};
    EXPECT_DOUBLE_EQ(KittiImageOverlap(a, b), 50.0 / 150.0);
    EXPECT_DOUBLE_EQ(KittiImageOverlap(a, b, true), 0.5);
    const Box2D big{-10, -10, 20, 20};
    EXPECT_DOUBLE_EQ(KittiImageOverlap(big, a, true), 100.0 / 900.0);
    EXPECT_DOUBLE_EQ(KittiImageOverlap(a, big, true), 1.0);
    EXPECT_DOUBLE_EQ(KittiImageOverlap(a, Box2D{10, 0, 20, 10}), 0.0);  // touching edges
}

TEST(KittiEvalGeometry, CameraFrameIousByHand) {
    // 4 x 1.8 m boxes, bottoms at camera y = 2 and h = 1.5, i.e. spanning y in [0.5, 2].
    const KittiLabel a = MakeLabel("Car", {}, {0, 2.0, 20}, 4.0, 2.0, 1.5, 0.0);
    KittiLabel b = a;
    EXPECT_NEAR(KittiBevIou(a, b), 1.0, 1e-12);
    EXPECT_NEAR(Kitti3dIou(a, b), 1.0, 1e-12);
    // ry = 0 puts the length along camera x: 1 m along x leaves 3 x 2 of 4 x 2.
    b.location.x() = 1.0;
    EXPECT_NEAR(KittiBevIou(a, b), 6.0 / 10.0, 1e-12);
    // ... and along z only 4 x 1.
    b.location = {0, 2.0, 21.0};
    EXPECT_NEAR(KittiBevIou(a, b), 4.0 / 12.0, 1e-12);
    // Crossed at ry = pi/2: 2 x 2 of 8 + 8 - 4.
    b.location = a.location;
    b.rotation_y = 0.5 * kPi;
    EXPECT_NEAR(KittiBevIou(a, b), 4.0 / 12.0, 1e-12);
    // 3D: bottom 0.5 m lower (y grows downwards) leaves 1 m of 1.5 in common: 8 / (12 + 12 - 8).
    b.rotation_y = 0.0;
    b.location.y() = 2.5;
    EXPECT_NEAR(KittiBevIou(a, b), 1.0, 1e-12);
    EXPECT_NEAR(Kitti3dIou(a, b), 8.0 / 16.0, 1e-12);
    b.location.x() = 1.0;  // and 1 m along x: 6 x 1 / (12 + 12 - 6)
    EXPECT_NEAR(Kitti3dIou(a, b), 6.0 / 18.0, 1e-12);
    b.location.y() = 3.5;  // no vertical overlap
    EXPECT_DOUBLE_EQ(Kitti3dIou(a, b), 0.0);
    EXPECT_NEAR(KittiBevIou(a, b), 0.6, 1e-12);
    // A DontCare-style box (sizes -1) overlaps nothing.
    b = a;
    b.w = b.l = b.h = -1;
    EXPECT_DOUBLE_EQ(KittiBevIou(a, b), 0.0);
    EXPECT_DOUBLE_EQ(Kitti3dIou(a, b), 0.0);
}

TEST(KittiEvalGeometry, CameraBoxKeepsTheLabelsFrontBottomAndSize) {
    KittiLabel label = MakeLabel("Car", {}, {2.0, 1.7, 15.0}, 4.2, 1.7, 1.5, 0.7);
    const Box3D box = KittiLabelToCameraBox(label);
    const auto corners = BoxCorners(box);
    // The front bottom edge's middle (corners 0 and 3) is location + l/2 (cos ry, 0, -sin ry)
    // in the camera, i.e. (z, -x, -y) here.
    const Eigen::Vector3d front_cam =
        label.location +
        0.5 * label.l *
            Eigen::Vector3d(std::cos(label.rotation_y), 0.0, -std::sin(label.rotation_y));
    const Eigen::Vector3d front = 0.5 * (corners[0] + corners[3]);
    EXPECT_TRUE(
        front.isApprox(Eigen::Vector3d(front_cam.z(), -front_cam.x(), -front_cam.y()), 1e-12))
        << front.transpose();
    EXPECT_NEAR(box.Bottom(), -label.location.y(), 1e-12);
    EXPECT_NEAR(box.Top(), -label.location.y() + label.h, 1e-12);
    EXPECT_NEAR(box.Volume(), 4.2 * 1.7 * 1.5, 1e-12);
}

// The devkit's polygon for (ry, l, w, x, z): corners (+-l/2, +-w/2) turned by
// [[cos, sin], [-sin, cos]] and moved to (x, z), made counter-clockwise for the clipper.
std::vector<Eigen::Vector2d> DevkitPolygon(const KittiLabel& g) {
    const double c = std::cos(g.rotation_y), s = std::sin(g.rotation_y);
    const double dx[4] = {g.l / 2, g.l / 2, -g.l / 2, -g.l / 2};
    const double dz[4] = {g.w / 2, -g.w / 2, -g.w / 2, g.w / 2};
    std::vector<Eigen::Vector2d> polygon;
    for (int i = 0; i < 4; ++i) {
        polygon.emplace_back(c * dx[i] + s * dz[i] + g.location.x(),
                             -s * dx[i] + c * dz[i] + g.location.z());
    }
    if (PolygonArea(polygon) < 0.0) std::reverse(polygon.begin(), polygon.end());
    return polygon;
}

TEST(KittiEvalGeometry, MatchesTheDevkitPolygonsAndTheProjectsLidarBoxes) {
    std::mt19937 rng(20240611);
    std::uniform_real_distribution<double> offset(-2.0, 2.0), angle(-kPi, kPi), size(0.5, 5.0),
        height(-0.8, 0.8);
    // An axis-aligned velodyne -> camera calib ((x, y, z)_cam = (-y, -z, x)_velo + t) and a real,
    // slightly tilted one (KITTI training 000000).
    KittiCalib aligned;
    aligned.Tr_velo_to_cam << 0, -1, 0, 0.1, 0, 0, -1, -0.2, 1, 0, 0, 0.3;
    KittiCalib tilted;
    tilted.R0_rect << 9.999128e-01, 1.009263e-02, -8.511932e-03, -1.012729e-02, 9.999406e-01,
        -4.037671e-03, 8.470675e-03, 4.123522e-03, 9.999556e-01;
    tilted.Tr_velo_to_cam << 6.927964e-03, -9.999722e-01, -2.757829e-03, -2.457729e-02,
        -1.162982e-03, 2.749836e-03, -9.999955e-01, -6.127237e-02, 9.999753e-01, 6.931141e-03,
        -1.143899e-03, -3.321029e-01;
    int overlapping = 0;
    double worst_tilted = 0.0;
    for (int trial = 0; trial < 300; ++trial) {
        const KittiLabel a =
            MakeLabel("Car", {}, {3.0, 1.6, 20.0}, size(rng), size(rng), size(rng), angle(rng));
        const KittiLabel b =
            MakeLabel("Car", {}, {3.0 + offset(rng), 1.6 + height(rng), 20.0 + offset(rng)},
                      size(rng), size(rng), size(rng), angle(rng));
        const double bev = KittiBevIou(a, b);
        const double iou3d = Kitti3dIou(a, b);
        if (bev > 0.0) ++overlapping;

        const auto inter = ClipConvexPolygon(DevkitPolygon(a), DevkitPolygon(b));
        const double inter_area = inter.size() < 3 ? 0.0 : PolygonArea(inter);
        const double devkit_bev = inter_area / (a.l * a.w + b.l * b.w - inter_area);
        const double y_overlap =
            std::max(0.0, std::min(a.location.y(), b.location.y()) -
                              std::max(a.location.y() - a.h, b.location.y() - b.h));
        const double inter_vol = inter_area * y_overlap;
        const double devkit_3d = inter_vol / (a.l * a.w * a.h + b.l * b.w * b.h - inter_vol);
        ASSERT_NEAR(bev, devkit_bev, 1e-9) << trial;
        ASSERT_NEAR(iou3d, devkit_3d, 1e-9) << trial;

        // The same boxes in the velodyne frame: exact through the aligned calib, close through
        // the tilted one (its camera y is ~0.5 degrees off the velodyne z).
        const Box3D la = KittiLabelToLidarBox(a, aligned), lb = KittiLabelToLidarBox(b, aligned);
        ASSERT_NEAR(bev, BevIou(la, lb), 1e-9) << trial;
        ASSERT_NEAR(iou3d, Iou3D(la, lb), 1e-9) << trial;
        const Box3D ta = KittiLabelToLidarBox(a, tilted), tb = KittiLabelToLidarBox(b, tilted);
        worst_tilted = std::max(worst_tilted, std::abs(iou3d - Iou3D(ta, tb)));
    }
    EXPECT_GT(overlapping, 100);  // the comparison saw real intersections
    EXPECT_LT(worst_tilted, 0.02);
}

// -------------------------------------------------------------------------- files, reports

using testing::WriteText;

using testing::DatasetErrorOf;

TEST(KittiEvalFiles, FoldersEvaluateLikeTheLabelsAndReportBadFiles) {
    const fs::path dir = testing::ScratchDir("kitti_eval_folders");
    const fs::path gt_dir = dir / "label_2", res_dir = dir / "results";
    fs::create_directories(gt_dir);
    fs::create_directories(res_dir);
    const std::string car =
        "Car 0.00 0 1.85 387.63 181.54 423.81 233.12 1.67 1.87 3.69 -16.53 "
        "2.39 58.49 1.57";
    const std::string region =
        "DontCare -1 -1 -10 503.89 169.71 590.61 190.13 -1 -1 -1 -1000 -1000 -1000 -10";
    WriteText(gt_dir / "000000.txt", car + "\n" + region + "\n");
    WriteText(gt_dir / "000001.txt", car + "\n");
    WriteText(res_dir / "000000.txt", "\n" + car + " 0.9\n");  // 000001: no result file

    const std::vector<std::string> ids = {"000000", "000001"};
    EXPECT_EQ(ListKittiLabelIds(gt_dir.string()), ids);
    const KittiEvalResult from_files = EvaluateKittiFolders(gt_dir.string(), res_dir.string(), ids);
    Frames gt = {ReadKittiLabels((gt_dir / "000000.txt").string()),
                 ReadKittiLabels((gt_dir / "000001.txt").string())};
    Frames det = {ReadKittiLabels((res_dir / "000000.txt").string()), {}};
    const KittiEvalResult from_labels = EvaluateKitti(gt, det);
    EXPECT_EQ(KittiEvalJson(from_files), KittiEvalJson(from_labels));
    EXPECT_EQ(from_files.classes[0].curves[0][1].fn.back(), 1);  // the frame without results
    EXPECT_EQ(from_files.classes[0].curves[0][1].tp.back(), 1);

    // A result line without a score, after a blank line: named with its file and line.
    WriteText(res_dir / "000001.txt", car + " 0.5\n\n" + car + "\n");
    std::string message =
        DatasetErrorOf([&] { EvaluateKittiFolders(gt_dir.string(), res_dir.string(), ids); });
    EXPECT_NE(message.find("000001.txt: line 3: detection has no score"), std::string::npos)
        << message;
    WriteText(res_dir / "000001.txt", "Car 0 0 x\n");
    message = DatasetErrorOf([&] { EvaluateKittiFolders(gt_dir.string(), res_dir.string(), ids); });
    EXPECT_NE(message.find("000001.txt: line 1:"), std::string::npos) << message;
    fs::remove(res_dir / "000001.txt");

    message = DatasetErrorOf(
        [&] { EvaluateKittiFolders(gt_dir.string(), (dir / "typo").string(), ids); });
    EXPECT_NE(message.find("result folder is missing"), std::string::npos) << message;
    message = DatasetErrorOf([&] {
        EvaluateKittiFolders(gt_dir.string(), res_dir.string(), {"000000", "000002"});
    });
    EXPECT_NE(message.find("000002.txt"), std::string::npos) << message;
    message = DatasetErrorOf([&] { ListKittiLabelIds((dir / "nowhere").string()); });
    EXPECT_NE(message.find("label folder is missing"), std::string::npos) << message;
    EXPECT_THROW(EvaluateKittiFolders(gt_dir.string(), res_dir.string(), {}),
                 std::invalid_argument);
    EXPECT_THROW(EvaluateKittiFolders(gt_dir.string(), res_dir.string(), {"000000", "000000"}),
                 std::invalid_argument);
}

TEST(KittiEvalReports, JsonAndTableCarryEveryNumber) {
    Frames gt, det;
    PerfectCars(45, &gt, &det);
    det[7].push_back(StrayCar(2.0));
    const KittiEvalResult result = EvaluateKitti(gt, det);
    const auto json = nlohmann::json::parse(KittiEvalJson(result));
    EXPECT_EQ(json["frames"], 45);
    EXPECT_EQ(json["aos_computed"], true);
    EXPECT_DOUBLE_EQ(json["classes"]["Car"]["min_overlap"]["3d"].get<double>(), 0.7);
    EXPECT_EQ(json["classes"]["Car"]["num_gt"]["moderate"], 45);
    EXPECT_EQ(json["classes"]["Cyclist"]["num_gt"]["hard"], 0);
    for (const char* section : {"R11", "R40"}) {
        for (const char* metric : {"bbox", "bev", "3d", "aos"}) {
            for (const char* difficulty : {"easy", "moderate", "hard"}) {
                EXPECT_NEAR(json[section]["Car"][metric][difficulty].get<double>(), 100.0 * 45 / 46,
                            1e-9);
                EXPECT_TRUE(json[section]["Pedestrian"][metric][difficulty].is_null());
            }
        }
    }

    const std::string table = FormatKittiEvalTable(result);
    EXPECT_NE(table.find("Car AP@0.70, 0.70, 0.70:\nbbox AP:97.8261, 97.8261, 97.8261\n"
                         "bev  AP:97.8261, 97.8261, 97.8261\n3d   AP:97.8261, 97.8261, 97.8261\n"
                         "aos  AP:97.83, 97.83, 97.83\n"),
              std::string::npos)
        << table;
    EXPECT_NE(table.find("Car AP_R40@0.70, 0.70, 0.70:\nbbox AP:97.8261"), std::string::npos);
    EXPECT_NE(table.find("Pedestrian AP@0.50, 0.50, 0.50:\nbbox AP:n/a, n/a, n/a"),
              std::string::npos);
    EXPECT_NE(table.find("Car valid ground truth: easy 45, moderate 45, hard 45\n"),
              std::string::npos);
    EXPECT_EQ(table.find("fewer than 41"), std::string::npos);  // 45 objects reach every sample
}

// ---------------------------------------------------------------------------- real KITTI

// The 12 frames' labels, and the same labels as detections with score 1 (DontCare regions are
// not detections).
void RealLabels(Frames* gt, Frames* det) {
    const fs::path labels = testing::SharedDir() / "data/kitti/training/label_2";
    for (const std::string& id : ListKittiLabelIds(labels.string())) {
        gt->push_back(ReadKittiLabels((labels / (id + ".txt")).string()));
        det->emplace_back();
        for (const KittiLabel& label : gt->back()) {
            if (label.type != "DontCare") det->back().push_back(Scored(label, 1.0));
        }
    }
}

TEST(KittiEvalReal, GroundTruthAsDetectionsOnTheTwelveFrames) {
    FRUSTUM3D_REQUIRE_SHARED("data/kitti");
    Frames gt, det;
    RealLabels(&gt, &det);
    ASSERT_EQ(gt.size(), 12u);
    const KittiEvalResult result = EvaluateKitti(gt, det);
    const std::string table = FormatKittiEvalTable(result);
    std::cout << table;
    EXPECT_NE(table.find("Car valid ground truth: easy 6, moderate 21, hard 30 (fewer than 41"),
              std::string::npos);
    EXPECT_EQ(result.classes[0].num_gt, (std::array<int, 3>{6, 21, 30}));
    EXPECT_EQ(result.classes[1].num_gt, (std::array<int, 3>{10, 16, 20}));
    EXPECT_EQ(result.classes[2].num_gt, (std::array<int, 3>{3, 8, 9}));
    // Every object is found with precision 1, but with n < 41 objects only samples 0 .. n-1 of
    // the devkit's 41 are reached: R40 = (n - 1) / 40, R11 = ceil(n / 4) / 11. Car: 12.5, 50,
    // 72.5 (R40) and 18.18, 54.55, 72.73 (R11).
    for (const KittiClassResult& cls : result.classes) {
        for (size_t d = 0; d < 3; ++d) {
            const int n = cls.num_gt[d];
            for (size_t m = 0; m < 4; ++m) {
                const KittiPrCurve& curve = cls.curves[m][d];
                EXPECT_EQ(curve.thresholds.size(), size_t(n)) << cls.spec.name << m << d;
                EXPECT_EQ(curve.fp.back(), 0) << cls.spec.name << m << d;
                EXPECT_EQ(curve.fn.back(), 0) << cls.spec.name << m << d;
                EXPECT_NEAR(cls.ap_r40[m][d], 100.0 * (n - 1) / 40.0, 1e-9);
                EXPECT_NEAR(cls.ap_r11[m][d], 100.0 * ((n + 3) / 4) / 11.0, 1e-9);
            }
        }
    }
    EXPECT_DOUBLE_EQ(result.Ap("Car", KittiMetric::k3d, kEasy, kR40), 12.5);
    EXPECT_DOUBLE_EQ(result.Ap("Car", KittiMetric::kBev, kModerate, kR40), 50.0);
    EXPECT_DOUBLE_EQ(result.Ap("Car", KittiMetric::kBbox, kHard, kR40), 72.5);
}

TEST(KittiEvalReal, GroundTruthAsDetectionsGivesHundredOnceEverySampleIsReached) {
    FRUSTUM3D_REQUIRE_SHARED("data/kitti");
    Frames gt, det;
    RealLabels(&gt, &det);
    // 14 copies of the 12 frames: at least 42 valid objects per class and difficulty (3 easy
    // cyclists x 14), so all 41 recall samples are reached.
    Frames gt14, det14;
    for (int copy = 0; copy < 14; ++copy) {
        gt14.insert(gt14.end(), gt.begin(), gt.end());
        det14.insert(det14.end(), det.begin(), det.end());
    }
    const KittiEvalResult result = EvaluateKitti(gt14, det14);
    for (const char* cls : {"Car", "Pedestrian", "Cyclist"}) {
        for (KittiMetric metric : kAllMetrics) ExpectAp(result, cls, metric, 100, 100, "x14");
    }
    EXPECT_EQ(result.classes[0].num_gt, (std::array<int, 3>{84, 294, 420}));

    // Through the folders: the same as the labels.
    const fs::path labels = testing::SharedDir() / "data/kitti/training/label_2";
    const fs::path results = testing::ScratchDir("kitti_eval_real_results");
    const auto ids = ListKittiLabelIds(labels.string());
    for (size_t f = 0; f < ids.size(); ++f) {
        WriteKittiLabels((results / (ids[f] + ".txt")).string(), det[f]);
    }
    const KittiEvalResult folders = EvaluateKittiFolders(labels.string(), results.string(), ids);
    EXPECT_EQ(KittiEvalJson(folders), KittiEvalJson(EvaluateKitti(gt, det)));
}

}  // namespace
}  // namespace frustum3d
