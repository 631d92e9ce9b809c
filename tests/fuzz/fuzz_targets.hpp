#pragma once
// The fuzz targets: one function per parser of outside input, fed the fuzzer's bytes. A target
// returns normally for an accepted input and for a DatasetError (a clean refusal naming the
// file); any other exception, a crash, a leak or UB is a bug. Each fuzz_<target>.cpp is libFuzzer's
// entry point for one of them; tests/test_fuzz_regressions.cpp feeds them the reproducers of
// tests/fuzz/regressions/<target>/ in the normal test suite.

#include <cstdlib>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "frustum3d/datasets/fixture.hpp"
#include "frustum3d/datasets/kitti.hpp"
#include "frustum3d/datasets/nuscenes.hpp"
#include "frustum3d/detectors2d/yolo.hpp"
#include "frustum3d/io/model_file.hpp"
#include "frustum3d/io/npy.hpp"
#include "frustum3d/io/nuscenes_submission.hpp"
#include "frustum3d/io/observation_store.hpp"
#include "frustum3d/io/point_cloud.hpp"
#include "frustum3d/proposals/class_map.hpp"
#include "frustum3d/proposals/detection_files.hpp"
#include "fuzz_fixture.hpp"
#include "fuzz_support.hpp"

namespace frustum3d::fuzz {

/// KITTI label_2 files, result files (labels with a score) and 2D detection files (the same
/// layout, impossible boxes skipped and counted): both readings of one text.
inline void KittiLabels(const uint8_t* data, size_t size) {
    const std::string text = Text(data, size);
    Parse([&] {
        for (const KittiLabel& label : ParseKittiLabels(text, "000000.txt")) {
            ComputeKittiDifficulty(label);
        }
    });
    std::vector<std::string> skipped;
    Parse([&] { ParseKittiLabels(text, "detections/000000.txt", &skipped); });
}

/// KITTI calib files; an accepted calibration must give camera 2.
inline void KittiCalib(const uint8_t* data, size_t size) {
    Parse([&] { ParseKittiCalib(Text(data, size), "calib/000000.txt").Camera2(1242, 375); });
}

/// Point files: KITTI velodyne .bin (4 floats a point) and nuScenes .pcd.bin (5).
inline void PointFiles(const uint8_t* data, size_t size) {
    for (const int floats : {4, 5}) {
        Points points;
        std::vector<float> intensity;
        Parse([&] {
            ParseFloatPoints(reinterpret_cast<const char*>(data), size, floats, "points.bin",
                             &points, &intensity);
        });
    }
}

/// nuScenes detection submissions; an accepted one must write back and read the same.
inline void NuScenesSubmissions(const uint8_t* data, size_t size) {
    Parse([&] {
        const NuScenesSubmission read = ParseNuScenesSubmission(Text(data, size), "results.json");
        const NuScenesSubmission again =
            ParseNuScenesSubmission(NuScenesSubmissionToJson(read), "written.json");
        if (again.results.size() != read.results.size()) std::abort();
    });
}

/// COCO results JSON (2D detection files).
inline void CocoDetectionFiles(const uint8_t* data, size_t size) {
    Parse([&] { ParseCocoDetections(Text(data, size), "detections.json"); });
}

/// Class maps (--class-map "name=class,..."): refused with std::invalid_argument naming the
/// entry; an accepted map maps each of its names to its class.
inline void ClassMaps(const uint8_t* data, size_t size) {
    try {
        const ClassMap map = ClassMap::FromSpec(Text(data, size));
        for (const auto& [name, detection_class] : map.Entries()) {
            if (map.Map(name) != detection_class) std::abort();
        }
    } catch (const std::invalid_argument&) {
    }
}

/// Darknet cfg files: the [net] section the detector reads.
inline void DarknetCfg(const uint8_t* data, size_t size) {
    Parse([&] { ParseDarknetNet(Text(data, size), "yolo.cfg"); });
}

/// Model files (LoadModel).
inline void ModelFiles(const uint8_t* data, size_t size) {
    TrainingRecord record;
    Parse([&] { ParseModel(Text(data, size), "model.json", &record); });
}

/// Valid models as seeds in `dir`: one for all classes with the learned cluster choice, one of
/// boosted trees, per-class models with a skipped class.
inline void WriteModelSeeds(const std::filesystem::path& dir) {
    // Small files: two cheap feature blocks and few objects (the SVRs' support vectors, the
    // cluster scorer's above all, dominate a file).
    DetectorConfig shared;
    shared.features.blocks = {"statistics", "shape"};
    SaveModel((dir / "base-shared.json").string(), RandomDetector(shared, 6, {"car"}), {});
    shared.cluster.rule = ClusterChoiceConfig::Rule::kNearestToAxis;
    DetectorConfig gbdt = shared;
    gbdt.regression.learner.kind = "gbdt";
    SaveModel((dir / "base-gbdt.json").string(), RandomDetector(gbdt, 30, {"car"}), {});
    DetectorConfig per_class = shared;
    per_class.classes = {"car", "pedestrian", "bicycle"};
    per_class.min_class_objects = 10;
    per_class.regression.learner.kind = "mean";  // bicycle has no samples: skipped
    SaveModel((dir / "base-per-class.json").string(),
              RandomDetector(per_class, 40, {"car", "pedestrian"}), {});
}

/// NumPy .npy arrays (the observation store's).
inline void NpyArrays(const uint8_t* data, size_t size) {
    Parse([&] { ParseNpy(Text(data, size), "boxes.npy"); });
}

/// The observation store (a folder: index.json and .npy arrays): one file of a valid store
/// written on first use is replaced by the input (FuzzedFolder).
inline void ObservationStores(const uint8_t* data, size_t size) {
    static const std::unique_ptr<FuzzedFolder> store = [] {
        const auto dir = ScratchDir() / "store";
        WriteObservationStore(dir.string(), RandomStore(6));
        return std::make_unique<FuzzedFolder>(
            dir, std::vector<std::string>{"index.json", "boxes.npy", "truth_depth.npy", "flags.npy",
                                          "order.npy", "T_object_lidar.npy", "cue_offsets.npy",
                                          "cues.npy", "described_offsets.npy", "described.npy",
                                          "raw_features.npy", "anchors.npy"});
    }();
    if (!store->Apply(data, size)) return;
    Parse([&] { ReadObservationStore(store->root().string()); });
}

/// The nuScenes tables and their cross-table checks: one table (or splits.json) of a valid tiny
/// dataset written on first use is replaced by the input (FuzzedFolder; the first byte's high bit
/// selects a split of splits.json instead of every scene); the dataset is opened (every table
/// parsed and cross-checked) and every frame built without points.
inline void NuScenesTables(const uint8_t* data, size_t size) {
    static const std::unique_ptr<FuzzedFolder> dataset = [] {
        const auto root = ScratchDir() / "nuscenes";
        TinyFixtureOptions options;
        options.samples_per_scene = 2;
        WriteTinyNuScenesFixture(root.string(), options);
        std::vector<std::string> files;
        for (const char* table :
             {"sensor", "calibrated_sensor", "log", "scene", "sample", "category", "attribute",
              "visibility", "instance", "sample_data", "ego_pose", "sample_annotation", "splits"}) {
            files.push_back(options.version + "/" + table + ".json");
        }
        return std::make_unique<FuzzedFolder>(root, files);
    }();
    if (!dataset->Apply(data, size)) return;
    DatasetOptions options;
    options.version = TinyFixtureOptions().version;
    if ((data[0] & 0x80) != 0) options.split = "tiny_val";
    Parse([&] {
        const NuScenesDataset opened(dataset->root().string(), options);
        for (size_t f = 0; f < opened.NumFrames(); ++f) opened.LoadFrame(f, false);
    });
}

/// Every target by the name of its corpus folder (tests/fuzz/corpus/NAME, regressions/NAME).
inline const std::map<std::string, std::function<void(const uint8_t*, size_t)>>& AllTargets() {
    static const std::map<std::string, std::function<void(const uint8_t*, size_t)>> targets = {
        {"class_map", ClassMaps},
        {"coco_detections", CocoDetectionFiles},
        {"darknet_cfg", DarknetCfg},
        {"kitti_calib", KittiCalib},
        {"kitti_labels", KittiLabels},
        {"model_file", ModelFiles},
        {"npy", NpyArrays},
        {"nuscenes_submission", NuScenesSubmissions},
        {"nuscenes_tables", NuScenesTables},
        {"observation_store", ObservationStores},
        {"points", PointFiles},
    };
    return targets;
}

}  // namespace frustum3d::fuzz

/// libFuzzer's entry point calling `target`.
#define FRUSTUM3D_FUZZ_TARGET(target)                                         \
    extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) { \
        target(data, size);                                                   \
        return 0;                                                             \
    }
