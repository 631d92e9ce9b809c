#pragma once
// KITTI object evaluation as the official devkit computes it (cpp/evaluate_object.cpp, and the
// R40 summary of its Python ports): AP of 2D boxes, bird's-eye view, 3D boxes and AOS per class
// and difficulty, from the devkit's 41 recall samples summarised as R11 (samples 0, 4, ..., 40)
// and R40 (samples 1 ... 40).
//
// The devkit's rules, reproduced exactly (kitti_eval.cpp says where each one lives):
// - ground truth per class and difficulty is valid, ignored (a neighbouring class such as Van for
//   Car, or beyond the difficulty's occlusion / truncation limits, or not taller than its minimum
//   height) or of another class; DontCare boxes are regions, not objects;
// - a detection of any class lower than the minimum height is ignored (it may still absorb a
//   ground-truth box, as in the devkit); other detections of another class are not evaluated;
// - 2D box metric only: a detection covering a DontCare region by more than the class's overlap,
//   measured as intersection / area of the detection, is ignored (the devkit's BEV / 3D overlap
//   with a DontCare label is always 0: it has no 3D box);
// - score thresholds are taken from the scores of true positives (getThresholds), and with fewer
//   than 41 valid ground-truth objects not all 41 recall samples are reached, so even perfect
//   detections score below 100 (e.g. 6 objects: R40 12.5, R11 18.18);
// - precision at sample i is the maximum precision at samples i .. 40.
// Geometry is the devkit's camera-frame geometry: BEV in the x-z plane with rotation_y, 3D = BEV
// area x overlap along camera y, where location.y is the bottom and the box extends to y - h.

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "frustum3d/core/geometry/box3d.hpp"
#include "frustum3d/datasets/frame.hpp"
#include "frustum3d/datasets/kitti.hpp"

namespace frustum3d {

/// The evaluated metrics. kAos uses the 2D box matching, as in the devkit.
enum class KittiMetric { kBbox = 0, kBev = 1, k3d = 2, kAos = 3 };
inline constexpr int kKittiNumMetrics = 4;
inline constexpr std::array<const char*, 4> kKittiMetricNames = {"bbox", "bev", "3d", "aos"};
inline constexpr std::array<const char*, 3> kKittiDifficultyNames = {"easy", "moderate", "hard"};

/// Recall interpolation of the summary: 11 points 0, 0.1, ..., 1 or 40 points 1/40, ..., 1.
enum class KittiInterpolation { kR11 = 0, kR40 = 1 };

/// The devkit's number of recall samples (0, 1/40, ..., 1).
inline constexpr int kKittiSamplePoints = 41;

/// One evaluated class.
struct KittiEvalClass {
    std::string name;                     ///< label type, compared case-insensitively ("Car")
    std::vector<std::string> neighbours;  ///< gt types ignored for this class (neither TP nor FN)
    std::array<double, 3> min_overlap{};  ///< IoU a match must exceed: bbox, BEV, 3D [0..1]
};

struct KittiEvalConfig {
    /// Car 0.7 (Van ignored), Pedestrian 0.5 (Person_sitting ignored), Cyclist 0.5.
    std::vector<KittiEvalClass> classes = {{"Car", {"Van"}, {0.7, 0.7, 0.7}},
                                           {"Pedestrian", {"Person_sitting"}, {0.5, 0.5, 0.5}},
                                           {"Cyclist", {}, {0.5, 0.5, 0.5}}};
    /// Ground truth is valid when its 2D height y2 - y1 exceeds this; a detection is ignored when
    /// its height |y2 - y1| is below it [px] (easy, moderate, hard).
    std::array<double, 3> min_height = {40.0, 25.0, 25.0};
    std::array<int, 3> max_occlusion = {0, 1, 2};             ///< gt occlusion state <= this
    std::array<double, 3> max_truncation = {0.15, 0.3, 0.5};  ///< gt truncation <= this [0..1]

