// nuScenes detection submissions: validation on read (simdjson DOM), the official layout on write.

#include "frustum3d/io/nuscenes_submission.hpp"

#include <simdjson.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

#include "frustum3d/core/detector/detection_classes.hpp"
#include "frustum3d/core/geometry/transform.hpp"
#include "frustum3d/io/errors.hpp"
#include "frustum3d/io/files.hpp"

namespace frustum3d {
namespace {

bool IsVehicle(std::string_view c) {
    return c == "car" || c == "truck" || c == "bus" || c == "trailer" ||
           c == "construction_vehicle";
}

void RequireClass(std::string_view detection_class) {
    if (!IsDetectionClass(detection_class)) {
        throw std::invalid_argument("unknown detection class '" + std::string(detection_class) +
                                    "'");
    }
}

bool IsNuScenesAttribute(std::string_view name) {
    return std::find(kNuScenesAttributes.begin(), kNuScenesAttributes.end(), name) !=
           kNuScenesAttributes.end();
}

/// A problem with one part of the file; the reader adds the file name.
class FormatError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

std::string Quoted(std::string_view text) { return "'" + std::string(text) + "'"; }

std::string BoxPlace(std::string_view sample, size_t box) {
    return std::string("results[") + Quoted(sample) + "][" + std::to_string(box) + "]";
}

namespace dom = simdjson::dom;

/// |norm - 1| a submitted rotation quaternion may have (the devkit reads it as a rotation).
constexpr double kUnitNormTolerance = 1e-3;

double Number(dom::element value, const std::string& place) {
    double number = 0.0;
    if (value.get_double().get(number) != simdjson::SUCCESS) {
        throw FormatError(place + " is not a number");
    }
    if (!std::isfinite(number)) throw FormatError(place + " is not finite");
    return number;
}

template <size_t N>
std::array<double, N> Numbers(dom::element value, const std::string& place) {
    dom::array array;
    if (value.get_array().get(array) != simdjson::SUCCESS || array.size() != N) {
        throw FormatError(place + " must be a list of " + std::to_string(N) + " numbers");
    }
    std::array<double, N> out{};
    size_t i = 0;
    for (dom::element element : array) {
        out[i] = Number(element, place + "[" + std::to_string(i) + "]");
        ++i;
    }
    return out;
}

std::string_view String(dom::element value, const std::string& place) {
    std::string_view text;
    if (value.get_string().get(text) != simdjson::SUCCESS) {
        throw FormatError(place + " is not a string");
    }
    return text;
}

NuScenesBox ParseBox(dom::element value, std::string_view sample, size_t index) {
    const std::string place = BoxPlace(sample, index);
    dom::object object;
    if (value.get_object().get(object) != simdjson::SUCCESS) {
        throw FormatError(place + " is not an object");
    }
    auto field = [&](const char* name) {
        dom::element element;
        if (object[name].get(element) != simdjson::SUCCESS) {
            throw FormatError(place + ": missing field " + Quoted(name));
        }
        return element;
    };
    auto where = [&](const char* name) { return place + "." + name; };
    NuScenesBox box;
    box.sample_token = String(field("sample_token"), where("sample_token"));
    if (box.sample_token != sample) {
        // The devkit matches a box by its own sample_token, not by the key it is listed under.
        throw FormatError(place + ": sample_token " + Quoted(box.sample_token) +
                          " differs from the sample it is listed under");
    }
    const auto t = Numbers<3>(field("translation"), where("translation"));
    box.translation = {t[0], t[1], t[2]};
    const auto s = Numbers<3>(field("size"), where("size"));
    if (!(s[0] > 0.0 && s[1] > 0.0 && s[2] > 0.0)) {
        throw FormatError(place + ".size must be positive (the devkit's scale IoU needs it)");
    }
    box.size = {s[0], s[1], s[2]};
    box.rotation = Numbers<4>(field("rotation"), where("rotation"));
    if (box.rotation[0] == 0.0 && box.rotation[1] == 0.0 && box.rotation[2] == 0.0 &&
        box.rotation[3] == 0.0) {
        throw FormatError(place + ".rotation is the zero quaternion");
    }
    const auto& q = box.rotation;
    const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(std::abs(norm - 1.0) <= kUnitNormTolerance)) {
        throw FormatError(place + ".rotation has norm " + std::to_string(norm) +
                          ", not 1 (a rotation quaternion (w, x, y, z) is of unit norm within " +
                          "1e-3)");
    }
    const auto v = Numbers<2>(field("velocity"), where("velocity"));
    box.velocity = {v[0], v[1]};
    box.detection_name = String(field("detection_name"), where("detection_name"));
    if (!IsDetectionClass(box.detection_name)) {
        throw FormatError(place + ": unknown detection_name " + Quoted(box.detection_name));
    }
    box.detection_score = Number(field("detection_score"), where("detection_score"));
    // -1 marks a ground-truth box, as the devkit's boxes do.
    if (!(box.detection_score >= 0.0 && box.detection_score <= 1.0) &&
        box.detection_score != -1.0) {
        throw FormatError(place + ".detection_score " + std::to_string(box.detection_score) +
                          " is not in [0, 1] (or -1 for ground truth)");
    }
    box.attribute_name = String(field("attribute_name"), where("attribute_name"));
    if (!IsValidAttributeFor(box.detection_name, box.attribute_name)) {
        throw FormatError(place + ": attribute_name " + Quoted(box.attribute_name) +
                          " is not valid for " + box.detection_name);
    }
    dom::element num_pts;
    if (object["num_pts"].get(num_pts) == simdjson::SUCCESS) {
        int64_t count = 0;
        if (num_pts.get_int64().get(count) != simdjson::SUCCESS || count < -1 ||
            count > std::numeric_limits<int>::max()) {
            throw FormatError(place + ".num_pts is not an integer >= -1");
        }
        box.num_pts = int(count);
    }
    return box;
}

NuScenesSubmissionMeta ParseMeta(dom::element value) {
    dom::object object;
    if (value.get_object().get(object) != simdjson::SUCCESS) {
        throw FormatError("\"meta\" is not an object");
    }
    NuScenesSubmissionMeta meta;
    const std::pair<const char*, bool*> fields[] = {{"use_camera", &meta.use_camera},
                                                    {"use_lidar", &meta.use_lidar},
                                                    {"use_radar", &meta.use_radar},
                                                    {"use_map", &meta.use_map},
                                                    {"use_external", &meta.use_external}};
    for (const auto& [name, target] : fields) {
        dom::element element;
        if (object[name].get(element) != simdjson::SUCCESS) continue;
        if (element.get_bool().get(*target) != simdjson::SUCCESS) {
            throw FormatError(std::string("meta.") + name + " is not true or false");
        }
    }
    return meta;
}

std::string ListSome(const std::vector<std::string>& items) {
    std::string out;
    for (size_t i = 0; i < items.size() && i < 5; ++i) out += (i ? ", " : "") + Quoted(items[i]);
    if (items.size() > 5) out += ", ... (" + std::to_string(items.size()) + " in all)";
    return out;
}

void CheckSamples(const NuScenesSubmission& submission, const NuScenesSubmissionCheck& check) {
    for (const auto& sample : submission.results) {
        if (int(sample.boxes.size()) > check.max_boxes_per_sample) {
            throw FormatError("sample " + Quoted(sample.sample_token) + " has " +
                              std::to_string(sample.boxes.size()) + " boxes; at most " +
                              std::to_string(check.max_boxes_per_sample) + " are allowed");
        }
    }
    if (check.sample_tokens.empty()) return;
    std::unordered_set<std::string_view> expected(check.sample_tokens.begin(),
                                                  check.sample_tokens.end());
    std::unordered_set<std::string_view> present;
    std::vector<std::string> extra, missing;
    for (const auto& sample : submission.results) {
        present.insert(sample.sample_token);
        if (!expected.contains(sample.sample_token)) extra.push_back(sample.sample_token);
    }
    for (const auto& token : check.sample_tokens) {
        if (!present.contains(token)) missing.push_back(token);
    }
    if (!missing.empty()) {
        throw FormatError(std::to_string(missing.size()) + " of the " +
                          std::to_string(check.sample_tokens.size()) +
                          " samples of the evaluated split are missing from \"results\" (every "
                          "sample must be listed, with [] when nothing is detected): " +
                          ListSome(missing));
    }
    if (!extra.empty()) {
        throw FormatError(
            std::to_string(extra.size()) +
            " samples in \"results\" are not in the evaluated split: " + ListSome(extra));
    }
}

/// Python's json writes NaN and Infinity, which are not JSON; say so rather than only "malformed".
bool HasNonFiniteLiteral(std::string_view json) {
    for (const char* literal : {"NaN", "Infinity"}) {
        for (size_t at = json.find(literal); at != std::string::npos;
             at = json.find(literal, at + 1)) {
            size_t before = at;
            while (before > 0 && (json[before - 1] == ' ' || json[before - 1] == '-' ||
                                  json[before - 1] == '\n' || json[before - 1] == '\t')) {
                --before;
            }
            if (before > 0 &&
                (json[before - 1] == ':' || json[before - 1] == ',' || json[before - 1] == '[')) {
                return true;
            }
        }
    }
    return false;
}

nlohmann::ordered_json BoxJson(const NuScenesBox& box, const std::string& sample) {
    auto finite = [&](double value, const char* field) {
        if (!std::isfinite(value)) {
            throw std::invalid_argument("submission box of sample '" + sample + "': " + field +
                                        " is not finite (JSON has no NaN)");
        }
        return value;
    };
    if (!IsDetectionClass(box.detection_name)) {
        throw std::invalid_argument("submission box of sample '" + sample +
                                    "': unknown detection_name '" + box.detection_name + "'");
    }
    if (!IsValidAttributeFor(box.detection_name, box.attribute_name)) {
        throw std::invalid_argument("submission box of sample '" + sample + "': attribute '" +
                                    box.attribute_name + "' is not valid for " +
                                    box.detection_name);
    }
    nlohmann::ordered_json json;
    json["sample_token"] = box.sample_token;
    json["translation"] = {finite(box.translation.x(), "translation"),
                           finite(box.translation.y(), "translation"),
                           finite(box.translation.z(), "translation")};
    json["size"] = {finite(box.size.x(), "size"), finite(box.size.y(), "size"),
                    finite(box.size.z(), "size")};
    json["rotation"] = {finite(box.rotation[0], "rotation"), finite(box.rotation[1], "rotation"),
                        finite(box.rotation[2], "rotation"), finite(box.rotation[3], "rotation")};
    json["velocity"] = {finite(box.velocity.x(), "velocity"), finite(box.velocity.y(), "velocity")};
    json["detection_name"] = box.detection_name;
    json["detection_score"] = finite(box.detection_score, "detection_score");
    json["attribute_name"] = box.attribute_name;
    return json;
}

}  // namespace

