#include "frustum3d/proposals/class_map.hpp"

#include <array>
#include <set>
#include <stdexcept>
#include <utility>

#include "frustum3d/core/base/text.hpp"
#include "frustum3d/core/detector/detection_classes.hpp"

namespace frustum3d {
namespace {

struct CocoCategory {
    int id;
    const char* name;
};

// The 80 COCO categories with their ids (ids 12, 26, 29, 30, 45, 66, 68, 69, 71 and 83 are unused).
constexpr std::array<CocoCategory, 80> kCoco = {{
    {1, "person"},         {2, "bicycle"},       {3, "car"},
    {4, "motorcycle"},     {5, "airplane"},      {6, "bus"},
    {7, "train"},          {8, "truck"},         {9, "boat"},
    {10, "traffic light"}, {11, "fire hydrant"}, {13, "stop sign"},
    {14, "parking meter"}, {15, "bench"},        {16, "bird"},
    {17, "cat"},           {18, "dog"},          {19, "horse"},
    {20, "sheep"},         {21, "cow"},          {22, "elephant"},
    {23, "bear"},          {24, "zebra"},        {25, "giraffe"},
    {27, "backpack"},      {28, "umbrella"},     {31, "handbag"},
    {32, "tie"},           {33, "suitcase"},     {34, "frisbee"},
    {35, "skis"},          {36, "snowboard"},    {37, "sports ball"},
    {38, "kite"},          {39, "baseball bat"}, {40, "baseball glove"},
    {41, "skateboard"},    {42, "surfboard"},    {43, "tennis racket"},
    {44, "bottle"},        {46, "wine glass"},   {47, "cup"},
    {48, "fork"},          {49, "knife"},        {50, "spoon"},
    {51, "bowl"},          {52, "banana"},       {53, "apple"},
    {54, "sandwich"},      {55, "orange"},       {56, "broccoli"},
    {57, "carrot"},        {58, "hot dog"},      {59, "pizza"},
    {60, "donut"},         {61, "cake"},         {62, "chair"},
    {63, "couch"},         {64, "potted plant"}, {65, "bed"},
    {67, "dining table"},  {70, "toilet"},       {72, "tv"},
    {73, "laptop"},        {74, "mouse"},        {75, "remote"},
    {76, "keyboard"},      {77, "cell phone"},   {78, "microwave"},
    {79, "oven"},          {80, "toaster"},      {81, "sink"},
    {82, "refrigerator"},  {84, "book"},         {85, "clock"},
    {86, "vase"},          {87, "scissors"},     {88, "teddy bear"},
    {89, "hair drier"},    {90, "toothbrush"},
}};

}  // namespace

const std::vector<std::string>& CocoClassNames() {
    static const std::vector<std::string> names = [] {
        std::vector<std::string> out;
        for (const CocoCategory& category : kCoco) out.emplace_back(category.name);
        return out;
    }();
    return names;
}

int CocoCategoryId(std::string_view name) {
    for (const CocoCategory& category : kCoco) {
        if (name == category.name) return category.id;
    }
    return -1;
}

std::string CocoCategoryName(int category_id) {
    for (const CocoCategory& category : kCoco) {
        if (category.id == category_id) return category.name;
    }
    return {};
}

ClassMap ClassMap::Defaults() {
    ClassMap map;
    for (std::string_view name : kDetectionClasses) map.Set(name, name);
    const std::pair<const char*, const char*> defaults[] = {
        // COCO (and Darknet's coco.names spelling "motorbike").
        {"car", "car"},
        {"truck", "truck"},
        {"bus", "bus"},
        {"motorcycle", "motorcycle"},
        {"motorbike", "motorcycle"},
        {"bicycle", "bicycle"},
        {"person", "pedestrian"},
        // KITTI.
        {"Car", "car"},
        {"Pedestrian", "pedestrian"},
        {"Cyclist", "bicycle"},
        {"Truck", "truck"},
    };
    for (const auto& [name, detection_class] : defaults) map.Set(name, detection_class);
    return map;
}

ClassMap ClassMap::FromSpec(std::string_view spec) {
    ClassMap map = Defaults();
    map.Apply(spec);
    return map;
}

void ClassMap::Apply(std::string_view spec) {
    std::set<std::string, std::less<>> names;  // of this spec: a second mapping is a typo
    while (!Trim(spec).empty()) {
        const size_t comma = spec.find(',');
        const std::string_view entry = Trim(spec.substr(0, comma));
        spec = comma == std::string_view::npos ? std::string_view() : spec.substr(comma + 1);
        if (entry.empty()) continue;
        const size_t equals = entry.find('=');
        if (equals == std::string_view::npos) {
            throw std::invalid_argument("class map entry '" + std::string(entry) +
                                        "' is not name=class");
        }
        const std::string_view name = Trim(entry.substr(0, equals));
        const std::string_view detection_class = Trim(entry.substr(equals + 1));
        if (name.empty()) {
            throw std::invalid_argument("class map entry '" + std::string(entry) +
                                        "' has an empty name");
        }
        if (!names.emplace(name).second) {
            throw std::invalid_argument("class map entry '" + std::string(entry) + "': '" +
                                        std::string(name) + "' is mapped twice");
        }
        try {
            Set(name, detection_class);
        } catch (const std::invalid_argument& error) {
            throw std::invalid_argument("class map entry '" + std::string(entry) +
                                        "': " + error.what());
        }
    }
}

void ClassMap::Set(std::string_view name, std::string_view detection_class) {
    if (!detection_class.empty() && !IsDetectionClass(detection_class)) {
        throw std::invalid_argument("'" + std::string(detection_class) +
                                    "' is not a detection class (car, truck, bus, trailer, "
                                    "construction_vehicle, pedestrian, motorcycle, bicycle, "
                                    "traffic_cone, barrier)");
    }
    if (detection_class.empty()) {
        const auto it = map_.find(name);
        if (it != map_.end()) map_.erase(it);
    } else {
        map_.insert_or_assign(std::string(name), std::string(detection_class));
    }
}

std::string ClassMap::Map(std::string_view name) const {
    const auto it = map_.find(name);
    return it == map_.end() ? std::string() : it->second;
}

}  // namespace frustum3d
