// The detector through io's files: a model file and an observation store reproduce the detector
// exactly (its learned choice, confidence, front and axis checks, every class model and the
// skipped ones), older files read with their defaults, and damaged files are refused naming
// the file. The scenes: tests/support/detector_scenes (core/detector's tests use them too).

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "detector_scenes.hpp"
#include "frustum3d/io/config_json.hpp"
#include "frustum3d/io/errors.hpp"
#include "frustum3d/io/model_file.hpp"
#include "frustum3d/io/observation_store.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

using testing::TrainedDetector;

TEST(ClassSettings, ACarsConfigIsTheBaseWithoutItsClasses) {
    DetectorConfig base;
    base.classes = {"car", "pedestrian"};
    const DetectorConfig car = ClassConfig(base, "car");
    DetectorConfig base_without_classes = base;
    base_without_classes.classes.clear();
    EXPECT_EQ(DetectorConfigJson(car), DetectorConfigJson(base_without_classes));
}

TEST(ClassModels, ModelFileKeepsEveryClassModelAndTheSkippedOnes) {
    Detector detector(testing::PerClassConfig(10));
    testing::Observed train, test;
    testing::Observe(detector, "car", 30, 9, &train);
    testing::Observe(detector, "pedestrian", 30, 10, &train);
    detector.Fit(train.samples);
    testing::Observe(detector, "car", 5, 11, &test);
    testing::Observe(detector, "pedestrian", 5, 12, &test);
    const auto dir = testing::ScratchDir("class_models_file");
    const std::string path = (dir / "model.json").string();
    SaveModel(path, detector, {});
    const Detector loaded = LoadModel(path);
    ASSERT_TRUE(loaded.per_class());
    EXPECT_EQ(loaded.config().classes, detector.config().classes);
    EXPECT_EQ(loaded.models()[1].config().dbscan.eps, detector.models()[1].config().dbscan.eps);
    for (const ObjectObservation& o : test.observations) {
        const Box3D a = detector.Regress(o, 1.0).box, b = loaded.Regress(o, 1.0).box;
        EXPECT_NEAR((a.center - b.center).norm(), 0.0, 1e-9);
        EXPECT_NEAR(a.l, b.l, 1e-9);
        EXPECT_NEAR(a.yaw, b.yaw, 1e-9);
    }
    // A skipped class stays skipped, with its count.
    Detector partly(testing::PerClassConfig(10));
    std::vector<TrainingSample> samples(train.samples.begin(), train.samples.begin() + 30);
    samples.insert(samples.end(), train.samples.begin() + 30, train.samples.begin() + 33);
    partly.Fit(samples);
    SaveModel(path, partly, {});
    const Detector reloaded = LoadModel(path);
    ASSERT_EQ(reloaded.skipped().size(), 1u);
    EXPECT_EQ(reloaded.skipped()[0].detection_class, "pedestrian");
    EXPECT_EQ(reloaded.skipped()[0].objects, 3);
    EXPECT_FALSE(reloaded.Serves("pedestrian"));
    EXPECT_TRUE(reloaded.Serves("car"));
}

