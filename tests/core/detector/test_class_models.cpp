// Per-class detectors: class-aware settings, each proposal sent to its class's model, each model
// fitted on its class's objects, classes with too few objects skipped and named, and the model
// file keeping all of it. Synthetic frames: flat ground and one object (a car-sized or a
// pedestrian-sized box with points on its faces towards the sensor) seen by one camera.

#include <gtest/gtest.h>

#include <random>
#include <string>

#include "frustum3d/core/detector/class_settings.hpp"
#include "frustum3d/core/detector/detector.hpp"
#include "frustum3d/io/config_json.hpp"
#include "frustum3d/io/model_file.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

using testing::ForwardCamera;

struct ObjectFrame {
    Points points;
    Box3D box;
};

// Ground at z = -1.8 and one box of the given size range whose sensor-facing faces carry points
// every `spacing` metres.
ObjectFrame MakeObjectFrame(std::mt19937_64* rng, const ClassSize& size, double spacing) {
    std::uniform_real_distribution<double> depth(8.0, 20.0), lateral(-3.0, 3.0), yaw(-3.0, 3.0),
        scale(0.9, 1.1);
    ObjectFrame frame;
    Box3D& box = frame.box;
    box.w = size.w * scale(*rng);
    box.l = size.l * scale(*rng);
    box.h = size.h * scale(*rng);
    box.center = {depth(*rng), lateral(*rng), -1.8 + box.h / 2};
    box.yaw = yaw(*rng);
    std::vector<Eigen::Vector3f> points;
    for (double x = 2.0; x < 30.0; x += 0.25)
        for (double y = -10.0; y < 10.0; y += 0.25) {
            const Eigen::Vector3d p(x, y, -1.8);
            if (!BoxContains(box, p, 0.05)) points.push_back(p.cast<float>());
        }
    const double c = std::cos(box.yaw), s = std::sin(box.yaw);
    for (double u = -0.5; u <= 0.5; u += spacing / std::max(box.l, box.w))
        for (double v = -0.5; v <= 0.5; v += spacing / box.h)
            for (double side : {-1.0, 1.0}) {
                const Eigen::Vector2d faces[2] = {{u * box.l, side * box.w / 2},
                                                  {side * box.l / 2, u * box.w}};
                const Eigen::Vector2d normals[2] = {{-s * side, c * side}, {c * side, s * side}};
                for (int f = 0; f < 2; ++f) {
                    const Eigen::Vector3d p(box.center.x() + c * faces[f].x() - s * faces[f].y(),
                                            box.center.y() + s * faces[f].x() + c * faces[f].y(),
                                            box.center.z() + v * box.h);
                    if (normals[f].dot(p.head<2>()) < 0.0) points.push_back(p.cast<float>());
                }
            }
    frame.points.resize(3, Eigen::Index(points.size()));
    for (size_t i = 0; i < points.size(); ++i) frame.points.col(Eigen::Index(i)) = points[i];
    return frame;
}

DetectorConfig PerClassConfig(int min_class_objects) {
    DetectorConfig config;
    config.features.esf.samples = 500;
    config.regression.threads = 2;
    config.classes = {"car", "pedestrian"};
    config.min_class_objects = min_class_objects;
    return config;
}

struct Observed {
    std::vector<TrainingSample> samples;
    std::vector<ObjectObservation> observations;
    std::vector<Box3D> boxes;
};

// `n` objects of `detection_class` observed by `detector` (and sampled for training).
void Observe(const Detector& detector, const std::string& detection_class, int n, uint64_t seed,
             Observed* out) {
    std::mt19937_64 rng(seed);
    const PinholeCamera camera = ForwardCamera();
    const double spacing = detection_class == "car" ? 0.08 : 0.05;
    for (int made = 0; made < n;) {
        const ObjectFrame frame = MakeObjectFrame(&rng, TypicalSize(detection_class), spacing);
        const auto box2d = ProjectBoxToImage(frame.box, camera);
        if (!box2d) continue;
        ObjectObservation o =
            detector.Observe(frame.points, {camera}, {{0, *box2d, 1.0, detection_class}})[0];
        out->samples.push_back(detector.Sample(o, frame.box));
        out->observations.push_back(std::move(o));
        out->boxes.push_back(frame.box);
        ++made;
    }
}

