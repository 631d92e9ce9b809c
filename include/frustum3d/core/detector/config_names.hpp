#pragma once
// The names of every enumerated detector option, in one place: the CLI parses them, the model
// file and the metrics JSON write them, and the report shows them.

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "frustum3d/core/detector/detector_config.hpp"
#include "frustum3d/core/geometry/lshape.hpp"
#include "frustum3d/core/learners/box_regressor.hpp"
#include "frustum3d/core/segmentation/cluster_choice.hpp"
#include "frustum3d/core/segmentation/dbscan.hpp"
#include "frustum3d/core/segmentation/ground.hpp"

namespace frustum3d {

template <typename Enum>
struct EnumName {
    Enum value;
    std::string_view name;
};

inline constexpr EnumName<GroundConfig::Method> kGroundMethodNames[] = {
    {GroundConfig::Method::kRansac, "ransac"},
    {GroundConfig::Method::kLocal, "local"},
    {GroundConfig::Method::kNone, "none"}};
inline constexpr EnumName<DbscanConfig::Algorithm> kDbscanAlgorithmNames[] = {
    {DbscanConfig::Algorithm::kGrid, "grid"}, {DbscanConfig::Algorithm::kKdTree, "kdtree"}};
inline constexpr EnumName<ClusterChoiceConfig::Rule> kClusterRuleNames[] = {
    {ClusterChoiceConfig::Rule::kLargest, "largest"},
    {ClusterChoiceConfig::Rule::kNearestToAxis, "nearest-to-axis"},
    {ClusterChoiceConfig::Rule::kLearned, "learned"}};
inline constexpr EnumName<BoxRegressorConfig::Centre> kCentreNames[] = {
    {BoxRegressorConfig::Centre::kAbsolute, "absolute"},
    {BoxRegressorConfig::Centre::kClusterOffset, "cluster-offset"}};
inline constexpr EnumName<ObjectFrame> kObjectFrameNames[] = {{ObjectFrame::kLidar, "lidar"},
                                                              {ObjectFrame::kObject, "object"}};
inline constexpr EnumName<BoxRegressorConfig::Yaw> kYawNames[] = {
    {BoxRegressorConfig::Yaw::kRaw, "raw"},
    {BoxRegressorConfig::Yaw::kSinCos, "sin-cos"},
    {BoxRegressorConfig::Yaw::kAxis, "axis"}};

inline constexpr EnumName<LShapeConfig::Criterion> kLShapeCriterionNames[] = {
    {LShapeConfig::Criterion::kArea, "area"},
    {LShapeConfig::Criterion::kCloseness, "closeness"},
    {LShapeConfig::Criterion::kVariance, "variance"}};

/// The name of an enum value in its table.
template <typename Enum, size_t N>
std::string NameOf(Enum value, const EnumName<Enum> (&names)[N]) {
    for (const auto& entry : names) {
        if (entry.value == value) return std::string(entry.name);
    }
    throw std::logic_error("enum value without a name");
}

/// Every name of a table, in order (for option checks and messages).
template <typename Enum, size_t N>
std::vector<std::string> NamesOf(const EnumName<Enum> (&names)[N]) {
    std::vector<std::string> out;
    for (const auto& entry : names) out.emplace_back(entry.name);
    return out;
}

/// The enum value of a name; throws std::invalid_argument naming the choices for another name.
template <typename Enum, size_t N>
Enum ValueOf(std::string_view name, const EnumName<Enum> (&names)[N]) {
    std::string choices;
    for (const auto& entry : names) {
        if (name == entry.name) return entry.value;
        choices += std::string(choices.empty() ? "" : ", ") + std::string(entry.name);
    }
    throw std::invalid_argument("unknown option value '" + std::string(name) +
                                "' (choices: " + choices + ")");
}

}  // namespace frustum3d