// The learned detection confidence: frustums whose car left no point (only clutter behind it)
// must score far below those holding their car, on held-out frames; the model file keeps it, and
// a file without one ("detection_confidence": null) scores by the point count alone.
void CheckLearnedConfidence(bool per_class) {
    std::mt19937_64 rng(5);
    const PinholeCamera camera = testing::ForwardCamera();
    DetectorConfig config = testing::FastConfig();
    if (per_class) config.classes = {"car"};
    Detector detector(config);
    // A per-class detector keeps the confidence in its class's model.
    auto confidence_of = [&](const Detector& d) -> const ClusterScorer& {
        return d.models().at(0).confidence();
    };
    std::vector<ObjectObservation> observations;
    std::vector<Box3D> boxes;
    std::vector<bool> hidden;
    while (observations.size() < 200) {
        const bool hide = observations.size() % 3 == 2;
        // The hidden cars' clutter is denser than any car: the point count alone would rank
        // those frustums first.
        testing::SyntheticFrame frame =
            testing::MakeFrame(&rng, 0.08, /*clutter=*/true, hide ? 0.02 : 0.05);
        const auto box2d = ProjectBoxToImage(frame.car, camera);
        if (!box2d) continue;
        if (hide) {  // the car is there (its 2D box) but the LiDAR has none of its points
            std::vector<Eigen::Index> kept;
            for (Eigen::Index i = 0; i < frame.points.cols(); ++i) {
                if (!BoxContains(frame.car, frame.points.col(i).cast<double>(), 0.1))
                    kept.push_back(i);
            }
            frame.points = Points(frame.points(Eigen::all, kept));
        }
        const Proposal2D proposal(0, *box2d, 1.0, per_class ? "car" : "");
        observations.push_back(detector.Observe(frame.points, {camera}, {proposal})[0]);
        boxes.push_back(frame.car);
        hidden.push_back(hide);
    }
    const size_t n_train = 150;
    std::vector<const ObjectObservation*> train(n_train);
    for (size_t i = 0; i < n_train; ++i) train[i] = &observations[i];
    detector.Fit(train, std::vector<Box3D>(boxes.begin(), boxes.begin() + n_train));
    ASSERT_TRUE(confidence_of(detector).fitted());

    const auto dir = testing::ScratchDir(per_class ? "confidence_class_model" : "confidence_model");
    const std::string path = (dir / "model.json").string();
    SaveModel(path, detector, TrainingRecord{});
    const Detector loaded = LoadModel(path);
    std::ifstream in(path);
    nlohmann::json saved = nlohmann::json::parse(in);
    // A model trained with nothing to learn the confidence from stores null.
    nlohmann::json& parts = per_class ? saved.at("class_models").at(0) : saved;
    ASSERT_FALSE(parts.at("detection_confidence").is_null());
    parts["detection_confidence"] = nullptr;
    const std::string old_path = (dir / "without.json").string();
    std::ofstream(old_path) << saved.dump();
    const Detector old = LoadModel(old_path);
    EXPECT_TRUE(confidence_of(loaded).fitted());
    EXPECT_FALSE(confidence_of(old).fitted());

    std::vector<double> shown_scores, hidden_scores;
    for (size_t i = n_train; i < observations.size(); ++i) {
        const Detection d = detector.Regress(observations[i], 1.0);
        EXPECT_EQ(loaded.Regress(observations[i], 1.0).score, d.score);
        // Without the confidence: the same box, scored by its point count alone; the confidence
        // only ever lowers that score, to no less than its floor.
        const Detection by_points = old.Regress(observations[i], 1.0);
        EXPECT_EQ(by_points.box.center, d.box.center);
        EXPECT_GT(by_points.score, 0.5);
        EXPECT_LE(d.score, by_points.score);
        EXPECT_GE(d.score, kMinConfidence * by_points.score - 1e-12);
        (hidden[i] ? hidden_scores : shown_scores).push_back(d.score);
    }
    ASSERT_GE(hidden_scores.size(), 10u);
    int ordered = 0, pairs = 0;
    for (const double h : hidden_scores) {
        for (const double v : shown_scores) {
            ordered += h < v;
            ++pairs;
        }
    }
    EXPECT_GE(ordered, pairs * 9 / 10) << ordered << " of " << pairs << " pairs ordered";
    int by_points_ordered = 0;
    for (size_t i = n_train; i < observations.size(); ++i) {
        for (size_t j = n_train; j < observations.size(); ++j) {
            if (hidden[i] && !hidden[j]) {
                by_points_ordered += old.Regress(observations[i], 1.0).score <
                                     old.Regress(observations[j], 1.0).score;
            }
        }
    }
    EXPECT_LE(by_points_ordered, pairs / 10) << "the point count alone should not tell them apart";
}

TEST(Detector, LearnedConfidenceScoresDownFrustumsWithoutTheirObject) {
    CheckLearnedConfidence(false);
}

TEST(Detector, LearnedConfidenceOfAClassModel) { CheckLearnedConfidence(true); }

