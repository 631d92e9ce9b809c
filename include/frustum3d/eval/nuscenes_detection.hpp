#pragma once
// The nuScenes detection evaluation, re-implemented from nuscenes-devkit eval/detection (config
// detection_cvpr_2019) so that its numbers equal the devkit's:
//   filter_eval_boxes: class range on ego_dist (GT and predictions), GT without LiDAR or radar
//     points removed, bicycles and motorcycles centred in a bicycle rack removed (both);
//   accumulate: per class, predictions of all samples by descending score, each matched greedily
//     to the nearest unmatched GT of its sample by BEV centre distance (< threshold); precision
//     and confidence interpolated at 101 recall points; TP errors of the matches at dist_th_tp as
//     cumulative means, interpolated by confidence;
//   calc_ap: mean of (precision - min_precision)+ over recall > min_recall, normalised;
//   calc_tp: mean error over recall > min_recall up to the highest recall reached (1 when that is
//     below min_recall);
//   mAP over classes and thresholds, TP errors averaged over classes ignoring NaN, NDS.
// Sums and means follow numpy's (pairwise) order and interpolation follows np.interp exactly.
// Pure computation: no file I/O.

#include <array>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "frustum3d/datasets/nuscenes_ground_truth.hpp"
#include "frustum3d/io/nuscenes_submission.hpp"

namespace frustum3d {

/// Points of the interpolated curves (recall 0, 0.01, ..., 1).
inline constexpr int kNuScenesCurvePoints = 101;

/// The true-positive metrics, in the devkit's order (TP_METRICS).
inline constexpr std::array<std::string_view, 5> kNuScenesTpMetrics = {
    "trans_err", "scale_err", "orient_err", "vel_err", "attr_err"};
enum NuScenesTpMetric { kTransErr = 0, kScaleErr = 1, kOrientErr = 2, kVelErr = 3, kAttrErr = 4 };

/// detection_cvpr_2019.
struct NuScenesDetectionConfig {
    /// Evaluated classes in order, each with its range: boxes with ego_dist >= range are dropped.
    std::vector<std::pair<std::string, double>> class_range = {{"car", 50.0},
                                                               {"truck", 50.0},
                                                               {"bus", 50.0},
                                                               {"trailer", 50.0},
                                                               {"construction_vehicle", 50.0},
                                                               {"pedestrian", 40.0},
                                                               {"motorcycle", 40.0},
                                                               {"bicycle", 40.0},
                                                               {"traffic_cone", 30.0},
                                                               {"barrier", 30.0}};  ///< [m]
    std::vector<double> dist_ths = {0.5, 1.0, 2.0, 4.0};  ///< match thresholds, centre distance [m]
    double dist_th_tp = 2.0;         ///< threshold of the TP metrics [m]; one of dist_ths
    double min_recall = 0.1;         ///< recalls at or below are not integrated
    double min_precision = 0.1;      ///< precision below counts as 0
    int max_boxes_per_sample = 500;  ///< submissions with more are refused
    double mean_ap_weight = 5.0;     ///< weight of mAP in NDS (each TP score weighs 1)

    /// Throws std::invalid_argument for an unknown or repeated class, an empty threshold list,
    /// dist_th_tp not in dist_ths, min_recall outside [0, 1] or min_precision outside [0, 1).
    void Validate() const;
};

/// The devkit's DetectionMetricData: curves at the 101 recall points.
struct NuScenesMetricData {
    std::vector<double> recall;      ///< 0, 0.01, ..., 1
    std::vector<double> precision;   ///< interpolated precision (0 beyond the highest recall)
    std::vector<double> confidence;  ///< interpolated score (0 beyond the highest recall)
    /// Per kNuScenesTpMetrics: the cumulative mean error of the matches, by recall.
    std::array<std::vector<double>, 5> errors;