std::vector<std::string> NuScenesClassAttributes(std::string_view detection_class) {
    RequireClass(detection_class);
    if (detection_class == "pedestrian") {
        return {"pedestrian.moving", "pedestrian.sitting_lying_down", "pedestrian.standing"};
    }
    if (detection_class == "bicycle" || detection_class == "motorcycle") {
        return {"cycle.with_rider", "cycle.without_rider"};
    }
    if (IsVehicle(detection_class)) return {"vehicle.moving", "vehicle.parked", "vehicle.stopped"};
    return {};  // barrier, traffic_cone
}

std::string DefaultAttribute(std::string_view detection_class) {
    RequireClass(detection_class);
    if (detection_class == "bus") return "vehicle.moving";
    if (IsVehicle(detection_class)) return "vehicle.parked";
    if (detection_class == "pedestrian") return "pedestrian.moving";
    if (detection_class == "bicycle" || detection_class == "motorcycle") {
        return "cycle.without_rider";
    }
    return "";
}

std::string AttributeFromSpeed(std::string_view detection_class, double speed, bool known) {
    if (!known || !std::isfinite(speed)) return DefaultAttribute(detection_class);
    if (IsVehicle(detection_class)) {
        if (speed > kVehicleMovingSpeed) return "vehicle.moving";
        return detection_class == "bus" ? "vehicle.stopped" : "vehicle.parked";
    }
    if (detection_class == "pedestrian") {
        return speed > kPedestrianMovingSpeed ? "pedestrian.moving" : "pedestrian.standing";
    }
    if (detection_class == "bicycle" || detection_class == "motorcycle") {
        return speed > kCycleRiddenSpeed ? "cycle.with_rider" : "cycle.without_rider";
    }
    return DefaultAttribute(detection_class);
}

