#include "frustum3d/io/observation_store.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

#include "config_json_internal.hpp"
#include "frustum3d/core/segmentation/cluster_scorer.hpp"
#include "frustum3d/io/config_json.hpp"
#include "frustum3d/io/errors.hpp"
#include "frustum3d/io/files.hpp"
#include "frustum3d/io/npy.hpp"
#include "frustum3d/io/staged_output.hpp"

namespace frustum3d {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
constexpr const char* kFormat = "frustum3d-observations";

// ---- writing --------------------------------------------------------------------------------

void WriteArray(const fs::path& file, const std::string& header, const void* data, size_t bytes) {
    // Checked write by write; inside the staged store, so the rename costs nothing.
    WriteFileAtomic(file.string(),
                    {std::string_view(header),
                     std::string_view(static_cast<const char*>(data), data ? bytes : 0)});
}

void WriteF8(const fs::path& file, const std::vector<double>& values,
             const std::vector<int64_t>& shape) {
    WriteArray(file, NpyHeader("<f8", shape), values.data(), values.size() * sizeof(double));
}

void WriteInts(const fs::path& file, const std::vector<int64_t>& values,
               const std::vector<int64_t>& shape, const char* descr) {
    const std::string bytes = NpyBytes(values, shape, descr);
    WriteArray(file, bytes, nullptr, 0);
}

// Row-major values of the store's arrays.
struct Columns {
    std::vector<double> boxes, depth, transforms, cues, raw, anchors, outlines, outline_meta, grown;
    std::vector<int64_t> flags, order, cue_offsets{0}, described_offsets{0}, described,
        outline_offsets{0}, grown_offsets{0};
};

Columns ColumnsOf(const ObservationStore& store, int64_t features) {
    Columns c;
    for (size_t i = 0; i < store.samples.size(); ++i) {
        const TrainingSample& s = store.samples[i];
        const Box3D& b = s.truth;
        c.boxes.insert(c.boxes.end(),
                       {b.center.x(), b.center.y(), b.center.z(), b.w, b.l, b.h, b.yaw});
        c.depth.push_back(s.truth_depth);
        c.flags.insert(c.flags.end(),
                       {s.empty, s.choice_deferred, s.chosen_candidate, s.right_candidate});
        c.order.insert(c.order.end(),
                       {store.objects[i].frame_index, store.objects[i].object_index});
        const Eigen::Matrix<double, 3, 4> T = s.T_object_lidar.matrix().topRows<3>();
        for (int r = 0; r < 3; ++r)
            for (int k = 0; k < 4; ++k) c.transforms.push_back(T(r, k));
        if (s.cues.rows() > 0 && s.cues.cols() != kNumClusterCues) {
            throw std::invalid_argument("observation store: cues of another width");
        }
        for (Eigen::Index r = 0; r < s.cues.rows(); ++r)
            for (Eigen::Index k = 0; k < s.cues.cols(); ++k) c.cues.push_back(s.cues(r, k));
        c.cue_offsets.push_back(c.cue_offsets.back() + s.cues.rows());
        if (s.raw_features.rows() != Eigen::Index(s.described.size()) ||
            s.anchors.size() != s.described.size() ||
            (s.raw_features.rows() > 0 && s.raw_features.cols() != features)) {
            throw std::invalid_argument("observation store: object " + std::to_string(i) +
                                        " has features of another size or no anchor");
        }
        for (size_t d = 0; d < s.described.size(); ++d) {
            c.described.push_back(s.described[d]);
            for (Eigen::Index k = 0; k < features; ++k)
                c.raw.push_back(s.raw_features(Eigen::Index(d), k));
            c.anchors.insert(c.anchors.end(),
                             {s.anchors[d].x(), s.anchors[d].y(), s.anchors[d].z()});
            // Samples made with the front check off have no outlines: empty ones.
            static const ClusterOutline kNoOutline;
            const ClusterOutline& outline = d < s.outlines.size() ? s.outlines[d] : kNoOutline;
            for (Eigen::Index k = 0; k < outline.points.cols(); ++k)
                for (int r = 0; r < 3; ++r) c.outlines.push_back(outline.points(r, k));
            c.outline_offsets.push_back(c.outline_offsets.back() + outline.points.cols());
            for (Eigen::Index k = 0; k < outline.grown.cols(); ++k)
                for (int r = 0; r < 3; ++r) c.grown.push_back(outline.grown(r, k));
            c.grown_offsets.push_back(c.grown_offsets.back() + outline.grown.cols());
            c.outline_meta.insert(
                c.outline_meta.end(),
                {double(outline.cluster_points), outline.ego_bearing, outline.box_angles[0],
                 outline.box_angles[1], outline.box_angles[2], outline.box_angles[3],
                 outline.truncated ? 1.0 : 0.0});
        }
        c.described_offsets.push_back(c.described_offsets.back() + int64_t(s.described.size()));
    }
    return c;
}

Json IndexJson(const ObservationStore& store, int64_t features) {
    Json j;
    j["format"] = kFormat;
    j["format_version"] = kObservationStoreVersion;
    j["dataset"] = store.source.dataset;
    j["dataroot"] = store.source.dataroot;
    j["version"] = store.source.version;
    j["split"] = store.source.split;
    j["classes"] = store.source.classes;
    j["filters"] = store.source.filters;
    j["shard"] = store.shard;
    j["shards"] = store.shards;
    j["raw_features"] = features;
    j["cue_names"] = ClusterCueNames();
    j["config"] = Json::parse(DetectorConfigJson(store.config));
    Json objects = Json::array();
    for (const ObservedObject& o : store.objects) {
        objects.push_back({{"scene", o.scene},
                           {"sample_token", o.sample_token},
                           {"annotation_token", o.annotation_token},
                           {"camera", o.camera},
                           {"class", o.detection_class}});
    }
    j["objects"] = std::move(objects);
    return j;
}

// ---- reading --------------------------------------------------------------------------------

NpyArray ReadArray(const fs::path& dir, const char* name, const std::string& descr,
                   std::vector<int64_t> shape) {
    const std::string path = (dir / name).string();
    NpyArray array = ParseNpy(ReadFile(path, kMaxStoreArrayBytes, "kMaxStoreArrayBytes"), path);
    const bool integer = descr != "<f8";
    if (integer ? array.descr == "<f8" : array.descr != "<f8") {
        throw DatasetError(path, "dtype " + array.descr + " (expected " + descr + ")");
    }
    // -1 in `shape`: any size.
    bool ok = array.shape.size() == shape.size();
    for (size_t i = 0; ok && i < shape.size(); ++i) ok = shape[i] < 0 || shape[i] == array.shape[i];
    if (!ok) throw DatasetError(path, "array of another shape than index.json implies");
    return array;
}

void CheckOffsets(const std::vector<int64_t>& offsets, int64_t rows, const fs::path& file) {
    for (size_t i = 0; i + 1 < offsets.size(); ++i) {
        if (offsets[i] < 0 || offsets[i + 1] < offsets[i] || offsets[i + 1] > rows) {
            throw DatasetError(file.string(),
                               "offsets out of order or out of range at " + std::to_string(i));
        }
    }
    if (offsets.empty() || offsets.front() != 0 || offsets.back() != rows) {
        throw DatasetError(file.string(), "offsets do not span the rows");
    }
}

// Row r's points of an outline block: `offsets_name` (described + 1 offsets) into `points_name`
// (rows of x, y, z), each row at most kMaxOutlinePoints points, all finite.
void ReadOutlineBlocks(const fs::path& root, const char* offsets_name, const char* points_name,
                       int64_t described, std::vector<ClusterOutline>* outlines,
                       OutlinePoints ClusterOutline::*member) {
    const NpyArray offsets = ReadArray(root, offsets_name, "<i8", {described + 1});
    const NpyArray points = ReadArray(root, points_name, "<f8", {-1, 3});
    CheckOffsets(offsets.ints, points.shape[0], root / offsets_name);
    for (int64_t r = 0; r < described; ++r) {
        const int64_t first = offsets.ints[size_t(r)], size = offsets.ints[size_t(r + 1)] - first;
        if (size > kMaxOutlinePoints) {
            throw DatasetError((root / offsets_name).string(),
                               "outline " + std::to_string(r) + " has more than " +
                                   std::to_string(kMaxOutlinePoints) + " points");
        }
        OutlinePoints& block = (*outlines)[size_t(r)].*member;
        block.resize(3, size);
        for (Eigen::Index k = 0; k < size; ++k) {
            for (int row = 0; row < 3; ++row) {
                block(row, k) = float(points.f8[size_t(3 * (first + k) + row)]);
                if (!std::isfinite(block(row, k))) {
                    throw DatasetError((root / points_name).string(),
                                       "outline " + std::to_string(r) + " has a non-finite point");
                }
            }
        }
    }
}

// Columns of outline_meta.npy from version 7 on.
constexpr int64_t kOutlineMetaColumns = 7;

// The outlines of the `described` candidates (outline_*.npy; version 5 stores have no grown
// points).
std::vector<ClusterOutline> ReadOutlines(const fs::path& root, int64_t described, int version) {
    std::vector<ClusterOutline> outlines(static_cast<size_t>(described));
    ReadOutlineBlocks(root, "outline_offsets.npy", "outlines.npy", described, &outlines,
                      &ClusterOutline::points);
    if (version >= 6) {
        ReadOutlineBlocks(root, "outline_grown_offsets.npy", "outline_grown.npy", described,
                          &outlines, &ClusterOutline::grown);
    }
    const int64_t columns = version >= 7 ? kOutlineMetaColumns : 2;
    const NpyArray meta = ReadArray(root, "outline_meta.npy", "<f8", {described, columns});
    for (int64_t r = 0; r < described; ++r) {
        const double* row = &meta.f8[size_t(columns * r)];
        const double count = row[0], bearing = row[1];
        if (!(count >= 0.0 && count <= 2e9) || !std::isfinite(bearing)) {
            throw DatasetError((root / "outline_meta.npy").string(),
                               "outline " + std::to_string(r) + " has a bad count or bearing");
        }
        ClusterOutline& outline = outlines[size_t(r)];
        outline.cluster_points = int(count);
        outline.ego_bearing = bearing;
        if (columns < kOutlineMetaColumns) continue;
        // NaN angles: an outline without its 2D box; anything else must be a real angle.
        for (int k = 0; k < 4; ++k) {
            const double angle = row[2 + k];
            if (!std::isnan(angle) && !(std::abs(angle) < 2.0)) {
                throw DatasetError((root / "outline_meta.npy").string(),
                                   "outline " + std::to_string(r) + " has a bad 2D box angle");
            }
            outline.box_angles[size_t(k)] = angle;
        }
        if (row[6] != 0.0 && row[6] != 1.0) {
            throw DatasetError((root / "outline_meta.npy").string(),
                               "outline " + std::to_string(r) + " has a bad truncation flag");
        }
        outline.truncated = row[6] == 1.0;
    }
    return outlines;
}

}  // namespace