// Training from an observation store: the samples of the training observations, written and read
// back, fit a detector that predicts exactly what the one fitted on the observations does; also
// with the box learners fit on the chosen cluster (every candidate described, chosen at Fit).
TEST_F(TrainedDetector, FitFromAStoreReadBackIsTheSameDetector) {
    const std::filesystem::path dir = testing::ScratchDir("detector_store");
    for (const bool on_right : {true, false}) {
        DetectorConfig config = testing::FastConfig();
        config.scorer.fit_on_right_cluster = on_right;
        Detector direct(config);
        std::vector<const ObjectObservation*> pointers;
        for (const auto& o : train_) pointers.push_back(&o);
        direct.Fit(pointers, train_boxes_);

        const Detector untrained(config);
        ObservationStore store;
        store.config = config;
        for (size_t i = 0; i < train_.size(); ++i) {
            store.objects.push_back(
                {"scene", "sample", std::to_string(i), "CAM", "car", int64_t(i), 0});
            store.samples.push_back(untrained.Sample(train_[i], train_boxes_[i]));
            if (!on_right && !train_[i].candidates.empty()) {
                EXPECT_EQ(store.samples.back().described.size(), train_[i].candidates.size());
            }
        }
        const std::string path = (dir / (on_right ? "right" : "chosen")).string();
        WriteObservationStore(path, store);
        const ObservationStore read = ReadObservationStore(path);
        Detector from_store(read.config);
        from_store.Fit(read.samples);
        // The outlines made the trip: the front check trains from the store too.
        EXPECT_TRUE(direct.models().front().front_chooser().fitted());
        EXPECT_TRUE(from_store.models().front().front_chooser().fitted());
        for (size_t i = 0; i < test_.size(); ++i) {
            const Box3D a = direct.Regress(test_[i], 1.0).box;
            const Box3D b = from_store.Regress(test_[i], 1.0).box;
            EXPECT_EQ(a.center, b.center) << i;
            EXPECT_EQ(a.yaw, b.yaw) << i;
            EXPECT_EQ(a.l, b.l) << i;
        }
    }
}

