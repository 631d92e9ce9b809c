#pragma once
// The metrics JSON (../shared/DESIGN.md's layout plus provenance) and the paper's tables as text.

#include <string>

#include "frustum3d/workflows/workflows.hpp"

namespace frustum3d {

/// Where the numbers come from, written beside them.
struct RunInfo {
    std::string dataset;
    std::string dataroot;
    std::string version;
    std::string split;     ///< split name, scene list, or protocol description
    std::string classes;   ///< comma-separated
    std::string filters;   ///< InstanceFilter::Describe()
    std::string protocol;  ///< "eval", "paper (random 80/20, seed 0)", "scene (...)"
    std::string model;     ///< model file, when evaluating one
    int fallback_count = 0;
};

/// The metrics JSON of one evaluated set of objects, with the detector's configuration and, per
/// target, its learner and the settings its fit used ("learners").
std::string MetricsJson(const RunInfo& info, const EvalResult& eval, const Detector& detector);

/// The metrics by distance band, within 50 m and by camera (objects, IoU, centre error mean and
/// median, AOE, fallbacks; empty groups show nan).
std::string BreakdownTable(const EvalResult& eval);

/// One line per target: its learner and the settings its fit used (grid search's choices).
std::string LearnerTable(const Detector& detector);

/// One record per evaluated object (for plots and the report): where it is (sample, camera,
/// 2D box), its ground truth and predicted boxes (LiDAR frame), 3D / BEV IoU, BEV distance from
/// the sensor, cluster size, fallback flags and stage times. `objects` and `eval.detections`
/// are parallel.
std::string ObjectsJson(const std::vector<const ObjectRecord*>& objects, const EvalResult& eval);

/// The paper's Table 1 layout: one row per evaluated set (R^2 per target, mean, mean 3D IoU, mean
/// BEV IoU), followed by the honest extras (IoU shares, ATE / ASE / AOE, MAE).
std::string Table1(const std::vector<std::pair<std::string, const EvalResult*>>& rows);

/// The paper's Table 2 layout: per module, training time over the training set [s] and inference
/// time per object [ms, mean +- std].
std::string Table2(const std::vector<const ObjectRecord*>& train, const TrainTimes& train_times,
                   const EvalResult& test);

}  // namespace frustum3d