bool IsValidAttributeFor(std::string_view detection_class, std::string_view attribute) {
    if (attribute.empty()) return true;
    if (!IsNuScenesAttribute(attribute)) return false;
    const auto allowed = NuScenesClassAttributes(detection_class);
    // Classes without attributes ignore what is submitted (devkit README).
    return allowed.empty() || std::find(allowed.begin(), allowed.end(), attribute) != allowed.end();
}

NuScenesBox SubmissionBoxFromLidar(const Box3D& box_lidar, const Transform& T_global_lidar,
                                   const std::string& sample_token,
                                   const std::string& detection_class, double score,
                                   const Eigen::Vector2d& velocity_global,
                                   const std::optional<std::string>& attribute) {
    if (!IsValidBox(box_lidar)) throw std::invalid_argument("SubmissionBoxFromLidar: invalid box");
    RequireClass(detection_class);
    if (!std::isfinite(score) || !velocity_global.allFinite()) {
        throw std::invalid_argument("SubmissionBoxFromLidar: non-finite score or velocity");
    }
    NuScenesBox box;
    box.sample_token = sample_token;
    box.translation = T_global_lidar * box_lidar.center;
    box.size = {box_lidar.w, box_lidar.l, box_lidar.h};
    const double yaw = TransformYaw(T_global_lidar.linear(), box_lidar.yaw);
    box.rotation = QuaternionToWxyz(QuaternionFromYaw(yaw));
    box.velocity = velocity_global;
    box.detection_name = detection_class;
    box.detection_score = score;
    box.attribute_name = attribute ? *attribute : DefaultAttribute(detection_class);
    if (!IsValidAttributeFor(detection_class, box.attribute_name)) {
        throw std::invalid_argument("SubmissionBoxFromLidar: attribute '" + box.attribute_name +
                                    "' is not valid for " + detection_class);
    }
    return box;
}

