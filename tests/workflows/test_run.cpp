// The run API (workflows/run.hpp): what training from a store may change, and the protocols'
// names.

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "frustum3d/workflows/run.hpp"

namespace frustum3d {
namespace {

std::string ErrorOf(const DetectorConfig& store, const std::vector<std::string>& settings) {
    try {
        StoreTrainingConfig(store, settings, 1);
    } catch (const std::invalid_argument& e) {
        return e.what();
    }
    return "";
}

TEST(Run, StoreTrainingChangesStepFourOnly) {
    const DetectorConfig store;
    const DetectorConfig trained = StoreTrainingConfig(
        store, {"regression/learner/kind=gbdt", "box_fit/min_share=0.5", "min_class_objects=3"}, 3);
    EXPECT_EQ(trained.regression.learner.kind, "gbdt");
    EXPECT_EQ(trained.box_fit.min_share, 0.5);
    EXPECT_EQ(trained.min_class_objects, 3);
    EXPECT_EQ(trained.regression.threads, 3);
    EXPECT_EQ(trained.dbscan.eps, store.dbscan.eps);
    EXPECT_NE(ErrorOf(store, {"dbscan/eps=0.3"}).find("fixed by the observation store"),
              std::string::npos);
    EXPECT_NE(ErrorOf(store, {"features/blocks=[\"grid\"]"}).find("fixed by the observation store"),
              std::string::npos);
}

TEST(Run, TheAxisCheckNeedsAStoreWithOutlines) {
    DetectorConfig store;
    store.front_choice.min_points = 0;
    store.axis_choice.min_points = 0;  // observed with both checks off: no outlines kept
    EXPECT_NE(ErrorOf(store, {"axis_choice/min_points=5"}).find("needs outlines"),
              std::string::npos);
    EXPECT_EQ(ErrorOf(store, {"axis_choice/min_points=0"}), "");
    EXPECT_EQ(ErrorOf(DetectorConfig{}, {"axis_choice/min_points=8"}), "");
}

TEST(Run, ProtocolsByName) {
    for (const std::string& name : ProtocolNames()) EXPECT_NO_THROW(ProtocolKindOf(name));
    EXPECT_EQ(ProtocolKindOf("time"), ProtocolConfig::Kind::kTime);
    EXPECT_THROW(ProtocolKindOf("random"), std::invalid_argument);
}

}  // namespace
}  // namespace frustum3d
