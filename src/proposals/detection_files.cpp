#include "frustum3d/proposals/detection_files.hpp"

#include <cmath>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "frustum3d/datasets/kitti.hpp"
#include "frustum3d/io/errors.hpp"
#include "frustum3d/io/files.hpp"

namespace frustum3d {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

std::string EntryError(size_t index, const std::string& problem) {
    std::string message = "entry ";
    message += std::to_string(index);
    message += ": ";
    message += problem;
    return message;
}

// An image key from a JSON value: a string as is, an integer as its decimal digits.
bool ImageKey(const Json& value, std::string* key) {
    if (value.is_string()) {
        *key = value.get<std::string>();
        return !key->empty();
    }
    if (value.is_number_integer() || value.is_number_unsigned()) {
        *key = std::to_string(value.get<long long>());
        return true;
    }
    return false;
}

// The keys under which a camera's detections may be filed.
std::vector<std::string> CameraKeys(const CameraView& view) {
    std::vector<std::string> keys;
    auto add = [&](const std::string& key) {
        if (key.empty()) return;
        const std::string normalized = NormalizeImageKey(key);
        for (const std::string& k : keys) {
            if (k == normalized) return;
        }
        keys.push_back(normalized);
    };
    add(view.token);
    if (!view.image_path.empty()) {
        const fs::path path(view.image_path);
        add(path.filename().string());
        add(path.stem().string());
    }
    return keys;
}

Detection2D ParseCocoEntry(const std::string& path, const Json& entry, size_t index,
                           std::string* key, std::string* skip) {
    if (!entry.is_object()) throw DatasetError(path, EntryError(index, "is not an object"));
    bool has_key = false;
    for (const char* field : {"file_name", "sample_data_token", "image_id"}) {
        const auto it = entry.find(field);
        if (it == entry.end()) continue;
        if (!ImageKey(*it, key)) {
            throw DatasetError(path, EntryError(index, std::string(field) +
                                                           " is neither a string nor an integer"));
        }
        has_key = true;
        break;
    }
    if (!has_key) {
        throw DatasetError(path,
                           EntryError(index, "has no image_id, file_name or sample_data_token"));
    }
    Detection2D detection;
    if (const auto it = entry.find("category_name"); it != entry.end()) {
        if (!it->is_string() || it->get<std::string>().empty()) {
            throw DatasetError(path, EntryError(index, "category_name is not a non-empty string"));
        }
        detection.label = it->get<std::string>();
    } else if (const auto id = entry.find("category_id"); id != entry.end()) {
        if (!id->is_number_integer()) {
            throw DatasetError(path, EntryError(index, "category_id is not an integer"));
        }
        detection.label = CocoCategoryName(id->get<int>());
        if (detection.label.empty()) {
            throw DatasetError(path, EntryError(index, "category_id " + id->dump() +
                                                           " is not a COCO category (1..90)"));
        }
    } else {
        throw DatasetError(path, EntryError(index, "has no category_id or category_name"));
    }
    const auto bbox = entry.find("bbox");
    if (bbox == entry.end() || !bbox->is_array() || bbox->size() != 4) {
        throw DatasetError(path, EntryError(index, "bbox is not an array [x, y, w, h]"));
    }
    double v[4];
    for (size_t i = 0; i < 4; ++i) {
        if (!(*bbox)[i].is_number() || !std::isfinite((*bbox)[i].get<double>())) {
            throw DatasetError(path, EntryError(index, "bbox value is not a finite number"));
        }
        v[i] = (*bbox)[i].get<double>();
    }
    if (v[2] < 0.0 || v[3] < 0.0) {
        throw DatasetError(path, EntryError(index, "bbox width or height is negative"));
    }
    if (v[2] == 0.0) *skip = "bbox width 0";
    if (v[3] == 0.0) *skip = "bbox height 0";
    detection.box = Box2D{v[0], v[1], v[0] + v[2], v[1] + v[3]};
    const auto score = entry.find("score");
    if (score == entry.end() || !score->is_number()) {
        throw DatasetError(path, EntryError(index, "score is missing or not a number"));
    }
    detection.score = score->get<double>();
    if (!(detection.score >= 0.0 && detection.score <= 1.0)) {
        throw DatasetError(path, EntryError(index, "score " + score->dump() + " is not in [0, 1]"));
    }
    return detection;
}

}  // namespace

DetectionFileFormat ParseDetectionFileFormat(const std::string& name) {
    if (name == "auto") return DetectionFileFormat::kAuto;
    if (name == "kitti") return DetectionFileFormat::kKitti;
    if (name == "coco") return DetectionFileFormat::kCocoJson;
    throw std::invalid_argument("unknown detection file format '" + name +
                                "' (expected auto, kitti or coco)");
}