namespace {

NuScenesSubmission ParsePadded(const simdjson::padded_string& padded, const std::string& name,
                               const NuScenesSubmissionCheck& check) {
    CheckFileSize(name, padded.size(), kMaxSubmissionBytes, "submission", "kMaxSubmissionBytes");
    dom::parser parser;
    dom::element root;
    if (const auto error = parser.parse(padded).get(root); error) {
        if (HasNonFiniteLiteral(std::string_view(padded.data(), padded.size()))) {
            throw DatasetError(name,
                               "malformed JSON: it holds NaN or Infinity, which JSON does not "
                               "allow (write finite numbers, e.g. velocity 0 when unknown)");
        }
        throw DatasetError(
            name, std::string("malformed or truncated JSON: ") + simdjson::error_message(error));
    }
    try {
        dom::object top;
        if (root.get_object().get(top) != simdjson::SUCCESS) {
            throw FormatError("expected an object {\"meta\": {...}, \"results\": {...}}");
        }
        NuScenesSubmission submission;
        dom::element meta, results;
        if (top["meta"].get(meta) != simdjson::SUCCESS) {
            throw FormatError("no field \"meta\" (the official format has meta and results)");
        }
        submission.meta = ParseMeta(meta);
        if (top["results"].get(results) != simdjson::SUCCESS) {
            throw FormatError("no field \"results\" (the official format has meta and results)");
        }
        dom::object samples;
        if (results.get_object().get(samples) != simdjson::SUCCESS) {
            throw FormatError("\"results\" is not an object {sample_token: [boxes]}");
        }
        std::unordered_set<std::string_view> seen;
        for (const auto field : samples) {
            const std::string_view token = field.key;
            if (!seen.insert(token).second) {
                throw FormatError("sample " + Quoted(token) + " appears twice in \"results\"");
            }
            dom::array boxes;
            if (field.value.get_array().get(boxes) != simdjson::SUCCESS) {
                throw FormatError(std::string("results[") + Quoted(token) +
                                  "] is not a list of boxes");
            }
            NuScenesSampleBoxes sample;
            sample.sample_token = token;
            sample.boxes.reserve(boxes.size());
            size_t index = 0;
            for (const dom::element box : boxes)
                sample.boxes.push_back(ParseBox(box, token, index++));
            submission.results.push_back(std::move(sample));
        }
        CheckSamples(submission, check);
        return submission;
    } catch (const FormatError& e) {
        throw DatasetError(name, e.what());
    }
}

}  // namespace

