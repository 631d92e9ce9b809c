// The detector configuration's JSON schema: the round trip, and --set's path assignments.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "frustum3d/io/config_json.hpp"

namespace frustum3d {
namespace {

std::string ErrorOf(const DetectorConfig& config, const std::vector<std::string>& settings) {
    try {
        WithSettings(config, settings);
    } catch (const std::invalid_argument& e) {
        return e.what();
    }
    return "";
}

TEST(ConfigJson, RoundTripKeepsEveryField) {
    DetectorConfig config = DetectorConfig::Paper();
    config.ground.local.min_points = 40;
    config.dbscan.eps = 0.77;
    const std::string json = DetectorConfigJson(config);
    EXPECT_EQ(DetectorConfigJson(DetectorConfigFromJson(json)), json);
}

// Model files of format 8 written before the heading snap and the truncated-box crop were removed
// hold their fields: off, they read as the same configuration; on, they are refused by name.
TEST(ConfigJson, RetiredSettingsReadWhenOffAndAreRefusedWhenOn) {
    const DetectorConfig base;
    nlohmann::json old = nlohmann::json::parse(DetectorConfigJson(base));
    old["frustum"]["truncated_extension"] = 0.0;
    old["heading_snap"] = {{"max_difference_deg", 0.0}, {"min_points", 20}};
    EXPECT_EQ(DetectorConfigJson(DetectorConfigFromJson(old.dump())), DetectorConfigJson(base));
    nlohmann::json snapped = old;
    snapped["heading_snap"]["max_difference_deg"] = 30.0;
    try {
        DetectorConfigFromJson(snapped.dump());
        ADD_FAILURE() << "a heading snap was read";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("heading_snap/max_difference_deg"), std::string::npos)
            << e.what();
        EXPECT_NE(std::string(e.what()).find("removed"), std::string::npos) << e.what();
    }
    nlohmann::json extended = old;
    extended["frustum"]["truncated_extension"] = 1;
    EXPECT_THROW(DetectorConfigFromJson(extended.dump()), std::invalid_argument);
    nlohmann::json amodal = old;
    amodal["regression"]["centre"] = "amodal-offset";
    EXPECT_THROW(DetectorConfigFromJson(amodal.dump()), std::invalid_argument);
}

TEST(ConfigJson, SettingsChangeTheirFieldOnly) {
    const DetectorConfig base;
    EXPECT_EQ(DetectorConfigJson(WithSettings(base, {})), DetectorConfigJson(base));
    const DetectorConfig set =
        WithSettings(base, {"ground/local/min_points=30", "dbscan/min_samples=7",
                            "ground/method=local", "scorer/fit_on_right_cluster=false",
                            "features/blocks=[\"grid\", \"ray\"]", "regression/learner/svr/C=2"});
    EXPECT_EQ(set.ground.local.min_points, 30);
    EXPECT_EQ(set.dbscan.min_samples, 7);
    EXPECT_EQ(set.ground.method, GroundConfig::Method::kLocal);
    EXPECT_FALSE(set.scorer.fit_on_right_cluster);
    EXPECT_EQ(set.features.blocks, (std::vector<std::string>{"grid", "ray"}));
    EXPECT_DOUBLE_EQ(set.regression.learner.svr.C, 2.0);
    // Nothing else moved.
    DetectorConfig expected = base;
    expected.ground.local.min_points = 30;
    expected.dbscan.min_samples = 7;
    expected.ground.method = GroundConfig::Method::kLocal;
    expected.scorer.fit_on_right_cluster = false;
    expected.features.blocks = {"grid", "ray"};
    expected.regression.learner.svr.C = 2.0;
    EXPECT_EQ(DetectorConfigJson(set), DetectorConfigJson(expected));
    // Later assignments win; an integer is a number for a real-valued field.
    EXPECT_DOUBLE_EQ(WithSettings(base, {"dbscan/eps=1", "dbscan/eps=0.5"}).dbscan.eps, 0.5);
}

TEST(ConfigJson, BadSettingsNameTheAssignment) {
    const DetectorConfig base;
    EXPECT_NE(ErrorOf(base, {"ground/local/min_points"}).find("expected PATH=VALUE"),
              std::string::npos);
    EXPECT_NE(ErrorOf(base, {"=3"}).find("expected PATH=VALUE"), std::string::npos);
    EXPECT_NE(
        ErrorOf(base, {"ground/local/min_pionts=1"}).find("no setting ground/local/min_pionts"),
        std::string::npos);
    EXPECT_NE(ErrorOf(base, {"ground=1"}).find("no setting ground"), std::string::npos);
    EXPECT_NE(ErrorOf(base, {"dbscan/eps=near"}).find("expected a value of type number"),
              std::string::npos);
    EXPECT_NE(ErrorOf(base, {"dbscan/min_samples=2.5"}).find("expected an integer"),
              std::string::npos);
    EXPECT_NE(ErrorOf(base, {"ground/method=7"}).find("expected a value of type string"),
              std::string::npos);
    const std::string unknown = ErrorOf(base, {"ground/method=bogus"});
    EXPECT_NE(unknown.find("ground/method=bogus"), std::string::npos) << unknown;
    EXPECT_NE(unknown.find("ransac"), std::string::npos) << unknown;  // the choices
    EXPECT_NE(ErrorOf(base, {"features/blocks=3"}).find("expected a value of type array"),
              std::string::npos);
}

}  // namespace
}  // namespace frustum3d