TEST(ClassSettings, SmallClassesGetTheirOwnSegmentationAndCarsKeepTheDetectors) {
    DetectorConfig base;
    base.classes = {"car", "pedestrian"};
    const DetectorConfig car = ClassConfig(base, "car");
    DetectorConfig base_without_classes = base;
    base_without_classes.classes.clear();
    EXPECT_EQ(DetectorConfigJson(car), DetectorConfigJson(base_without_classes));

    const DetectorConfig pedestrian = ClassConfig(base, "pedestrian");
    EXPECT_TRUE(pedestrian.classes.empty());
    EXPECT_LT(pedestrian.dbscan.eps, 1.0);  // apart from the neighbour in a crowd
    EXPECT_LT(pedestrian.dbscan.min_samples, base.dbscan.min_samples);
    EXPECT_LE(pedestrian.dbscan.min_samples_far, pedestrian.dbscan.min_samples);
    EXPECT_LT(pedestrian.anchor_length, 1.0);
    const DetectorConfig cone = ClassConfig(base, "traffic_cone");
    EXPECT_LT(cone.dbscan.eps, pedestrian.dbscan.eps);
    // Vehicles keep the detector's segmentation, with their own size anchor.
    const DetectorConfig bus = ClassConfig(base, "bus");
    EXPECT_EQ(bus.dbscan.eps, base.dbscan.eps);
    EXPECT_EQ(bus.dbscan.min_samples, base.dbscan.min_samples);
    EXPECT_GT(bus.anchor_length, 9.0);
    // Off: every class as the base.
    base.class_settings = false;
    EXPECT_EQ(ClassConfig(base, "traffic_cone").dbscan.eps, base.dbscan.eps);
    // Every detection class has a size; an unknown class gets a car's.
    EXPECT_NEAR(TypicalSize("pedestrian").h, 1.76, 1e-9);
    EXPECT_GT(TypicalSize("barrier").w, TypicalSize("barrier").l);  // wide and thin
    EXPECT_EQ(TypicalSize("tram").l, TypicalSize("car").l);
}

TEST(ClassModels, EachProposalGoesToItsClassModelAndGetsItsClassSize) {
    Detector detector(PerClassConfig(10));
    ASSERT_TRUE(detector.per_class());
    ASSERT_EQ(detector.models().size(), 2u);
    EXPECT_LT(detector.models()[1].config().dbscan.eps, 1.0);  // the pedestrian's settings
    EXPECT_TRUE(detector.Serves("car") && detector.Serves("pedestrian"));
    EXPECT_FALSE(detector.Serves("bus"));
    Observed train, test_cars, test_people;
    Observe(detector, "car", 40, 1, &train);
    Observe(detector, "pedestrian", 40, 2, &train);
    Observe(detector, "car", 10, 3, &test_cars);
    Observe(detector, "pedestrian", 10, 4, &test_people);
    EXPECT_EQ(train.observations.front().class_model, 0);
    EXPECT_EQ(train.observations.back().class_model, 1);
    EXPECT_EQ(train.samples.back().detection_class, "pedestrian");
    detector.Fit(train.samples);
    ASSERT_TRUE(detector.fitted());
    EXPECT_TRUE(detector.skipped().empty());
    EXPECT_EQ(TrainedModels(detector).size(), 2u);
    // Each model learned its own class: a pedestrian's box is pedestrian-sized, a car's car-sized,
    // and both land on the object.
    for (const auto* set : {&test_cars, &test_people}) {
        for (size_t i = 0; i < set->observations.size(); ++i) {
            const Box3D box = detector.Regress(set->observations[i], 1.0).box;
            const Box3D& truth = set->boxes[i];
            EXPECT_NEAR(box.l, truth.l, 0.35 * truth.l) << i;
            EXPECT_NEAR(box.h, truth.h, 0.2 * truth.h) << i;
            EXPECT_LT((box.center - truth.center).head<2>().norm(), 0.5 * truth.l + 0.3) << i;
        }
    }
}

