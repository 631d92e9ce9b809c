// The detector's named options: every one writes a setting of the schema, takes its default as
// the schema has it, and refuses what it should, naming itself.

#include <gtest/gtest.h>

#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "frustum3d/io/config_json.hpp"
#include "frustum3d/io/detector_options.hpp"

namespace frustum3d {
namespace {

std::string ErrorOf(const std::vector<std::pair<std::string, std::string>>& options) {
    try {
        WithOptions(DetectorConfig{}, options);
    } catch (const std::invalid_argument& e) {
        return e.what();
    }
    return "";
}

TEST(DetectorOptions, EveryOptionWritesASettingOfTheSchemaAndItsDefaultIsTheSchemas) {
    const DetectorConfig defaults;
    std::set<std::string> names;
    for (const DetectorOption& option : DetectorOptions()) {
        EXPECT_TRUE(names.insert(option.name).second) << "twice: " << option.name;
        EXPECT_FALSE(option.help.empty()) << option.name;
        // The default value, given back, changes nothing; a flag is checked below.
        if (option.IsFlag()) continue;
        const std::string text = ValueText(option, defaults);
        DetectorConfig same;
        ASSERT_NO_THROW(same = WithOptions(defaults, {{option.name, text}}))
            << option.name << " " << text;
        EXPECT_EQ(DetectorConfigJson(same), DetectorConfigJson(defaults)) << option.name;
    }
    EXPECT_GE(names.size(), 40u);
}

TEST(DetectorOptions, ValuesLandOnTheirSettings) {
    const DetectorConfig set = WithOptions(DetectorConfig{}, {{"eps", "0.5"},
                                                              {"ground", "local"},
                                                              {"fit-cluster", "chosen"},
                                                              {"features", "grid,ray"},
                                                              {"front-check-grow-all", ""},
                                                              {"grid-search", ""},
                                                              {"no-class-settings", ""},
                                                              {"gbdt-depth", "3"}});
    EXPECT_EQ(set.dbscan.eps, 0.5);
    EXPECT_EQ(set.ground.method, GroundConfig::Method::kLocal);
    EXPECT_FALSE(set.scorer.fit_on_right_cluster);
    EXPECT_EQ(set.features.blocks, (std::vector<std::string>{"grid", "ray"}));
    EXPECT_FALSE(set.front_choice.scan_growth.truncated_only);
    EXPECT_TRUE(set.regression.learner.grid_search);
    EXPECT_FALSE(set.class_settings);
    EXPECT_EQ(set.regression.learner.gbdt.max_depth, 3);
    // "paper" is the feature list's own alias.
    EXPECT_EQ(WithOptions(DetectorConfig{}, {{"features", "paper"}}).features.blocks,
              (std::vector<std::string>{"esf", "statistics"}));
}

TEST(DetectorOptions, RefusedValuesNameTheOption) {
    EXPECT_EQ(ErrorOf({{"eps", "0"}}), "--eps 0: expected more than 0");
    EXPECT_EQ(ErrorOf({{"split-eps-ratio", "1.5"}}),
              "--split-eps-ratio 1.5: expected at most 0.99");
    EXPECT_EQ(ErrorOf({{"esf-grid", "1"}}), "--esf-grid 1: expected at least 2");
    EXPECT_EQ(ErrorOf({{"eps", "nan"}}), "--eps nan: expected a number");
    EXPECT_NE(ErrorOf({{"ground", "flat"}}).find("--ground flat: expected one of ransac"),
              std::string::npos);
    EXPECT_NE(ErrorOf({{"features", "grid,nope"}}).find("unknown feature block 'nope'"),
              std::string::npos);
    // The schema's type: an integer setting takes no fraction.
    EXPECT_NE(ErrorOf({{"min-samples", "2.5"}}).find("expected an integer"), std::string::npos);
    EXPECT_NE(ErrorOf({{"epz", "1"}}).find("no detector option 'epz'"), std::string::npos);
}

TEST(DetectorOptions, HelpKindsShowTypeAndRange) {
    EXPECT_EQ(ValueKind(DetectorOptionNamed("eps")), "FLOAT:>0");
    EXPECT_EQ(ValueKind(DetectorOptionNamed("split-eps-ratio")), "FLOAT:[0,0.99]");
    EXPECT_EQ(ValueKind(DetectorOptionNamed("min-samples")), "INT:>=1");
    EXPECT_EQ(ValueKind(DetectorOptionNamed("ground")), "TEXT");
    EXPECT_EQ(ValueKind(DetectorOptionNamed("grid-search")), "");
    EXPECT_EQ(ValueText(DetectorOptionNamed("fit-cluster"), DetectorConfig{}), "right");
}

TEST(DetectorOptions, TrainingSettingsAreStepFoursOnly) {
    for (const char* path :
         {"regression/learner/kind", "scorer/learner/kind", "box_fit/min_share",
          "projection_fit/max_points", "axis_choice/min_points", "min_class_objects"}) {
        EXPECT_TRUE(IsTrainingSetting(path)) << path;
    }
    for (const char* path : {"dbscan/eps", "features/blocks", "ground/method", "frame",
                             "front_choice/min_points", "min_class_objects_x"}) {
        EXPECT_FALSE(IsTrainingSetting(path)) << path;
    }
}

}  // namespace
}  // namespace frustum3d