void WriteObservationStore(const std::string& dir, const ObservationStore& store) {
    if (store.objects.size() != store.samples.size()) {
        throw std::invalid_argument("observation store: objects and samples differ in count");
    }
    int64_t features = 0;
    for (const TrainingSample& s : store.samples) {
        if (s.raw_features.rows() > 0) features = s.raw_features.cols();
    }
    const Columns c = ColumnsOf(store, features);
    const auto n = int64_t(store.samples.size());
    const auto described = int64_t(c.described.size());
    StagedFolder staged(dir);  // replaces `dir` only once the new store is complete
    const fs::path temp(staged.path());
    WriteF8(temp / "boxes.npy", c.boxes, {n, 7});
    WriteF8(temp / "truth_depth.npy", c.depth, {n});
    WriteInts(temp / "flags.npy", c.flags, {n, 4}, "<i4");
    WriteInts(temp / "order.npy", c.order, {n, 2}, "<i8");
    WriteF8(temp / "T_object_lidar.npy", c.transforms, {n, 3, 4});
    WriteInts(temp / "cue_offsets.npy", c.cue_offsets, {n + 1}, "<i8");
    WriteF8(temp / "cues.npy", c.cues, {c.cue_offsets.back(), kNumClusterCues});
    WriteInts(temp / "described_offsets.npy", c.described_offsets, {n + 1}, "<i8");
    WriteInts(temp / "described.npy", c.described, {described}, "<i4");
    WriteF8(temp / "raw_features.npy", c.raw, {described, features});
    WriteF8(temp / "anchors.npy", c.anchors, {described, 3});
    WriteInts(temp / "outline_offsets.npy", c.outline_offsets, {described + 1}, "<i8");
    WriteF8(temp / "outlines.npy", c.outlines, {c.outline_offsets.back(), 3});
    WriteF8(temp / "outline_meta.npy", c.outline_meta, {described, kOutlineMetaColumns});
    WriteInts(temp / "outline_grown_offsets.npy", c.grown_offsets, {described + 1}, "<i8");
    WriteF8(temp / "outline_grown.npy", c.grown, {c.grown_offsets.back(), 3});
    WriteFileAtomic((temp / "index.json").string(), IndexJson(store, features).dump(1));
    staged.Commit();
}