std::string NormalizeImageKey(const std::string& key) {
    if (key.empty() || key.find_first_not_of("0123456789") != std::string::npos) return key;
    const size_t first = key.find_first_not_of('0');
    return first == std::string::npos ? "0" : key.substr(first);
}

std::vector<Detection2D> ReadKittiDetections(const std::string& path,
                                             std::vector<std::string>* skipped) {
    std::vector<Detection2D> detections;
    for (const KittiLabel& label :
         skipped != nullptr ? ReadKittiLabels(path, skipped) : ReadKittiLabels(path)) {
        if (label.type == "DontCare") continue;
        Detection2D detection;
        detection.box = label.bbox;
        detection.score = label.score.value_or(1.0);
        detection.label = label.type;
        detections.push_back(std::move(detection));
    }
    return detections;
}

void WriteKittiDetections(const std::string& path, const std::vector<Detection2D>& detections) {
    std::vector<KittiLabel> labels;
    labels.reserve(detections.size());
    for (const Detection2D& detection : detections) {
        KittiLabel label;
        label.type = detection.label;
        label.truncation = -1.0;
        label.occlusion = -1;
        label.alpha = -10.0;
        label.bbox = detection.box;
        label.h = label.w = label.l = -1.0;
        label.location = Eigen::Vector3d(-1000.0, -1000.0, -1000.0);
        label.rotation_y = -10.0;
        label.score = detection.score;
        labels.push_back(std::move(label));
    }
    WriteKittiLabels(path, labels);
}

CocoDetections ReadCocoDetections(const std::string& path) {
    return ParseCocoDetections(ReadFile(path, kMaxCocoDetectionsBytes, "kMaxCocoDetectionsBytes"),
                               path);
}

CocoDetections ParseCocoDetections(const std::string& text, const std::string& path) {
    CheckFileSize(path, text.size(), kMaxCocoDetectionsBytes, "COCO detections file",
                  "kMaxCocoDetectionsBytes");
    Json json;
    try {
        json = Json::parse(text);
    } catch (const Json::exception& error) {  // parse_error, or out_of_range for 1e999
        throw DatasetError(path, std::string("malformed JSON: ") + error.what());
    }
    if (!json.is_array()) {
        throw DatasetError(path, "malformed detections: the top level is not a JSON array");
    }
    CocoDetections result;
    result.path = path;
    for (size_t i = 0; i < json.size(); ++i) {
        std::string key, skip;
        Detection2D detection = ParseCocoEntry(path, json[i], i, &key, &skip);
        if (!skip.empty()) {
            result.skipped.push_back(std::move(skip));
            continue;
        }
        result.by_image[NormalizeImageKey(key)].push_back(std::move(detection));
    }
    return result;
}

void WriteCocoDetections(const std::string& path, const std::vector<CocoImageDetections>& images,
                         bool key_is_token) {
    Json json = Json::array();
    for (const CocoImageDetections& image : images) {
        for (const Detection2D& d : image.detections) {
            const double values[] = {d.box.x1, d.box.y1, d.box.x2, d.box.y2, d.score};
            for (double value : values) {
                if (!std::isfinite(value)) {
                    throw std::invalid_argument("WriteCocoDetections: non-finite value for image " +
                                                image.image_key);
                }
            }
            Json entry;
            entry[key_is_token ? "sample_data_token" : "file_name"] = image.image_key;
            entry["category_name"] = d.label;
            const int id = CocoCategoryId(d.label);
            if (id > 0) entry["category_id"] = id;
            entry["bbox"] = {d.box.x1, d.box.y1, d.box.Width(), d.box.Height()};
            entry["score"] = d.score;
            json.push_back(std::move(entry));
        }
    }
    WriteFileAtomic(path, json.dump(1) + "\n");
}

// ---------------------------------------------------------------------------- the file source

FileProposalSource::FileProposalSource(DetectionFileOptions options, ClassMap classes,
                                       DetectionProposalConfig config)
    : options_(std::move(options)), classes_(std::move(classes)), config_(config) {
    std::error_code ec;
    const bool exists = fs::exists(options_.path, ec);
    if (!exists) throw DatasetError(options_.path, "detection file or directory is missing");
    const bool directory = fs::is_directory(options_.path, ec);
    if (options_.format == DetectionFileFormat::kAuto) {
        options_.format = directory ? DetectionFileFormat::kKitti : DetectionFileFormat::kCocoJson;
    }
    if (options_.format == DetectionFileFormat::kKitti && !directory) {
        throw DatasetError(options_.path, "KITTI detections must be a directory of <image>.txt");
    }
    if (options_.format == DetectionFileFormat::kCocoJson) {
        if (directory) throw DatasetError(options_.path, "COCO detections must be a JSON file");
        coco_ = ReadCocoDetections(options_.path);
        NoteSkipped(options_.path, "", coco_.skipped);
    }
}

