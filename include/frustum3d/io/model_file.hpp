#pragma once
// Model files: one JSON file with a format version holding the detector's configuration
// (config_json.hpp), each feature block's fitted parameters, each target's learner (its kind, the
// settings its fit used and its parameters), the prior box, and a record of how it was trained.
// Version 3 adds the learned cluster scorer ("cluster_scorer": its cue scaler and learner, or null)
// and the range-adaptive DBSCAN settings. Version 5 adds per-class detectors: "class_models", one
// entry per class with its own configuration and these parts (or "trained": false and its count of
// training objects for a skipped class). Version 6 adds the box fit's settings, and its later
// files the learned detection confidence ("detection_confidence", laid out as the scorer, or null;
// a version-6 file without the key scores by the point count alone). Version 7 adds the front
// check (its settings, and "front_chooser": a learner, or null) and always writes
// "detection_confidence". Version 8 adds the cluster split's settings ("split"). Older files are
// refused with a message to retrain.

#include <cstddef>
#include <string>

#include "frustum3d/core/detector/detector.hpp"

namespace frustum3d {

/// The model format this build writes and reads.
inline constexpr int kModelFormatVersion = 8;

/// The largest model file read [bytes]: 256 MiB (a model trained on 10^5 objects is a few MiB:
/// the SVRs' support vectors dominate). Parsing takes about 6 bytes of memory a byte of JSON.
inline constexpr size_t kMaxModelFileBytes = size_t(256) << 20;

/// How a model was trained (written into the file; informational).
struct TrainingRecord {
    std::string dataset;
    std::string dataroot;
    std::string version;
    std::string split;
    std::string classes;  ///< comma-separated
    std::string filters;  ///< "default" | "paper"
    int instances = 0;
    double seconds = 0.0;
};

/// Writes a trained detector atomically. Throws std::logic_error for an untrained detector and
/// DatasetError when the file cannot be written.
void SaveModel(const std::string& path, const Detector& detector, const TrainingRecord& record);

/// Reads a model. Throws DatasetError naming the file for a missing file, one larger than
/// kMaxModelFileBytes, malformed JSON (a damaged or truncated file), another format or version,
/// or inconsistent contents.
Detector LoadModel(const std::string& path, TrainingRecord* record = nullptr);

/// The same from the file's text in memory; `path` stands for the file in error messages.
Detector ParseModel(const std::string& text, const std::string& path,
                    TrainingRecord* record = nullptr);

}  // namespace frustum3d
