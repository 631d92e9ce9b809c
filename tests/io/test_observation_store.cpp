// The observation store: .npy arrays against their byte layout and their errors, the store's
// round trip, shard merging in dataset order, damaged stores, and the training they feed: a
// detector fitted from a store read back predicts exactly what one fitted from observations does.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "frustum3d/core/segmentation/cluster_scorer.hpp"
#include "frustum3d/io/errors.hpp"
#include "frustum3d/io/files.hpp"
#include "frustum3d/io/npy.hpp"
#include "frustum3d/io/observation_store.hpp"
#include "io_support.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

namespace fs = std::filesystem;

TEST(Npy, BytesFollowTheFormatAndParseBack) {
    const std::string bytes = NpyBytes({1.5, -2.0, 3.25, 4.0, 5.0, 6.0}, {2, 3});
    // Magic, version 1.0, a header padded to 64 bytes ending in a newline, then 6 doubles.
    EXPECT_EQ(bytes.substr(0, 6), "\x93NUMPY");
    EXPECT_EQ(bytes[6], 1);
    const size_t header = size_t(uint8_t(bytes[8])) | size_t(uint8_t(bytes[9])) << 8;
    EXPECT_EQ((10 + header) % 64, 0u);
    EXPECT_EQ(bytes[10 + header - 1], '\n');
    EXPECT_NE(bytes.find("'shape': (2, 3)"), std::string::npos);
    EXPECT_EQ(bytes.size(), 10 + header + 6 * 8);
    const NpyArray parsed = ParseNpy(bytes, "a.npy");
    EXPECT_EQ(parsed.descr, "<f8");
    EXPECT_EQ(parsed.shape, (std::vector<int64_t>{2, 3}));
    EXPECT_EQ(parsed.f8, (std::vector<double>{1.5, -2.0, 3.25, 4.0, 5.0, 6.0}));

    const std::string ints = NpyBytes({7, -8, 9}, {3}, "<i4");
    EXPECT_NE(ints.find("'shape': (3,)"), std::string::npos);
    EXPECT_EQ(ParseNpy(ints, "b.npy").ints, (std::vector<int64_t>{7, -8, 9}));
    const std::string longs = NpyBytes({int64_t(1) << 40, 0}, {1, 2}, "<i8");
    EXPECT_EQ(ParseNpy(longs, "c.npy").ints, (std::vector<int64_t>{int64_t(1) << 40, 0}));
    const NpyArray empty = ParseNpy(NpyBytes(std::vector<double>{}, {0, 5}), "d.npy");
    EXPECT_EQ(empty.shape, (std::vector<int64_t>{0, 5}));
    EXPECT_TRUE(empty.f8.empty());

    EXPECT_THROW(NpyBytes({1.0, 2.0}, {3}), std::invalid_argument);
    EXPECT_THROW(NpyBytes({int64_t(1) << 40}, {1}, "<i4"), std::invalid_argument);
}