std::string FileProposalSource::KittiPath(const CameraView& view, bool* exists) const {
    std::vector<std::string> candidates;
    if (!view.token.empty()) candidates.push_back(view.token);
    if (!view.image_path.empty()) candidates.push_back(fs::path(view.image_path).stem().string());
    if (candidates.empty()) candidates.push_back(view.name);
    std::error_code ec;
    for (const std::string& candidate : candidates) {
        const std::string path = (fs::path(options_.path) / (candidate + ".txt")).string();
        if (fs::exists(path, ec)) {
            *exists = true;
            return path;
        }
    }
    *exists = false;
    return (fs::path(options_.path) / (candidates.front() + ".txt")).string();
}

std::vector<std::vector<Detection2D>> FileProposalSource::ReadFrame(const Frame& frame) const {
    std::vector<std::vector<Detection2D>> per_camera(frame.cameras.size());
    for (size_t c = 0; c < frame.cameras.size(); ++c) {
        const CameraView& view = frame.cameras[c];
        std::vector<std::string> skipped;
        std::string file = options_.path;
        if (options_.format == DetectionFileFormat::kKitti) {
            bool exists = false;
            file = KittiPath(view, &exists);
            if (!exists && options_.missing_is_empty) continue;
            if (!exists) {
                throw DatasetError(file,
                                   "detection file for image " + view.image_path + " is missing");
            }
            per_camera[c] = ReadKittiDetections(file, &skipped);
        } else {
            for (const std::string& key : CameraKeys(view)) {
                const auto it = coco_.by_image.find(key);
                if (it == coco_.by_image.end()) continue;
                per_camera[c].insert(per_camera[c].end(), it->second.begin(), it->second.end());
            }
        }
        // A box wholly outside its image is no detection of it: dropped, and said so.
        const Box2D image = view.camera.ImageBox();
        std::erase_if(per_camera[c], [&](const Detection2D& detection) {
            const bool outside = Intersect(detection.box, image).Empty();
            if (outside) skipped.push_back("entirely outside the image");
            return outside;
        });
        NoteSkipped(file, frame.token + "/" + view.name, skipped);
    }
    return per_camera;
}

void FileProposalSource::NoteSkipped(const std::string& file, const std::string& unit,
                                     const std::vector<std::string>& problems) const {
    std::map<std::string, int> counts;
    for (const std::string& problem : problems) ++counts[problem];
    const std::lock_guard<std::mutex> lock(skipped_mutex_);
    // Set, not added: a frame read again (a report's gallery, a tracker's history) counts once.
    if (counts.empty()) {
        if (const auto it = skipped_.find(file); it != skipped_.end()) it->second.erase(unit);
        return;
    }
    skipped_[file][unit] = std::move(counts);
}

std::vector<std::string> FileProposalSource::SkippedSummary() const {
    const std::lock_guard<std::mutex> lock(skipped_mutex_);
    std::vector<std::string> lines;
    for (const auto& [file, units] : skipped_) {
        std::map<std::string, int> counts;
        int total = 0;
        for (const auto& [unit, unit_counts] : units) {
            for (const auto& [problem, count] : unit_counts) {
                counts[problem] += count;
                total += count;
            }
        }
        if (total == 0) continue;
        std::string line = "dropped " + std::to_string(total) +
                           (total == 1 ? " detection of " : " detections of ") + file + ":";
        const char* separator = " ";
        for (const auto& [problem, count] : counts) {
            line += separator;
            if (counts.size() > 1) line += std::to_string(count) + " ";
            line += problem;
            separator = ", ";
        }
        lines.push_back(std::move(line));
    }
    return lines;
}

std::vector<Proposal> FileProposalSource::Propose(const Frame& frame) const {
    return ProposalsFromDetections(frame, ReadFrame(frame), classes_, config_);
}

void FileProposalSource::CheckDataset(const Dataset& dataset) const {
    std::map<std::string, bool> seen;  // COCO image key -> matched
    for (const auto& [key, detections] : coco_.by_image) seen[key] = false;
    for (size_t f = 0; f < dataset.NumFrames(); ++f) {
        const Frame frame = dataset.LoadFrame(f, false);
        for (const CameraView& view : frame.cameras) {
            if (options_.format == DetectionFileFormat::kKitti) {
                bool exists = false;
                const std::string path = KittiPath(view, &exists);
                if (!exists && !options_.missing_is_empty) {
                    throw DatasetError(
                        path, "detection file for image " + view.image_path + " is missing");
                }
                continue;
            }
            for (const std::string& key : CameraKeys(view)) {
                const auto it = seen.find(key);
                if (it != seen.end()) it->second = true;
            }
        }
    }
    for (const auto& [key, matched] : seen) {
        if (!matched) {
            throw DatasetError(options_.path, "image '" + key + "' is not a camera image of the " +
                                                  dataset.Name() + " dataset (" +
                                                  std::to_string(dataset.NumFrames()) + " frames)");
        }
    }
}

}  // namespace frustum3d