TEST_F(TrainedDetector, ModelFileReproducesTheDetector) {
    const auto dir = testing::ScratchDir("model_file");
    const std::string path = (dir / "model.json").string();
    TrainingRecord record;
    record.dataset = "synthetic";
    record.instances = 150;
    SaveModel(path, *detector_, record);
    TrainingRecord loaded_record;
    const Detector loaded = LoadModel(path, &loaded_record);
    EXPECT_EQ(loaded_record.dataset, "synthetic");
    EXPECT_EQ(loaded_record.instances, 150);
    ASSERT_TRUE(
        loaded.models().front().scorer().fitted());  // the learned cluster choice is in the file
    ASSERT_TRUE(detector_->models().front().front_chooser().fitted());
    ASSERT_TRUE(loaded.models().front().front_chooser().fitted());  // and the front check
    ASSERT_TRUE(detector_->models().front().axis_chooser().fitted());
    ASSERT_TRUE(loaded.models().front().axis_chooser().fitted());  // and the axis check
    int with_margin = 0;
    for (size_t i = 0; i < test_.size(); ++i) {
        const Detection d = detector_->Regress(test_[i], 1.0);
        EXPECT_EQ(loaded.Regress(test_[i], 1.0).heading_source, d.heading_source);
        EXPECT_NE(d.heading_source, HeadingSource::kPrior);  // every test car has points
        with_margin += d.front_margin > 0.0;
        EXPECT_EQ(loaded.Regress(test_[i], 1.0).front_margin, d.front_margin);
        const Box3D a = d.box;
        const Box3D b = loaded.Regress(test_[i], 1.0).box;
        EXPECT_NEAR((a.center - b.center).norm(), 0.0, 1e-9);
        EXPECT_NEAR(a.yaw, b.yaw, 1e-9);
        EXPECT_NEAR(a.l, b.l, 1e-9);
    }
    EXPECT_GT(with_margin, 0);  // the check ran on the held-out objects
    // The check's training copies are in the file; a file from before them reads none (they
    // only shape training) and detects alike.
    EXPECT_EQ(loaded.config().front_choice.jitter_copies, 2);
    EXPECT_EQ(loaded.config().front_choice.jitter_along, 0.5);
    EXPECT_EQ(loaded.config().front_choice.jitter_yaw, 0.15);
    {
        std::ifstream saved_in(path);
        nlohmann::json saved = nlohmann::json::parse(saved_in);
        for (const char* field :
             {"jitter_copies", "jitter_along", "jitter_yaw", "jitter_seed", "scan_growth"}) {
            ASSERT_EQ(saved.at("config").at("front_choice").erase(field), 1u) << field;
        }
        const std::string older = (dir / "older.json").string();
        std::ofstream(older) << saved.dump();
        const Detector old = LoadModel(older);
        EXPECT_EQ(old.config().front_choice.jitter_copies, 0);
        EXPECT_EQ(old.config().front_choice.jitter_along, 0.0);
        // Before the scan growth: none (its check trained on the frustum's clusters alone).
        EXPECT_FALSE(old.config().front_choice.scan_growth.enabled());
        EXPECT_EQ(loaded.config().front_choice.scan_growth.reach, ScanGrowthConfig{}.reach);
        EXPECT_EQ(loaded.config().front_choice.scan_growth.min_height,
                  ScanGrowthConfig{}.min_height);
        for (size_t i = 0; i < test_.size(); ++i) {
            EXPECT_EQ(old.Regress(test_[i], 1.0).box.yaw, loaded.Regress(test_[i], 1.0).box.yaw);
        }
        // Before the axis check (2026-12-25): none, so every axis is the learned one.
        ASSERT_EQ(saved.erase("axis_chooser"), 1u);
        ASSERT_EQ(saved.at("config").erase("axis_choice"), 1u);
        const std::string before_axis = (dir / "before_axis.json").string();
        std::ofstream(before_axis) << saved.dump();
        const Detector no_axis = LoadModel(before_axis);
        EXPECT_EQ(no_axis.config().axis_choice.min_points, 0);
        EXPECT_FALSE(no_axis.models().front().axis_chooser().fitted());
        for (size_t i = 0; i < test_.size(); ++i) {
            EXPECT_EQ(no_axis.Regress(test_[i], 1.0).heading_source, HeadingSource::kLearned);
        }
        // Before the local ground (session 21): the cells' settings take their defaults.
        ASSERT_EQ(saved.at("config").at("ground").erase("local"), 1u);
        const std::string before_local = (dir / "before_local.json").string();
        std::ofstream(before_local) << saved.dump();
        const GroundConfig ground = LoadModel(before_local).config().ground;
        EXPECT_EQ(ground.method, GroundConfig::Method::kRansac);
        EXPECT_EQ(ground.local.cell_size, GroundConfig::Local{}.cell_size);
        EXPECT_EQ(ground.local.max_cell_points, GroundConfig::Local{}.max_cell_points);
    }

    // Damaged files are clear errors naming the file.
    std::ifstream in(path);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    auto expect_error = [&](const std::string& content, const std::string& fragment) {
        const std::string bad = (dir / "bad.json").string();
        std::ofstream(bad) << content;
        try {
            LoadModel(bad);
            ADD_FAILURE() << "no error for " << fragment;
        } catch (const DatasetError& e) {
            EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
        }
    };
    expect_error(text.substr(0, text.size() / 2), "not valid JSON");
    std::string other_version = text;
    const size_t at =
        other_version.find("\"format_version\":" + std::to_string(kModelFormatVersion));
    ASSERT_NE(at, std::string::npos);
    other_version.replace(at, 18, "\"format_version\":99");
    expect_error(other_version, "version 99");
    // An older file (version 3 had no boosted-trees settings) asks to retrain.
    other_version.replace(at, 19, "\"format_version\":3");
    expect_error(other_version, "retrain with this build");
    std::string no_eps = text;
    no_eps.replace(no_eps.find("\"eps\":"), 6, "\"ep5\":");
    expect_error(no_eps, "config field 'dbscan/eps' is missing");
    std::string unknown_learner = text;
    unknown_learner.replace(unknown_learner.find("\"learner\":\"svr\""), 15, "\"learner\":\"rvs\"");
    expect_error(unknown_learner, "unknown learner 'rvs'");
    expect_error("{\"format\":\"something-else\"}", "not a frustum3d model");
    std::string broken = text;
    broken.replace(broken.find("\"rho\":"), 6, "\"rh0\":");
    expect_error(broken, "damaged");
    // A cluster scorer whose cue scaler lost its values is damaged too.
    std::string bad_scorer = text;
    const size_t scorer_at = bad_scorer.find("\"cluster_scorer\":{");
    ASSERT_NE(scorer_at, std::string::npos);
    bad_scorer.replace(bad_scorer.find("\"mean\":", scorer_at), 7, "\"maen\":");
    expect_error(bad_scorer, "damaged");
    // Local ground cells of no size: refused on loading, not at the first frame.
    std::string no_cells = text;
    const size_t cells_at = no_cells.find("\"cell_size\":5.0");
    ASSERT_NE(cells_at, std::string::npos);
    no_cells.replace(cells_at, std::string("\"cell_size\":5.0").size(), "\"cell_size\":0.0");
    expect_error(no_cells, "cell_size");
    EXPECT_THROW(LoadModel((dir / "missing.json").string()), DatasetError);
}

}  // namespace
}  // namespace frustum3d
