// Per-class detectors: class-aware settings, each proposal sent to its class's model, each model
// fitted on its class's objects, classes with too few objects skipped and named (the model file
// keeping all of it: tests/io/test_detector_files.cpp). Synthetic frames: flat ground and one
// object (a car-sized or a pedestrian-sized box with points on its faces towards the sensor) seen
// by one camera.

#include <gtest/gtest.h>

#include <random>
#include <string>

#include "detector_scenes.hpp"
#include "frustum3d/core/detector/class_settings.hpp"
#include "frustum3d/core/detector/detector.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

using testing::ForwardCamera;
using testing::Observe;
using testing::Observed;
using testing::PerClassConfig;

TEST(ClassSettings, SmallClassesGetTheirOwnSegmentationAndCarsKeepTheDetectors) {
    DetectorConfig base;
    base.classes = {"car", "pedestrian"};
    const DetectorConfig car = ClassConfig(base, "car");
    // A car's config is the base's without the classes: tests/io/test_detector_files.cpp.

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
    const testing::ObjectScene frame = testing::MakeObjectFrame(&rng, TypicalSize("car"), 0.08);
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

}  // namespace
}  // namespace frustum3d
