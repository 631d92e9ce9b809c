#pragma once
// Class names of 2D detectors (COCO, KITTI) mapped to the project's detection classes.

#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace frustum3d {

/// The 80 COCO class names in the order of the 80 outputs of COCO-trained YOLO models (official
/// COCO spelling: "motorcycle", "airplane", "couch", "tv", ...).
const std::vector<std::string>& CocoClassNames();

/// The COCO category id (1..90, as in COCO annotation and results files) of a name of
/// CocoClassNames(), or -1.
int CocoCategoryId(std::string_view name);

/// The name of a COCO category id (1..90), or empty for an id no category has.
std::string CocoCategoryName(int category_id);

/// Detector class name -> detection class ("car", "pedestrian", ...). Names are case-sensitive.
class ClassMap {
  public:
    /// An empty map (drops everything).
    ClassMap() = default;

    /// The defaults: COCO car/truck/bus/motorcycle (and Darknet's "motorbike")/bicycle/person ->
    /// car/truck/bus/motorcycle/bicycle/pedestrian; KITTI Car/Pedestrian/Cyclist/Truck ->
    /// car/pedestrian/bicycle/truck; and each of the ten detection classes to itself.
    static ClassMap Defaults();

    /// The defaults with `spec` applied (see Apply).
    static ClassMap FromSpec(std::string_view spec);

    /// Applies "name=class,name=class,...": each entry sets (or replaces) one name's class;
    /// "name=" drops that name. Spaces around names are ignored. Throws std::invalid_argument
    /// naming the entry for a missing '=', an empty name, a name mapped twice in `spec` or a class
    /// that is not a detection class.
    void Apply(std::string_view spec);

    /// Sets one name's class; an empty class drops the name. Throws std::invalid_argument when
    /// `detection_class` is neither empty nor a detection class.
    void Set(std::string_view name, std::string_view detection_class);

    /// The detection class of a detector's name, or empty when the name is not mapped.
    std::string Map(std::string_view name) const;

    /// Every mapped name and its class.
    const std::map<std::string, std::string, std::less<>>& Entries() const { return map_; }

  private:
    std::map<std::string, std::string, std::less<>> map_;
};

}  // namespace frustum3d