NuScenesSubmission ParseNuScenesSubmission(const std::string& json, const std::string& name,
                                           const NuScenesSubmissionCheck& check) {
    return ParsePadded(simdjson::padded_string(json), name, check);
}

NuScenesSubmission ReadNuScenesSubmission(const std::string& path,
                                          const NuScenesSubmissionCheck& check) {
    std::error_code ec;
    if (const auto bytes = std::filesystem::file_size(path, ec); !ec) {
        CheckFileSize(path, size_t(bytes), kMaxSubmissionBytes, "submission",
                      "kMaxSubmissionBytes");
    }
    simdjson::padded_string json;
    if (const auto error = simdjson::padded_string::load(path).get(json); error) {
        ReadFile(path);  // throws the project's "file not found" / "cannot be read"
        throw DatasetError(path, std::string("cannot read: ") + simdjson::error_message(error));
    }
    return ParsePadded(json, path, check);
}

std::string NuScenesSubmissionToJson(const NuScenesSubmission& submission) {
    nlohmann::ordered_json json;
    json["meta"] = {{"use_camera", submission.meta.use_camera},
                    {"use_lidar", submission.meta.use_lidar},
                    {"use_radar", submission.meta.use_radar},
                    {"use_map", submission.meta.use_map},
                    {"use_external", submission.meta.use_external}};
    nlohmann::ordered_json results = nlohmann::ordered_json::object();
    std::unordered_set<std::string_view> seen;
    for (const auto& sample : submission.results) {
        if (!seen.insert(sample.sample_token).second) {
            throw std::invalid_argument("submission lists sample '" + sample.sample_token +
                                        "' twice");
        }
        nlohmann::ordered_json boxes = nlohmann::ordered_json::array();
        for (const auto& box : sample.boxes) {
            if (box.sample_token != sample.sample_token) {
                throw std::invalid_argument("submission box of sample '" + sample.sample_token +
                                            "' has sample_token '" + box.sample_token + "'");
            }
            boxes.push_back(BoxJson(box, sample.sample_token));
        }
        results[sample.sample_token] = std::move(boxes);
    }
    json["results"] = std::move(results);
    return json.dump();
}

void WriteNuScenesSubmission(const std::string& path, const NuScenesSubmission& submission) {
    WriteFileAtomic(path, NuScenesSubmissionToJson(submission));
}

}  // namespace frustum3d
