// Label and result folders for the KITTI evaluation: the only file access of kitti_eval, through
// the datasets target's label reader.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>
#include <string_view>
#include <system_error>

#include "frustum3d/eval/kitti_eval.hpp"
#include "frustum3d/io/errors.hpp"

namespace frustum3d {
namespace {

namespace fs = std::filesystem;

bool IsBlank(std::string_view line) {
    return std::all_of(line.begin(), line.end(), [](char c) {
        return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
    });
}

// The 1-based line of the index-th label of a file: ReadKittiLabels skips blank lines only.
int LineOfLabel(const std::string& path, size_t index) {
    std::ifstream in(path, std::ios::binary);
    std::string line;
    size_t seen = 0;
    for (int number = 1; std::getline(in, line); ++number) {
        if (IsBlank(line)) continue;
        if (seen++ == index) return number;
    }
    return 0;
}

void RequireFolder(const std::string& dir, const char* what) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw DatasetError(dir, std::string(what) + " is missing");
}

}  // namespace

std::vector<std::string> ListKittiLabelIds(const std::string& label_dir) {
    RequireFolder(label_dir, "label folder");
    std::vector<std::string> ids;
    std::error_code ec;
    for (fs::directory_iterator it(label_dir, ec), end; !ec && it != end; it.increment(ec)) {
        std::error_code type_ec;
        if (it->path().extension() == ".txt" && it->is_regular_file(type_ec)) {
            ids.push_back(it->path().stem().string());
        }
    }
    if (ec) throw DatasetError(label_dir, std::string("cannot list folder: ") + ec.message());
    std::sort(ids.begin(), ids.end());
    return ids;
}

KittiEvalResult EvaluateKittiFolders(const std::string& gt_label_dir, const std::string& result_dir,
                                     const std::vector<std::string>& frame_ids,
                                     const KittiEvalConfig& config) {
    if (frame_ids.empty()) throw std::invalid_argument("EvaluateKittiFolders: no frame ids");
    std::set<std::string> seen;
    for (const std::string& id : frame_ids) {
        if (id.empty()) throw std::invalid_argument("EvaluateKittiFolders: empty frame id");
        if (!seen.insert(id).second) {
            throw std::invalid_argument("EvaluateKittiFolders: frame id '" + id +
                                        "' is given twice");
        }
    }
    // A mistyped result folder must not read as "no detections anywhere".
    RequireFolder(gt_label_dir, "ground-truth label folder");
    RequireFolder(result_dir, "result folder");

    std::vector<std::vector<KittiLabel>> gt, detections;
    gt.reserve(frame_ids.size());
    detections.reserve(frame_ids.size());
    for (const std::string& id : frame_ids) {
        gt.push_back(ReadKittiLabels((fs::path(gt_label_dir) / (id + ".txt")).string()));
        const std::string result_path = (fs::path(result_dir) / (id + ".txt")).string();
        std::error_code ec;
        if (!fs::exists(result_path, ec)) {
            detections.emplace_back();  // no result file: no detections in this frame
            continue;
        }
        std::vector<KittiLabel> labels = ReadKittiLabels(result_path);
        for (size_t k = 0; k < labels.size(); ++k) {
            if (labels[k].score) continue;
            throw DatasetError(result_path, std::string("line ") +
                                                std::to_string(LineOfLabel(result_path, k)) +
                                                ": detection has no score (16 values expected)");
        }
        detections.push_back(std::move(labels));
    }
    return EvaluateKitti(gt, detections, config);
}

}  // namespace frustum3d