    /// The devkit's second ("loose") set: bbox 0.7 / 0.5 / 0.5, BEV and 3D 0.5 / 0.25 / 0.25.
    static KittiEvalConfig Loose();
};

/// The precision-recall data of one class, metric and difficulty.
struct KittiPrCurve {
    int num_gt = 0;                  ///< valid ground truth (the recall denominator)
    std::vector<double> thresholds;  ///< score thresholds, descending (at most 41)
    std::vector<int> tp, fp, fn;     ///< per threshold
    std::vector<double> recall;      ///< tp / (tp + fn) per threshold
    /// 41 values: precision at threshold i (orientation similarity / (tp + fp) for kAos), then
    /// the maximum over i .. 40; 0 past the last threshold. Sample i stands for recall i / 40.
    std::vector<double> precision;
};

struct KittiClassResult {
    KittiEvalClass spec;
    std::array<int, 3> num_gt{};  ///< valid ground truth per difficulty
    /// [metric][difficulty]; the kAos curves are empty when AOS is not computed.
    std::array<std::array<KittiPrCurve, 3>, kKittiNumMetrics> curves;
    /// AP [%] per [metric][difficulty]; NaN when the difficulty has no valid ground truth (the
    /// devkit prints 0 there) and for kAos when AOS is not computed.
    std::array<std::array<double, 3>, kKittiNumMetrics> ap_r11{};
    std::array<std::array<double, 3>, kKittiNumMetrics> ap_r40{};
};

struct KittiEvalResult {
    int num_frames = 0;
    /// false when some detection has alpha == -10, the devkit's "no orientation" marker.
    bool aos_computed = true;
    std::vector<KittiClassResult> classes;  ///< in config order

    /// AP [%] of a class (case-insensitive name). Throws std::invalid_argument for an unknown
    /// class or kNone.
    double Ap(std::string_view class_name, KittiMetric metric, KittiDifficulty difficulty,
              KittiInterpolation interpolation) const;
};

/// Evaluates detections against ground truth, frame by frame (detections[i] belong to gt[i]).
/// Every detection needs a score; ground truth keeps its DontCare labels. Throws
/// std::invalid_argument for different frame counts, a detection without a score, a non-finite
/// value or an unusable config (empty, duplicate or DontCare class name, overlap outside [0, 1]).
KittiEvalResult EvaluateKitti(const std::vector<std::vector<KittiLabel>>& gt,
                              const std::vector<std::vector<KittiLabel>>& detections,
                              const KittiEvalConfig& config = {});

/// A label as a Box3D in a z-up frame aligned with the camera: (X, Y, Z) = (z, -x, -y)_cam, a
/// proper rotation, so the camera x-z plane is the X-Y plane and IoUs are unchanged. The centre
/// is h/2 above the bottom centre (camera -y); yaw = -rotation_y - pi/2, wrapped.
Box3D KittiLabelToCameraBox(const KittiLabel& label);

/// The devkit's BEV IoU (x-z plane, rotation_y); 0 when a box has no positive w and l.
double KittiBevIou(const KittiLabel& a, const KittiLabel& b);

/// The devkit's 3D IoU (BEV area x overlap of [y - h, y]); 0 when a box has no positive size.
double Kitti3dIou(const KittiLabel& a, const KittiLabel& b);

/// The devkit's 2D overlap: intersection / union, or with `by_first_area` intersection / area of
/// `a` (detections against DontCare regions); 0 without a positive-area intersection.
double KittiImageOverlap(const Box2D& a, const Box2D& b, bool by_first_area = false);

/// {"frames": n, "aos_computed": b, "classes": {"Car": {"min_overlap": {...}, "num_gt": {...}}},
///  "R11": {"Car": {"bbox": {"easy": .., "moderate": .., "hard": ..}, "bev", "3d", "aos"}},
///  "R40": {...}}; AP in percent, null where NaN.
std::string KittiEvalJson(const KittiEvalResult& result);

/// The devkit's printed summary ("Car AP@0.70, 0.70, 0.70:" then "bbox AP:e, m, h" lines, the
/// same as "Car AP_R40@..."), and one line of valid ground-truth counts per class.
std::string FormatKittiEvalTable(const KittiEvalResult& result);

// ------------------------------------------------------------------------------------ files

/// Sorted ids (file stems) of the .txt files in a label folder. Throws DatasetError naming the
/// folder when it is missing or cannot be listed.
std::vector<std::string> ListKittiLabelIds(const std::string& label_dir);

/// Reads <gt_label_dir>/<id>.txt and <result_dir>/<id>.txt for every id and evaluates them. A
/// missing result file means no detections for that frame (the KITTI server's C++ devkit
/// rejects it instead). Throws DatasetError naming the file for a missing folder, a missing
/// ground-truth file, a malformed line (file:line) or a result line without a score, and
/// std::invalid_argument for no ids, an empty or repeated id, or an unusable config.
KittiEvalResult EvaluateKittiFolders(const std::string& gt_label_dir, const std::string& result_dir,
                                     const std::vector<std::string>& frame_ids,
                                     const KittiEvalConfig& config = {});

}  // namespace frustum3d
