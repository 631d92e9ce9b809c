#pragma once
// Training one model (class_model.hpp) from its training samples: under rule kLearned the cluster
// scorer first, on the candidates of the training frustums (the right one holds most of the true
// box's points), and the detection confidence; then the prior box, the feature scalers / PCA and
// the box learners (step 4) on the chosen (or right) clusters and their ground-truth boxes; then
// the axis and front checks.

#include <vector>

#include "frustum3d/core/detector/class_model.hpp"
#include "frustum3d/core/detector/detector_config.hpp"
#include "frustum3d/core/detector/observation.hpp"

namespace frustum3d {

/// The model of `config` (no classes) fitted on `samples` (made by an untrained model's Sample).
/// Samples marked `empty` are left out of the regression (they have no features) but count for the
/// prior box. `features_seconds` / `regression_seconds`, when given, receive the two fits' wall
/// times. Throws std::invalid_argument when no sample has points or a sample has features of
/// another size.
ClassModel TrainModel(const DetectorConfig& config, const std::vector<TrainingSample>& samples,
                      double* features_seconds = nullptr, double* regression_seconds = nullptr);

}  // namespace frustum3d