ObservationStore ReadObservationStore(const std::string& dir) {
    const fs::path root(dir);
    const std::string index_path = (root / "index.json").string();
    Json j;
    try {
        j = Json::parse(ReadFile(index_path, kMaxStoreIndexBytes, "kMaxStoreIndexBytes"));
    } catch (const Json::exception& e) {
        throw DatasetError(index_path, std::string("not valid JSON: ") + e.what());
    }
    ObservationStore store;
    int64_t features = 0;
    int version = 0;
    try {
        if (!j.is_object() || j.value("format", "") != kFormat) {
            throw DatasetError(index_path, "not an observation store index");
        }
        version = detail::JsonInteger<int>(j.at("format_version"), "format_version");
        // Version 5 differs by the grown points, which its configuration cannot have made, and
        // version 6 by the outlines' 2D boxes and the axis check (its configuration has none).
        if (version != kObservationStoreVersion && version != 5 && version != 6) {
            throw DatasetError(index_path, "observation store version " + std::to_string(version) +
                                               " (this build reads " +
                                               std::to_string(kObservationStoreVersion) +
                                               "): observe again with this build");
        }
        store.config = DetectorConfigFromJson(j.at("config").dump());
        store.source.dataset = j.at("dataset");
        store.source.dataroot = j.at("dataroot");
        store.source.version = j.at("version");
        store.source.split = j.at("split");
        store.source.classes = j.at("classes");
        store.source.filters = j.at("filters");
        store.shard = detail::JsonInteger<int>(j.at("shard"), "shard");
        store.shards = detail::JsonInteger<int>(j.at("shards"), "shards");
        if (store.shards < 1 || store.shard < 0 || store.shard >= store.shards) {
            throw DatasetError(index_path, "shard " + std::to_string(store.shard) + " of " +
                                               std::to_string(store.shards) +
                                               " (0 <= shard < shards)");
        }
        features = detail::JsonInteger<int64_t>(j.at("raw_features"), "raw_features");
        if (features < 0) throw DatasetError(index_path, "raw_features is negative");
        for (const Json& o : j.at("objects")) {
            store.objects.push_back({o.at("scene"), o.at("sample_token"), o.at("annotation_token"),
                                     o.at("camera"), o.at("class"), 0, 0});
        }
    } catch (const Json::exception& e) {
        throw DatasetError(index_path, std::string("malformed index: ") + e.what());
    } catch (const std::invalid_argument& e) {
        throw DatasetError(index_path, e.what());
    }
    const auto n = int64_t(store.objects.size());
    const NpyArray boxes = ReadArray(root, "boxes.npy", "<f8", {n, 7});
    const NpyArray depth = ReadArray(root, "truth_depth.npy", "<f8", {n});
    const NpyArray flags = ReadArray(root, "flags.npy", "<i4", {n, 4});
    const NpyArray order = ReadArray(root, "order.npy", "<i8", {n, 2});
    const NpyArray transforms = ReadArray(root, "T_object_lidar.npy", "<f8", {n, 3, 4});
    const NpyArray cue_offsets = ReadArray(root, "cue_offsets.npy", "<i8", {n + 1});
    const NpyArray cues = ReadArray(root, "cues.npy", "<f8", {-1, kNumClusterCues});
    const NpyArray described_offsets = ReadArray(root, "described_offsets.npy", "<i8", {n + 1});
    const NpyArray described = ReadArray(root, "described.npy", "<i4", {-1});
    const int64_t d = described.shape[0];
    const NpyArray raw = ReadArray(root, "raw_features.npy", "<f8", {d, features});
    const NpyArray anchors = ReadArray(root, "anchors.npy", "<f8", {d, 3});
    // Stores made with the front check off hold empty outlines: the samples keep none.
    std::vector<ClusterOutline> outlines = ReadOutlines(root, d, version);
    const bool with_outlines = KeepsOutlines(store.config);
    CheckOffsets(cue_offsets.ints, cues.shape[0], root / "cue_offsets.npy");
    CheckOffsets(described_offsets.ints, d, root / "described_offsets.npy");

    store.samples.resize(size_t(n));
    for (int64_t i = 0; i < n; ++i) {
        TrainingSample& s = store.samples[size_t(i)];
        const double* b = boxes.f8.data() + 7 * i;
        s.truth.center = {b[0], b[1], b[2]};
        s.truth.w = b[3];
        s.truth.l = b[4];
        s.truth.h = b[5];
        s.truth.yaw = b[6];
        s.truth_depth = depth.f8[size_t(i)];
        s.detection_class = store.objects[size_t(i)].detection_class;
        const int64_t* f = flags.ints.data() + 4 * i;
        s.empty = f[0] != 0;
        s.choice_deferred = f[1] != 0;
        s.chosen_candidate = int(f[2]);
        s.right_candidate = int(f[3]);
        store.objects[size_t(i)].frame_index = order.ints[size_t(2 * i)];
        store.objects[size_t(i)].object_index = order.ints[size_t(2 * i + 1)];
        Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
        for (int r = 0; r < 3; ++r)
            for (int k = 0; k < 4; ++k) T(r, k) = transforms.f8[size_t(12 * i + 4 * r + k)];
        s.T_object_lidar.matrix() = T;
        const int64_t c0 = cue_offsets.ints[size_t(i)], c1 = cue_offsets.ints[size_t(i + 1)];
        s.cues.resize(c1 - c0, kNumClusterCues);
        for (int64_t r = c0; r < c1; ++r)
            for (int k = 0; k < kNumClusterCues; ++k)
                s.cues(r - c0, k) = cues.f8[size_t(r * kNumClusterCues + k)];
        const int64_t d0 = described_offsets.ints[size_t(i)];
        const int64_t d1 = described_offsets.ints[size_t(i + 1)];
        s.raw_features.resize(d1 - d0, features);
        for (int64_t r = d0; r < d1; ++r) {
            s.described.push_back(int(described.ints[size_t(r)]));
            for (int64_t k = 0; k < features; ++k)
                s.raw_features(r - d0, k) = raw.f8[size_t(r * features + k)];
            const double* a = anchors.f8.data() + 3 * r;
            s.anchors.emplace_back(a[0], a[1], a[2]);
            if (with_outlines) s.outlines.push_back(std::move(outlines[size_t(r)]));
        }
    }
    return store;
}