TEST(Npy, DamagedFilesNameTheFileAndTheProblem) {
    const std::string good = NpyBytes({1.0, 2.0, 3.0}, {3});
    auto error_of = [](const std::string& bytes) {
        try {
            ParseNpy(bytes, "x.npy");
        } catch (const DatasetError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_NE(error_of("not numpy").find("x.npy: not a .npy file"), std::string::npos);
    EXPECT_NE(error_of(good.substr(0, good.size() - 4)).find("truncated"), std::string::npos);
    EXPECT_NE(error_of(good + "extra---").find("does not match"), std::string::npos);
    std::string fortran = good;
    fortran.replace(fortran.find("False"), 5, "True ");
    EXPECT_NE(error_of(fortran).find("Fortran"), std::string::npos);
    std::string other_type = good;
    other_type.replace(other_type.find("<f8"), 3, "<f4");
    EXPECT_NE(error_of(other_type).find("dtype"), std::string::npos);
    EXPECT_NE(error_of(good.substr(0, 12)).find("header"), std::string::npos);
}

TrainingSample RandomSample(std::mt19937_64* rng, int features) {
    std::uniform_real_distribution<double> u(-5.0, 5.0);
    std::uniform_int_distribution<int> candidates(0, 4);
    TrainingSample s;
    s.truth.center = {u(*rng), u(*rng), u(*rng)};
    s.truth.w = 1.8;
    s.truth.l = 4.4;
    s.truth.h = 1.5;
    s.truth.yaw = u(*rng) / 2;
    s.truth_depth = 20 + u(*rng);
    s.empty = candidates(*rng) == 0;
    s.choice_deferred = true;
    s.T_object_lidar.linear() = Eigen::AngleAxisd(u(*rng), Eigen::Vector3d::UnitZ()).matrix();
    s.T_object_lidar.translation() = Eigen::Vector3d(0.0, 0.0, 1.7);
    if (s.empty) return s;
    const int n = candidates(*rng) + 1;
    s.chosen_candidate = 0;
    s.right_candidate = n - 1;
    s.cues = Eigen::MatrixXd::Random(n, kNumClusterCues);
    for (int k = 0; k < n; ++k) {
        s.described.push_back(k);
        s.anchors.emplace_back(u(*rng), u(*rng), u(*rng));
        // Outlines of every size up to the cap, an empty one included.
        ClusterOutline& outline = s.outlines.emplace_back();
        outline.points.setRandom(3, (k * 37 + n * 11) % (kMaxOutlinePoints + 1));
        outline.grown.setRandom(3, (k * 53 + n * 7) % (kMaxOutlinePoints + 1));
        outline.cluster_points = int(outline.points.cols()) * 3;
        outline.ego_bearing = u(*rng) / 2;
        // Half of them with a 2D box (the rest as from a detector without one).
        if (k % 2 == 0) {
            outline.box_angles = {-0.3 + 0.1 * u(*rng), -0.1, 0.2 + 0.1 * u(*rng), 0.15};
            outline.truncated = k % 4 == 0;
        }
    }
    s.raw_features = Eigen::MatrixXd::Random(n, features);
    return s;
}

ObservationStore RandomStore(int objects, int features) {
    std::mt19937_64 rng(11);
    ObservationStore store;
    store.source.dataset = "nuscenes";
    store.source.dataroot = "/data";
    store.source.version = "v1.0-x";
    store.source.classes = "car";
    store.source.filters = "default";
    store.config.front_choice.min_points = 10;  // the outlines are kept
    for (int i = 0; i < objects; ++i) {
        store.objects.push_back({"scene-" + std::to_string(i % 3), "sample" + std::to_string(i / 4),
                                 "ann" + std::to_string(i), "CAM_FRONT", "car", i / 4, i % 4});
        store.samples.push_back(RandomSample(&rng, features));
    }
    return store;
}

// Equal shapes and values; any two empty matrices are the same (an empty sample's cues may
// read back as 0 x kNumClusterCues). Eigen's == asserts on different shapes.
bool SameMatrix(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
    if (a.size() == 0 && b.size() == 0) return true;
    return a.rows() == b.rows() && a.cols() == b.cols() && a == b;
}

void ExpectSameSample(const TrainingSample& a, const TrainingSample& b) {
    EXPECT_EQ(a.truth.center, b.truth.center);
    EXPECT_EQ(a.truth.yaw, b.truth.yaw);
    EXPECT_EQ(a.truth.l, b.truth.l);
    EXPECT_EQ(a.truth_depth, b.truth_depth);
    EXPECT_EQ(a.empty, b.empty);
    EXPECT_EQ(a.choice_deferred, b.choice_deferred);
    EXPECT_EQ(a.chosen_candidate, b.chosen_candidate);
    EXPECT_EQ(a.right_candidate, b.right_candidate);
    EXPECT_TRUE(a.T_object_lidar.matrix() == b.T_object_lidar.matrix());
    EXPECT_TRUE(SameMatrix(a.cues, b.cues));
    EXPECT_EQ(a.described, b.described);
    EXPECT_TRUE(SameMatrix(a.raw_features, b.raw_features));
    EXPECT_EQ(a.anchors, b.anchors);
    ASSERT_EQ(a.outlines.size(), b.outlines.size());
    for (size_t d = 0; d < a.outlines.size(); ++d) {
        const ClusterOutline &x = a.outlines[d], &y = b.outlines[d];
        ASSERT_EQ(x.points.cols(), y.points.cols());
        EXPECT_TRUE(x.points == y.points);  // f4 -> f8 -> f4 is exact
        ASSERT_EQ(x.grown.cols(), y.grown.cols());
        EXPECT_TRUE(x.grown == y.grown);
        EXPECT_EQ(x.cluster_points, y.cluster_points);
        EXPECT_EQ(x.ego_bearing, y.ego_bearing);
        for (size_t k = 0; k < 4; ++k) {
            EXPECT_TRUE(x.box_angles[k] == y.box_angles[k] ||
                        (std::isnan(x.box_angles[k]) && std::isnan(y.box_angles[k])));
        }
        EXPECT_EQ(x.truncated, y.truncated);
    }
}

TEST(ObservationStore, RoundTripsEveryField) {
    const fs::path dir = testing::ScratchDir("store_round_trip");
    ObservationStore store = RandomStore(40, 9);
    store.config.dbscan.eps = 1.25;
    store.shard = 1;
    store.shards = 3;
    WriteObservationStore((dir / "s").string(), store);
    // Written again over the old one: replaced whole, no temporary left.
    WriteObservationStore((dir / "s").string(), store);
    int entries = 0;
    for (const auto& entry : fs::directory_iterator(dir)) entries += entry.exists();
    EXPECT_EQ(entries, 1);
    const ObservationStore read = ReadObservationStore((dir / "s").string());
    EXPECT_EQ(read.config.dbscan.eps, 1.25);
    EXPECT_EQ(read.source.dataset, "nuscenes");
    EXPECT_EQ(read.source.version, "v1.0-x");
    EXPECT_EQ(read.shard, 1);
    EXPECT_EQ(read.shards, 3);
    ASSERT_EQ(read.objects.size(), 40u);
    ASSERT_EQ(read.samples.size(), 40u);
    for (size_t i = 0; i < 40; ++i) {
        EXPECT_EQ(read.objects[i].annotation_token, store.objects[i].annotation_token);
        EXPECT_EQ(read.objects[i].frame_index, store.objects[i].frame_index);
        EXPECT_EQ(read.objects[i].object_index, store.objects[i].object_index);
        ExpectSameSample(read.samples[i], store.samples[i]);
    }
}

TEST(ObservationStore, ShardsMergeInDatasetOrder) {
    const ObservationStore whole = RandomStore(30, 4);
    std::vector<ObservationStore> shards(3);
    for (size_t i = 0; i < whole.objects.size(); ++i) {
        // Any split and any order of the shards.
        ObservationStore& shard = shards[(i * 7) % 3];
        shard.config = whole.config;
        shard.source = whole.source;
        shard.objects.push_back(whole.objects[i]);
        shard.samples.push_back(whole.samples[i]);
    }
    std::swap(shards[0], shards[2]);
    const ObservationStore merged = MergeObservationStores(shards);
    ASSERT_EQ(merged.objects.size(), whole.objects.size());
    for (size_t i = 0; i < whole.objects.size(); ++i) {
        EXPECT_EQ(merged.objects[i].annotation_token, whole.objects[i].annotation_token);
        ExpectSameSample(merged.samples[i], whole.samples[i]);
    }
    // The same shard twice, or shards of another configuration, are refused.
    EXPECT_THROW(MergeObservationStores({shards[0], shards[0]}), std::invalid_argument);
    std::vector<ObservationStore> mixed = shards;
    mixed[1].config.dbscan.eps = 9.0;
    EXPECT_THROW(MergeObservationStores(mixed), std::invalid_argument);
    EXPECT_THROW(MergeObservationStores({}), std::invalid_argument);
}

TEST(ObservationStore, DamagedStoresNameTheFile) {
    const fs::path dir = testing::ScratchDir("store_damaged");
    const std::string good = (dir / "good").string();
    WriteObservationStore(good, RandomStore(12, 5));
    auto damaged = [&](const std::string& name) {
        const fs::path copy = dir / name;
        fs::remove_all(copy);
        fs::copy(good, copy);
        return copy;
    };
    auto error_of = [](const fs::path& store) {
        return testing::DatasetErrorOf([&] { ReadObservationStore(store.string()); });
    };
    fs::path store = damaged("no_array");
    fs::remove(store / "raw_features.npy");
    EXPECT_NE(error_of(store).find("raw_features.npy"), std::string::npos);

    store = damaged("truncated");
    const std::string cues = ReadFile((store / "cues.npy").string());
    WriteFileAtomic((store / "cues.npy").string(), cues.substr(0, cues.size() - 8));
    EXPECT_NE(error_of(store).find("cues.npy"), std::string::npos);

    store = damaged("shape");
    WriteFileAtomic((store / "boxes.npy").string(), NpyBytes(std::vector<double>(7, 0.0), {1, 7}));
    EXPECT_NE(error_of(store).find("boxes.npy: array of another shape"), std::string::npos);

    store = damaged("offsets");
    std::vector<int64_t> offsets(13, 0);
    offsets[5] = 1000;
    WriteFileAtomic((store / "cue_offsets.npy").string(), NpyBytes(offsets, {13}, "<i8"));
    EXPECT_NE(error_of(store).find("cue_offsets.npy: offsets"), std::string::npos);

    store = damaged("outline_bearing");
    const ObservationStore read = ReadObservationStore(good);
    size_t described = 0;
    for (const TrainingSample& s : read.samples) described += s.described.size();
    std::vector<double> meta(7 * described, 0.1);
    meta[1] = std::nan("");
    WriteFileAtomic((store / "outline_meta.npy").string(), NpyBytes(meta, {int64_t(described), 7}));
    EXPECT_NE(error_of(store).find("outline_meta.npy: outline 0"), std::string::npos);

    store = damaged("outline_angle");
    meta.assign(7 * described, 0.0);
    meta[3] = 7.0;  // not an angle from the optical axis
    WriteFileAtomic((store / "outline_meta.npy").string(), NpyBytes(meta, {int64_t(described), 7}));
    EXPECT_NE(error_of(store).find("outline_meta.npy: outline 0 has a bad 2D box angle"),
              std::string::npos);

    store = damaged("outline_truncation");
    meta.assign(7 * described, 0.0);
    meta[6] = 0.5;
    WriteFileAtomic((store / "outline_meta.npy").string(), NpyBytes(meta, {int64_t(described), 7}));
    EXPECT_NE(error_of(store).find("outline_meta.npy: outline 0 has a bad truncation flag"),
              std::string::npos);

    store = damaged("outline_old_shape");
    meta.assign(2 * described, 0.0);
    WriteFileAtomic((store / "outline_meta.npy").string(), NpyBytes(meta, {int64_t(described), 2}));
    EXPECT_NE(error_of(store).find("outline_meta.npy: array of another shape"), std::string::npos);

    store = damaged("outline_nan");
    std::vector<double> points(3 * 10, 0.0);
    points[4] = std::nan("");
    std::vector<int64_t> outline_offsets(described + 1, 10);
    outline_offsets[0] = 0;
    WriteFileAtomic((store / "outlines.npy").string(), NpyBytes(points, {10, 3}));
    WriteFileAtomic((store / "outline_offsets.npy").string(),
                    NpyBytes(outline_offsets, {int64_t(described + 1)}, "<i8"));
    EXPECT_NE(error_of(store).find("outlines.npy: outline 0 has a non-finite point"),
              std::string::npos);

    store = damaged("outline_too_long");
    points.assign(3 * (kMaxOutlinePoints + 1), 0.0);
    outline_offsets.assign(described + 1, kMaxOutlinePoints + 1);
    outline_offsets[0] = 0;
    WriteFileAtomic((store / "outlines.npy").string(),
                    NpyBytes(points, {kMaxOutlinePoints + 1, 3}));
    WriteFileAtomic((store / "outline_offsets.npy").string(),
                    NpyBytes(outline_offsets, {int64_t(described + 1)}, "<i8"));
    EXPECT_NE(error_of(store).find("outline_offsets.npy: outline 0 has more than"),
              std::string::npos);

    store = damaged("outline_missing");
    fs::remove(store / "outline_meta.npy");
    EXPECT_NE(error_of(store).find("outline_meta.npy"), std::string::npos);

    store = damaged("grown_nan");
    std::vector<int64_t> grown_offsets(described + 1, 1);
    grown_offsets[0] = 0;
    WriteFileAtomic((store / "outline_grown.npy").string(),
                    NpyBytes(std::vector<double>{0.0, std::nan(""), 0.0}, {1, 3}));
    WriteFileAtomic((store / "outline_grown_offsets.npy").string(),
                    NpyBytes(grown_offsets, {int64_t(described + 1)}, "<i8"));
    EXPECT_NE(error_of(store).find("outline_grown.npy: outline 0 has a non-finite point"),
              std::string::npos);
    store = damaged("grown_missing");
    fs::remove(store / "outline_grown_offsets.npy");
    EXPECT_NE(error_of(store).find("outline_grown_offsets.npy"), std::string::npos);

    store = damaged("version");
    std::string index = ReadFile((store / "index.json").string());
    const std::string current = "\"format_version\": " + std::to_string(kObservationStoreVersion);
    ASSERT_NE(index.find(current), std::string::npos);
    index.replace(index.find(current), current.size(), "\"format_version\": 99");
    WriteFileAtomic((store / "index.json").string(), index);
    EXPECT_NE(error_of(store).find("observe again"), std::string::npos);

    store = damaged("json");
    WriteFileAtomic((store / "index.json").string(), index.substr(0, index.size() / 2));
    EXPECT_NE(error_of(store).find("index.json: not valid JSON"), std::string::npos);

    EXPECT_NE(error_of(dir / "missing").find("index.json"), std::string::npos);
}

// A version 5 store (before the scan growth) has no grown points and reads as grown-free.
// The outline_meta.npy of a store before version 7: each outline's count and bearing only.
void KeepTwoMetaColumns(const std::string& path) {
    const std::string file = (fs::path(path) / "outline_meta.npy").string();
    const NpyArray meta = ParseNpy(ReadFile(file), file);
    ASSERT_EQ(meta.shape.size(), 2u);
    ASSERT_EQ(meta.shape[1], 7);
    std::vector<double> two;
    for (int64_t r = 0; r < meta.shape[0]; ++r) {
        two.push_back(meta.f8[size_t(7 * r)]);
        two.push_back(meta.f8[size_t(7 * r + 1)]);
    }
    WriteFileAtomic(file, NpyBytes(two, {meta.shape[0], 2}));
}

// Written as this build does, then made into a store of an older version.
std::string OlderStore(const std::string& name, int version, ObservationStore* store) {
    const fs::path dir = testing::ScratchDir(name);
    const std::string path = (dir / "s").string();
    *store = RandomStore(6, 4);
    WriteObservationStore(path, *store);
    KeepTwoMetaColumns(path);
    std::string index = ReadFile((fs::path(path) / "index.json").string());
    const std::string current = "\"format_version\": " + std::to_string(kObservationStoreVersion);
    EXPECT_NE(index.find(current), std::string::npos);
    index.replace(index.find(current), current.size(),
                  "\"format_version\": " + std::to_string(version));
    nlohmann::json index_json = nlohmann::json::parse(index);
    EXPECT_EQ(index_json["config"].erase("axis_choice"), 1u);  // no axis check before version 7
    WriteFileAtomic((fs::path(path) / "index.json").string(), index_json.dump(1));
    return path;
}

TEST(ObservationStore, AVersion6StoreReadsWithoutTheOutlines2DBoxes) {
    ObservationStore store;
    const std::string path = OlderStore("store_version6", 6, &store);
    const ObservationStore read = ReadObservationStore(path);
    EXPECT_EQ(read.config.axis_choice.min_points, 0);  // the check came with version 7
    ASSERT_EQ(read.samples.size(), store.samples.size());
    size_t outlines = 0;
    for (size_t i = 0; i < read.samples.size(); ++i) {
        for (const ClusterOutline& outline : read.samples[i].outlines) {
            for (const double angle : outline.box_angles) EXPECT_TRUE(std::isnan(angle));
            EXPECT_FALSE(outline.truncated);
            ++outlines;
        }
    }
    EXPECT_GT(outlines, 0u);
}

TEST(ObservationStore, AVersion5StoreReadsWithoutGrownPoints) {
    ObservationStore store;
    const std::string path = OlderStore("store_version5", 5, &store);
    fs::remove(fs::path(path) / "outline_grown.npy");
    fs::remove(fs::path(path) / "outline_grown_offsets.npy");
    // A version 5 configuration had no scan growth.
    nlohmann::json index_json =
        nlohmann::json::parse(ReadFile((fs::path(path) / "index.json").string()));
    ASSERT_EQ(index_json["config"]["front_choice"].erase("scan_growth"), 1u);
    WriteFileAtomic((fs::path(path) / "index.json").string(), index_json.dump(1));
    const ObservationStore read = ReadObservationStore(path);
    EXPECT_FALSE(read.config.front_choice.scan_growth.enabled());
    ASSERT_EQ(read.samples.size(), store.samples.size());
    size_t outlines = 0;
    for (size_t i = 0; i < read.samples.size(); ++i) {
        ASSERT_EQ(read.samples[i].outlines.size(), store.samples[i].outlines.size());
        for (size_t d = 0; d < read.samples[i].outlines.size(); ++d) {
            EXPECT_EQ(read.samples[i].outlines[d].grown.cols(), 0);
            EXPECT_TRUE(read.samples[i].outlines[d].points == store.samples[i].outlines[d].points);
            ++outlines;
        }
    }
    EXPECT_GT(outlines, 0u);
}

// A store whose features another configuration made (5 columns where the default describes an
// object with hundreds) is refused at the fit, not learnt from.
TEST(ObservationStore, FeaturesOfAnotherConfigurationAreRefusedAtTheFit) {
    const fs::path dir = testing::ScratchDir("store_other_features");
    WriteObservationStore((dir / "s").string(), RandomStore(20, 5));
    const ObservationStore read = ReadObservationStore((dir / "s").string());
    Detector detector(read.config);
    try {
        detector.Fit(read.samples);
        ADD_FAILURE() << "no error";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("features of another size"), std::string::npos)
            << e.what();
    }
}

}  // namespace
}  // namespace frustum3d