TEST(ClassModels, AClassWithTooFewObjectsIsSkippedAndNamed) {
    Detector detector(PerClassConfig(10));
    Observed train, people;
    Observe(detector, "car", 30, 5, &train);
    Observe(detector, "pedestrian", 4, 6, &people);
    for (const TrainingSample& s : people.samples) train.samples.push_back(s);
    detector.Fit(train.samples);
    ASSERT_EQ(detector.skipped().size(), 1u);
    EXPECT_EQ(detector.skipped()[0].detection_class, "pedestrian");
    EXPECT_EQ(detector.skipped()[0].objects, 4);
    EXPECT_TRUE(detector.Serves("car"));
    EXPECT_FALSE(detector.Serves("pedestrian"));
    EXPECT_EQ(TrainedModels(detector).size(), 1u);
    EXPECT_THROW(detector.Regress(people.observations[0], 1.0), std::logic_error);
    // A class the detector has no model of is an error naming the classes it has.
    const PinholeCamera camera = ForwardCamera();
    try {
        detector.Observe(Points(3, 0), {camera}, {{0, {700, 400, 900, 500}, 1.0, "bus"}});
        ADD_FAILURE() << "no error for a class without a model";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("'bus'"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("car, pedestrian"), std::string::npos) << e.what();
    }
    // With no class trainable the fit says so, with the counts.
    Detector few(PerClassConfig(50));
    try {
        few.Fit(train.samples);
        ADD_FAILURE() << "no error without a trainable class";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("car 30, pedestrian 4"), std::string::npos)
            << e.what();
    }
    EXPECT_FALSE(few.fitted());
}

TEST(ClassModels, OneClassTrainsOnAnyCountAndTakesProposalsWithoutAClass) {
    DetectorConfig config = PerClassConfig(30);
    config.classes = {"car"};
    Detector detector(config);
    Observed train;
    Observe(detector, "car", 8, 7, &train);
    detector.Fit(train.samples);  // 8 < 30, but the only class
    EXPECT_TRUE(detector.fitted());
    const PinholeCamera camera = ForwardCamera();
    std::mt19937_64 rng(8);
    const ObjectFrame frame = MakeObjectFrame(&rng, TypicalSize("car"), 0.08);
    const auto box2d = ProjectBoxToImage(frame.box, camera);
    ASSERT_TRUE(box2d);
    const auto observed = detector.Observe(frame.points, {camera}, {{0, *box2d, 1.0}});
    EXPECT_EQ(observed[0].class_model, 0);
    EXPECT_NO_THROW(detector.Regress(observed[0], 1.0));
}

TEST(ClassModels, BadClassListsAreRefused) {
    DetectorConfig config;
    config.classes = {"car", "car"};
    EXPECT_THROW(Detector{config}, std::invalid_argument);
    config.classes = {"car", ""};
    EXPECT_THROW(Detector{config}, std::invalid_argument);
    config.classes = {"car"};
    EXPECT_THROW(Detector(config, std::vector<ClassModel>{}, {}), std::invalid_argument);
}

TEST(ClassModels, ModelFileKeepsEveryClassModelAndTheSkippedOnes) {
    Detector detector(PerClassConfig(10));
    Observed train, test;
    Observe(detector, "car", 30, 9, &train);
    Observe(detector, "pedestrian", 30, 10, &train);
    detector.Fit(train.samples);
    Observe(detector, "car", 5, 11, &test);
    Observe(detector, "pedestrian", 5, 12, &test);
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
    Detector partly(PerClassConfig(10));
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

}  // namespace
}  // namespace frustum3d