bool ObservedAlike(const DetectorConfig& store, const DetectorConfig& config) {
    if (KeepsOutlines(config) && !KeepsOutlines(store)) return false;
    DetectorConfig same = store;
    same.regression = config.regression;
    same.min_class_objects = config.min_class_objects;
    same.box_fit = config.box_fit;
    same.axis_choice = config.axis_choice;
    same.projection_fit = config.projection_fit;
    return DetectorConfigJson(same) == DetectorConfigJson(config);
}

ObservationStore MergeObservationStores(std::vector<ObservationStore> stores) {
    if (stores.empty()) throw std::invalid_argument("merge: no observation store");
    ObservationStore merged;
    merged.config = stores.front().config;
    merged.source = stores.front().source;
    const std::string config = DetectorConfigJson(merged.config);
    std::vector<std::pair<ObservedObject, TrainingSample>> all;
    for (ObservationStore& store : stores) {
        if (DetectorConfigJson(store.config) != config) {
            throw std::invalid_argument(
                "merge: the stores were observed with different detector configurations");
        }
        const TrainingRecord& a = store.source;
        const TrainingRecord& b = merged.source;
        if (a.dataset != b.dataset || a.version != b.version || a.classes != b.classes ||
            a.filters != b.filters) {
            throw std::invalid_argument(
                "merge: the stores come from different datasets, "
                "classes or filters");
        }
        for (size_t i = 0; i < store.objects.size(); ++i) {
            all.emplace_back(std::move(store.objects[i]), std::move(store.samples[i]));
        }
    }
    std::stable_sort(all.begin(), all.end(), [](const auto& a, const auto& b) {
        return std::pair(a.first.frame_index, a.first.object_index) <
               std::pair(b.first.frame_index, b.first.object_index);
    });
    for (size_t i = 1; i < all.size(); ++i) {
        if (all[i].first.frame_index == all[i - 1].first.frame_index &&
            all[i].first.object_index == all[i - 1].first.object_index) {
            throw std::invalid_argument("merge: object " + all[i].first.annotation_token +
                                        " appears twice (the same shard given twice?)");
        }
    }
    for (auto& [object, sample] : all) {
        merged.objects.push_back(std::move(object));
        merged.samples.push_back(std::move(sample));
    }
    merged.shards = 1;
    return merged;
}

}  // namespace frustum3d