    /// Index of the highest recall reached: the last point with non-zero confidence (0 if none).
    int MaxRecallIndex() const;
    /// The curves of a class without matches: precision and confidence 0, errors 1.
    static NuScenesMetricData NoPredictions();
};

/// How many boxes survive each filter of filter_eval_boxes.
struct NuScenesFilterCounts {
    size_t total = 0;
    size_t after_range = 0;
    size_t after_points = 0;
    size_t after_bike_racks = 0;
};

struct NuScenesClassMetrics {
    std::string name;
    std::vector<double> ap;                  ///< per dist_ths
    double mean_ap = 0.0;                    ///< mean over dist_ths (the devkit's mean_dist_aps)
    std::array<double, 5> tp_errors{};       ///< per kNuScenesTpMetrics; NaN where not evaluated
    std::vector<NuScenesMetricData> curves;  ///< per dist_ths, for PR and TP plots
    size_t num_gt = 0;                       ///< after filtering
    size_t num_pred = 0;                     ///< after filtering
};

struct NuScenesDetectionResult {
    NuScenesDetectionConfig config;
    NuScenesSubmissionMeta meta;
    std::vector<NuScenesClassMetrics> classes;  ///< in config order
    double mean_ap = 0.0;
    std::array<double, 5> tp_errors{};  ///< mean over classes of the non-NaN errors (mATE, ...)
    std::array<double, 5> tp_scores{};  ///< max(0, 1 - error)
    double nd_score = 0.0;
    double eval_time = 0.0;  ///< [s] of matching and metrics, as the devkit times it
    NuScenesFilterCounts gt_filter;
    NuScenesFilterCounts pred_filter;
};

/// filter_eval_boxes: keeps the boxes of a configured class with ego_dist < its range, num_pts
/// != 0, and (bicycles, motorcycles) whose centre is not inside one of the sample's bicycle
/// racks. `samples` gives each sample's ego translation and racks (looked up by token; a sample
/// not there keeps its boxes unfiltered by racks and measured from the origin).
std::vector<NuScenesSampleBoxes> FilterNuScenesBoxes(const std::vector<NuScenesSampleBoxes>& boxes,
                                                     const std::vector<NuScenesEvalSample>& samples,
                                                     const NuScenesDetectionConfig& config,
                                                     NuScenesFilterCounts* counts = nullptr);

/// accumulate for one class and threshold on filtered boxes. Predictions are matched to the GT
/// of the sample named by their own sample_token.
NuScenesMetricData NuScenesAccumulate(const std::vector<NuScenesSampleBoxes>& gt,
                                      const std::vector<NuScenesSampleBoxes>& predictions,
                                      const std::string& class_name, double dist_th);

/// calc_ap. Throws std::invalid_argument unless 0 <= min_precision < 1 and 0 <= min_recall <= 1.
double NuScenesCalcAp(const NuScenesMetricData& md, double min_recall, double min_precision);

/// calc_tp for one metric.
double NuScenesCalcTp(const NuScenesMetricData& md, double min_recall, NuScenesTpMetric metric);

/// The whole evaluation: `samples` is the ground truth of the split (NuScenesEvalSamples), the
/// submission must list exactly its samples with at most max_boxes_per_sample boxes each
/// (std::invalid_argument otherwise, naming the samples). Classes without GT get AP 0 and TP
/// errors 1 (cones: orientation, velocity and attribute NaN; barriers: velocity and attribute
/// NaN), as in the devkit.
NuScenesDetectionResult EvaluateNuScenesDetection(const std::vector<NuScenesEvalSample>& samples,
                                                  const NuScenesSubmission& submission,
                                                  const NuScenesDetectionConfig& config = {});

/// metrics_summary.json with the devkit's fields: label_aps {class: {"0.5": ap, ...}},
/// mean_dist_aps, mean_ap, label_tp_errors, tp_errors, tp_scores, nd_score, eval_time, cfg, meta;
/// plus filter counts under "filtering". NaN (errors the devkit does not evaluate) is written as
/// null, since JSON has no NaN (Python's json writes NaN).
std::string NuScenesSummaryJson(const NuScenesDetectionResult& result);

/// metrics_details.json: {"class:threshold": {recall, precision, confidence, trans_err, ...}}.
std::string NuScenesDetailsJson(const NuScenesDetectionResult& result);

/// The devkit's printed summary: mAP, mATE, mASE, mAOE, mAVE, mAAE, NDS, Eval time, then the
/// per-class table "Object Class AP ATE ASE AOE AVE AAE".
std::string NuScenesSummaryTable(const NuScenesDetectionResult& result);

}  // namespace frustum3d
