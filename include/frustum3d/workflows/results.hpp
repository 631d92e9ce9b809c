#pragma once
// Detection results in the datasets' official formats, and their official evaluation: what
// `detect` writes and `evaluate` scores.

#include <string>
#include <vector>

#include "frustum3d/datasets/dataset.hpp"
#include "frustum3d/datasets/kitti.hpp"
#include "frustum3d/workflows/detect.hpp"

namespace frustum3d {

/// One KITTI label file per frame in `out_dir` (an empty file for a frame without detections, so
/// that an evaluation sees it), in the rectified camera frame of image_2: type, truncation and
/// occlusion unknown (-1), the observation angle alpha (seen from the LiDAR, as KITTI labels it),
/// the proposal's 2D box, the 3D box and its score. Classes KITTI has no type for are left out.
/// Throws DatasetError when a calibration cannot be read or a file cannot be written.
void WriteKittiResults(const KittiDataset& dataset, const DetectRunResult& run,
                       const std::string& out_dir);

/// One nuScenes detection submission for the whole run, in the global frame: a yaw-only
/// rotation, the tracked velocity (0 when unknown), the attribute its speed implies
/// (AttributeFromSpeed; the class's usual one when unknown) and the box's score. Written
/// atomically.
void WriteNuScenesResults(const DetectRunResult& run, const std::string& path);

/// The classes of the nuScenes tracking benchmark (devkit eval/tracking: TRACKING_NAMES).
const std::vector<std::string>& NuScenesTrackingClasses();

/// The run's tracks as a nuScenes tracking submission (devkit eval/tracking README, "Results
/// format"): per sample the tracked boxes of the tracking classes with translation, size,
/// rotation, velocity, tracking_id (the track id as a string), tracking_name and tracking_score
/// (the box's score). Untracked boxes are left out. Written atomically.
void WriteNuScenesTracks(const DetectRunResult& run, const std::string& path);

/// One line on a detection run: frames, proposals (from `source`), boxes, merged duplicates, wall
/// time per frame and, when there were proposals, the time per object by stage.
std::string DescribeDetectRun(const DetectRunResult& run, const std::string& source);

/// One line on a run's tracks: how many, how many boxes have a velocity and how many of those are
/// moving (faster than kVehicleMovingSpeed).
std::string DescribeTracks(const DetectRunResult& run);

/// The official evaluation of a results file.
struct ResultsEvaluation {
    std::string table;         ///< the devkit's printed table
    std::string summary_json;  ///< nuScenes: metrics_summary.json fields; KITTI: AP summary
    std::string details_json;  ///< nuScenes: metrics_details.json (curves); KITTI: empty
    std::string filter_note;   ///< nuScenes: boxes kept by each filter; KITTI: empty
};

/// Scores `results` against `dataset`'s ground truth: format "nuscenes" reads a submission JSON
/// (every sample of the dataset's split) and computes the nuScenes detection metrics; "kitti"
/// reads a folder of KITTI label files with scores and computes KITTI AP. Throws
/// std::invalid_argument when the format does not fit the dataset, DatasetError for bad files.
ResultsEvaluation EvaluateResultsFile(const Dataset& dataset, const std::string& results,
                                      const std::string& format);

/// `evaluate`: EvaluateResultsFile (format empty: the dataset's), the summary written to `out`
/// and the curves (nuScenes) to `details` when they are not empty.
ResultsEvaluation EvaluateResultsTo(const Dataset& dataset, const std::string& results,
                                    const std::string& format, const std::string& out,
                                    const std::string& details);

}  // namespace frustum3d
