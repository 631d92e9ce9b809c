#pragma once
// The observation store: steps 1-3 (frustum, ground, DBSCAN, cluster cues, features) of many
// objects written once, so that a learner can be refitted without re-observing a dataset, and so
// that shards observed by separate processes or machines merge into one training set.
//
// A store is a folder: index.json (format, the detector configuration the observations were
// made with, the dataset, the shard, and each object's identity) and NumPy .npy arrays that numpy
// reads directly (np.load), one row per object unless said otherwise:
//   boxes.npy            (N, 7) f8  true box, LiDAR frame: x, y, z, w, l, h, yaw
//   truth_depth.npy      (N,)   f8  the true centre's depth along the frustum's ray [m]
//   flags.npy            (N, 4) i4  empty, choice_deferred, chosen_candidate, right_candidate
//   order.npy            (N, 2) i8  frame index in the dataset, object index in the frame
//   T_object_lidar.npy   (N, 3, 4) f8  LiDAR -> object frame (rotation | translation)
//   cue_offsets.npy      (N+1,) i8  object i's candidates are cues rows [o_i, o_i+1)
//   cues.npy             (M, 12) f8 the cluster cues of every candidate (ClusterCueNames)
//   described_offsets.npy (N+1,) i8 object i's described candidates are rows [o_i, o_i+1) of:
//   described.npy        (D,)   i4  the candidate index (-1: a fallback cluster)
//   raw_features.npy     (D, F) f8  FeatureExtractor::RawFeatures of that candidate
//   anchors.npy          (D, 3) f8  its centre anchor (LiDAR frame)
//   outline_offsets.npy  (D+1,) i8  described candidate d's outline is rows [o_d, o_d+1) of:
//   outlines.npy         (P, 3) f8  its outline's points (object frame; none when the front
//                                   check is off)
//   outline_meta.npy     (D, 7) f8  its outline's cluster point count, ego bearing [rad], the
//                                   2D box as angles (left, top, right, bottom) [rad] and
//                                   whether it is truncated (0/1); version 6 stores have the
//                                   first two columns only
//   outline_grown_offsets.npy (D+1,) i8 and outline_grown.npy (G, 3) f8: the same for the scan
//                                   points grown from it (ScanGrowthConfig; version 6 on)

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "frustum3d/core/detector/detector.hpp"
#include "frustum3d/io/model_file.hpp"

namespace frustum3d {

/// Version 2: the configuration holds the per-class settings (DetectorConfig::classes). Version 4:
/// the front check's settings and the described candidates' outlines. Version 5: the cluster
/// split's settings in the configuration. Version 6: the outlines' grown points (version 5 stores
/// still read: their configuration grows nothing). Version 7: the outlines' 2D boxes and the axis
/// check's settings (version 5 and 6 stores still read, without them).
inline constexpr int kObservationStoreVersion = 7;

/// The largest index.json read [bytes]: 256 MiB, about 1.5 M objects of ~170 bytes; parsing takes
/// about 6 bytes of memory a byte of JSON.
inline constexpr size_t kMaxStoreIndexBytes = size_t(256) << 20;
/// The largest .npy array of a store read [bytes]: 4 GiB (raw_features of 10^5 objects x 3
/// candidates x 700 features is 1.6 GiB). Reading one takes twice its size while it is copied.
inline constexpr size_t kMaxStoreArrayBytes = size_t(4) << 30;

/// Who an observed object is.
struct ObservedObject {
    std::string scene;
    std::string sample_token;
    std::string annotation_token;
    std::string camera;
    std::string detection_class;
    int64_t frame_index = 0;   ///< in the whole dataset (not the shard)
    int64_t object_index = 0;  ///< in its frame's objects
};

struct ObservationStore {
    DetectorConfig config;  ///< steps 1-3 made the observations with it
    /// Where the objects come from (dataset, root, version, split, classes, filters; the
    /// instance count and time are left 0).
    TrainingRecord source;
    int shard = 0, shards = 1;  ///< this store holds shard `shard` of `shards` (0-based)
    std::vector<ObservedObject> objects;
    std::vector<TrainingSample> samples;  ///< one per object
};

/// Writes the store into `dir` (created; an existing store there is replaced only once the new one
/// is complete). Throws DatasetError naming the folder when it cannot be written, and
/// std::invalid_argument when objects and samples differ in count or in feature size.
void WriteObservationStore(const std::string& dir, const ObservationStore& store);

/// Reads a store. Throws DatasetError naming the file for a missing or malformed index or array
/// (or one above kMaxStoreIndexBytes / kMaxStoreArrayBytes),
/// another format version, arrays whose shapes disagree, or offsets out of range.
ObservationStore ReadObservationStore(const std::string& dir);

/// Whether samples observed with `store` may train a detector of `config`: the two agree on
/// everything steps 1-3 read (the learners, their targets, the axis check, the heading snap, the
/// box fit and the class size threshold may differ). Outlines must exist where `config` checks
/// with them.
bool ObservedAlike(const DetectorConfig& store, const DetectorConfig& config);

/// One store from many (shards): the objects in dataset order (frame, then object index), so
/// that shards merge into what one unsharded run writes. Throws std::invalid_argument when the
/// stores were made with different configurations or datasets, or hold an object twice.
ObservationStore MergeObservationStores(std::vector<ObservationStore> stores);

}  // namespace frustum3d
