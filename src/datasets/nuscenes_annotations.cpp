// Reading sample_annotation.json: each annotation's box, class and counts as plain numbers with
// table indices, its values checked and its prev / next chain within one instance.

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "nuscenes_json.hpp"

namespace frustum3d::nuscenes_internal {
namespace {

/// A box's size must be positive (IoU and the devkit's scale error divide by it), its rotation a
/// unit quaternion, its point counts not negative. Fills the record's yaw.
void CheckAnnotationValues(std::string_view token, const std::array<double, 4>& rotation,
                           AnnotationRecord* record) {
    if (!(record->size[0] > 0.0 && record->size[1] > 0.0 && record->size[2] > 0.0)) {
        throw RecordError(token, "size (w, l, h) " + FormatList(record->size) +
                                     " must be positive in every dimension");
    }
    record->yaw = YawOfRotation(UnitQuaternion(rotation, "rotation", token).toRotationMatrix());
    if (record->num_lidar_pts < -1 || record->num_radar_pts < -1) {
        throw RecordError(
            token, std::string(record->num_lidar_pts < -1 ? "num_lidar_pts" : "num_radar_pts") +
                       " is negative");
    }
}

/// Along an instance's prev/next chain the boxes are of that instance in samples of increasing
/// timestamps, and each box's next names it as prev.
void CheckAnnotationChains(const Tables& t) {
    const std::string path = (fs::path(t.version_dir) / "sample_annotation.json").string();
    for (size_t a = 0; a < t.annotations.size(); ++a) {
        const AnnotationRecord& record = t.annotations[a];
        if (record.next == kNone) continue;
        const AnnotationRecord& next = t.annotations[record.next];
        const std::string where = "sample_annotation " +
                                  Quoted(t.annotation_tokens.Get(uint32_t(a))) + ": next " +
                                  Quoted(t.annotation_tokens.Get(record.next));
        if (next.instance != record.instance) {
            throw DatasetError(path, where + " is a box of another instance_token");
        }
        if (!(t.samples[next.sample].timestamp > t.samples[record.sample].timestamp)) {
            throw DatasetError(path, where + " is in a sample whose timestamp " +
                                         std::to_string(t.samples[next.sample].timestamp) +
                                         " is not after this box's sample's " +
                                         std::to_string(t.samples[record.sample].timestamp));
        }
        if (next.prev != uint32_t(a)) {
            throw DatasetError(path, where + " does not name this box as its prev");
        }
    }
    for (size_t a = 0; a < t.annotations.size(); ++a) {
        const uint32_t prev = t.annotations[a].prev;
        if (prev != kNone && t.annotations[prev].next != uint32_t(a)) {
            throw DatasetError(path, "sample_annotation " +
                                         Quoted(t.annotation_tokens.Get(uint32_t(a))) + ": prev " +
                                         Quoted(t.annotation_tokens.Get(prev)) +
                                         " does not name this box as its next");
        }
    }
}

}  // namespace

void ReadAnnotations(od::parser& parser, Tables* t) {
    std::vector<uint16_t> attributes;
    // prev/next are resolved once every token is known: a temporary index of the annotation
    // tokens, and the neighbour tokens by position in `links` (record.prev/next hold that position
    // until then).
    TokenTable index;
    TokenList links;
    CachedResolver sample_of(t->sample_tokens, "sample_token", "sample");
    CachedResolver visibility_of(t->visibility_tokens, "visibility_token", "visibility");
    CachedResolver attribute_of(t->attribute_tokens, "attribute_token", "attribute");
    t->counts.sample_annotation =
        ForEachRecord(parser, t->version_dir, "sample_annotation", [&](od::object& object) {
            static constexpr std::array<const char*, 6> kRequired = {
                "token", "sample_token", "instance_token", "translation", "size", "rotation"};
            FieldSet seen;
            AnnotationRecord record;
            std::string_view token;
            std::array<double, 4> rotation{};
            attributes.clear();
            for (auto field : object) {
                const od::raw_json_string key = Key(field);
                if (key == "token") {
                    token = Str(field.value());
                    seen.Set(0);
                } else if (key == "sample_token") {
                    record.sample = sample_of(Str(field.value()));
                    seen.Set(1);
                } else if (key == "instance_token") {
                    record.instance = Resolve(t->instance_tokens, Str(field.value()),
                                              "instance_token", "instance");
                    seen.Set(2);
                } else if (key == "translation") {
                    record.translation = ReadDoubles<3>(field.value(), "translation");
                    seen.Set(3);
                } else if (key == "size") {
                    record.size = ReadDoubles<3>(field.value(), "size");
                    seen.Set(4);
                } else if (key == "rotation") {
                    rotation = ReadDoubles<4>(field.value(), "rotation");
                    seen.Set(5);
                } else if (key == "visibility_token") {
                    const std::string_view visibility = Str(field.value());
                    if (!visibility.empty()) {
                        record.visibility = t->visibility_levels[visibility_of(visibility)];
                    }
                } else if (key == "attribute_tokens") {
                    for (auto element : field.value().get_array()) {
                        attributes.push_back(uint16_t(attribute_of(Str(element.value()))));
                    }
                } else if (key == "prev" || key == "next") {
                    const std::string_view link = Str(field.value());
                    if (!link.empty()) {
                        (key == "prev" ? record.prev : record.next) = uint32_t(links.Size());
                        links.Append(link);
                    }
                } else if (key == "num_lidar_pts") {
                    record.num_lidar_pts = int32_t(ReadInt(field.value()));
                } else if (key == "num_radar_pts") {
                    record.num_radar_pts = int32_t(ReadInt(field.value()));
                }
            }
            seen.Require(kRequired);
            if (token.empty()) throw RecordError("empty token");
            CheckAnnotationValues(token, rotation, &record);
            if (index.Insert(token) == kNone) throw RecordError("duplicate token " + Quoted(token));
            if (attributes.size() > 0xFF) throw RecordError("too many attribute_tokens");
            record.attribute_begin = uint32_t(t->attribute_pool.size());
            record.attribute_count = uint8_t(attributes.size());
            t->attribute_pool.insert(t->attribute_pool.end(), attributes.begin(), attributes.end());
            t->annotation_tokens.Append(token);
            t->annotations.push_back(record);
        });
    for (size_t a = 0; a < t->annotations.size(); ++a) {
        for (const char* field : {"prev", "next"}) {
            uint32_t& link = field[0] == 'p' ? t->annotations[a].prev : t->annotations[a].next;
            if (link == kNone) continue;
            const std::string token = links.Get(link);
            link = index.Find(token);
            if (link == kNone) {
                throw DatasetError(
                    (fs::path(t->version_dir) / "sample_annotation.json").string(),
                    "sample_annotation " + Quoted(t->annotation_tokens.Get(uint32_t(a))) + ": " +
                        field + " " + Quoted(token) + " is not in sample_annotation.json");
            }
        }
    }
    CheckAnnotationChains(*t);
}

}  // namespace frustum3d::nuscenes_internal
