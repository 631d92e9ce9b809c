#include "frustum3d/datasets/kitti.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <system_error>

#include "frustum3d/core/detector/detection_classes.hpp"
#include "frustum3d/core/geometry/transform.hpp"
#include "frustum3d/io/errors.hpp"
#include "frustum3d/io/files.hpp"
#include "frustum3d/io/point_cloud.hpp"

namespace frustum3d {
namespace {

namespace fs = std::filesystem;

std::string ReadTextFile(const std::string& path, const char* what) {
    std::ifstream in(path, std::ios::binary);
    std::error_code ec;
    if (!in) {
        const bool exists = fs::exists(path, ec);
        throw DatasetError(path,
                           std::string(what) + (exists ? " cannot be opened" : " is missing"));
    }
    if (const auto bytes = fs::file_size(path, ec); !ec) {
        CheckFileSize(path, size_t(bytes), kMaxKittiTextBytes, what, "kMaxKittiTextBytes");
    }
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) throw DatasetError(path, std::string(what) + " cannot be read");
    return std::move(text).str();
}

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

std::vector<std::string_view> SplitFields(std::string_view line) {
    std::vector<std::string_view> fields;
    size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && IsSpace(line[i])) ++i;
        const size_t start = i;
        while (i < line.size() && !IsSpace(line[i])) ++i;
        if (i > start) fields.push_back(line.substr(start, i - start));
    }
    return fields;
}

// Calls `fn(line_number, line)` for every line (1-based numbers, "\n" or "\r\n" endings).
template <typename Fn>
void ForEachLine(std::string_view text, Fn&& fn) {
    int number = 0;
    while (!text.empty()) {
        const size_t end = text.find('\n');
        const std::string_view line = text.substr(0, end);
        fn(++number, line);
        if (end == std::string_view::npos) break;
        text.remove_prefix(end + 1);
    }
}

// from_chars: locale-independent and strict (the whole field must be a finite number).
bool ParseDouble(std::string_view field, double* value) {
    const char* first = field.data();
    const char* last = field.data() + field.size();
    // from_chars rejects a leading '+', which some writers emit; "+-1" stays invalid.
    if (last - first > 1 && *first == '+' && first[1] != '-') ++first;
    const auto [ptr, ec] = std::from_chars(first, last, *value);
    return ec == std::errc() && ptr == last && std::isfinite(*value);
}

std::string LineError(int line, const std::string& problem) {
    return "line " + std::to_string(line) + ": " + problem;
}

struct CalibEntry {
    const char* name;                      // canonical name, used in messages
    std::array<const char*, 2> spellings;  // object-benchmark and raw/tracking spellings
    int count;                             // number of values
    std::vector<double> values;
    int line = 0;  // 0 = not seen
};

}  // namespace

// ------------------------------------------------------------------------------------- calib

Transform KittiCalib::T_rect_velo() const {
    Transform rect = Transform::Identity();
    rect.linear() = R0_rect;
    Transform velo_to_cam = Transform::Identity();
    velo_to_cam.matrix().topRows<3>() = Tr_velo_to_cam;
    return rect * velo_to_cam;
}

PinholeCamera KittiCalib::Camera2(int width, int height) const {
    const Eigen::Matrix3d K = P2.leftCols<3>();
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(K);
    if (!K.allFinite() || !lu.isInvertible()) {
        throw std::invalid_argument("KittiCalib::Camera2: P2[:, :3] is singular or not finite");
    }
    // P2 = K [I | K^-1 p4]: the camera sits at an offset from the rectified reference camera
    // (the stereo baseline), which becomes a translation after T_rect_velo.
    const Eigen::Vector3d offset = lu.solve(P2.col(3));
    PinholeCamera camera;
    camera.K = K;
    camera.T_cam_lidar = Eigen::Translation3d(offset) * T_rect_velo();
    camera.width = width;
    camera.height = height;
    return camera;
}

namespace {

// A rotation within the files' printed precision (6 digits): R^T R = I and det R = 1 to 1e-3.
bool IsRotation(const Eigen::Matrix3d& R) {
    return (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= 1e-3 &&
           std::abs(R.determinant() - 1.0) <= 1e-3;
}

// Catch degenerate matrices here, with the file name and the matrix, rather than as NaN boxes
// later. Projection reads fx, fy, cx, cy of P2 only (a skew or a lower triangle would be ignored).
void CheckCalib(const std::string& path, const KittiCalib& calib) {
    const Eigen::Matrix3d K = calib.P2.leftCols<3>();
    if (!Eigen::FullPivLU<Eigen::Matrix3d>(K).isInvertible()) {
        throw DatasetError(path, "P2[:, :3] (the intrinsics) is singular");
    }
    if (!(K(0, 0) > 0.0 && K(1, 1) > 0.0 && K(0, 1) == 0.0 && K(1, 0) == 0.0 && K(2, 0) == 0.0 &&
          K(2, 1) == 0.0 && std::abs(K(2, 2) - 1.0) < 1e-9)) {
        throw DatasetError(path,
                           "P2[:, :3] is not a pinhole matrix [[fx,0,cx],[0,fy,cy],[0,0,1]] with "
                           "fx, fy > 0");
    }
    if (!Eigen::FullPivLU<Eigen::Matrix3d>(calib.R0_rect).isInvertible()) {
        throw DatasetError(path, "R0_rect is singular");
    }
    if (!IsRotation(calib.R0_rect)) throw DatasetError(path, "R0_rect is not a rotation matrix");
    const Eigen::Matrix3d tr = calib.Tr_velo_to_cam.leftCols<3>();
    if (!Eigen::FullPivLU<Eigen::Matrix3d>(tr).isInvertible()) {
        throw DatasetError(path, "Tr_velo_to_cam[:, :3] is singular");
    }
    if (!IsRotation(tr)) throw DatasetError(path, "Tr_velo_to_cam[:, :3] is not a rotation matrix");
}

}  // namespace

KittiCalib ReadKittiCalib(const std::string& path) {
    return ParseKittiCalib(ReadTextFile(path, "calib file"), path);
}

KittiCalib ParseKittiCalib(const std::string& text, const std::string& path) {
    std::array<CalibEntry, 3> entries = {
        {{"P2", {"P2", "P2"}, 12, {}},
         {"R0_rect", {"R0_rect", "R_rect"}, 9, {}},
         {"Tr_velo_to_cam", {"Tr_velo_to_cam", "Tr_velo_cam"}, 12, {}}}};
    ForEachLine(text, [&](int number, std::string_view line) {
        // "KEY: v v v" (object benchmark) or "KEY v v v" (raw and tracking calib files).
        std::string_view key, rest;
        const size_t colon = line.find(':');
        if (colon != std::string_view::npos) {
            const auto key_fields = SplitFields(line.substr(0, colon));
            if (key_fields.size() != 1) return;  // not a "KEY:" line; other lines are not ours
            key = key_fields[0];
            rest = line.substr(colon + 1);
        } else {
            const auto fields = SplitFields(line);
            if (fields.empty()) return;
            key = fields[0];
            rest = line.substr(size_t(key.data() + key.size() - line.data()));
        }
        for (auto& entry : entries) {
            if (key != entry.spellings[0] && key != entry.spellings[1]) continue;
            if (entry.line != 0) {
                throw DatasetError(path, LineError(number, std::string(entry.name) +
                                                               " given again (first on line " +
                                                               std::to_string(entry.line) + ")"));
            }
            const auto fields = SplitFields(rest);
            if (int(fields.size()) != entry.count) {
                throw DatasetError(
                    path,
                    LineError(number, std::string(key) + " has " + std::to_string(fields.size()) +
                                          " values, expected " + std::to_string(entry.count)));
            }
            entry.values.resize(fields.size());
            for (size_t i = 0; i < fields.size(); ++i) {
                if (!ParseDouble(fields[i], &entry.values[i])) {
                    throw DatasetError(path, LineError(number, std::string(key) + " value " +
                                                                   std::to_string(i + 1) + " '" +
                                                                   std::string(fields[i]) +
                                                                   "' is not a finite number"));
                }
            }
            entry.line = number;
        }
    });
    for (const auto& entry : entries) {
        if (entry.line == 0) throw DatasetError(path, std::string("no ") + entry.name + " line");
    }

    KittiCalib calib;
    // The files store the matrices row by row.
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 4; ++c) {
            calib.P2(r, c) = entries[0].values[size_t(r * 4 + c)];
            calib.Tr_velo_to_cam(r, c) = entries[2].values[size_t(r * 4 + c)];
        }
        for (int c = 0; c < 3; ++c) calib.R0_rect(r, c) = entries[1].values[size_t(r * 3 + c)];
    }
    CheckCalib(path, calib);
    return calib;
}

// ------------------------------------------------------------------------------------ labels

namespace {

// What a label line's numbers mean; a value against it is an error naming the line and field.
// DontCare lines and 2D detection files use -1 for an unknown truncation, occlusion or size.
std::string LabelValueProblem(const double v[16]) {
    if (!((v[1] >= 0.0 && v[1] <= 1.0) || v[1] == -1.0)) {
        return "truncation must be in [0, 1] (or -1)";
    }
    if (v[2] < -1.0 || v[2] > 3.0) return "occlusion must be 0, 1, 2 or 3 (or -1)";
    const bool unknown_size = v[8] == -1.0 && v[9] == -1.0 && v[10] == -1.0;
    if (!unknown_size && !(v[8] > 0.0 && v[9] > 0.0 && v[10] > 0.0)) {
        return "height, width and length must be positive (or -1 -1 -1 for no 3D box)";
    }
    return {};
}

// The 2D box and score, which a 2D detection file may get wrong line by line (skipped there).
std::string LabelBoxProblem(const double v[16], bool has_score) {
    if (!(v[6] > v[4])) return "x2 <= x1 (bbox right <= bbox left)";
    if (!(v[7] > v[5])) return "y2 <= y1 (bbox bottom <= bbox top)";
    if (has_score && !(v[15] >= 0.0 && v[15] <= 1.0)) return "score not in [0, 1]";
    return {};
}

}  // namespace

std::vector<KittiLabel> ParseKittiLabels(const std::string& text, const std::string& path,
                                         std::vector<std::string>* skipped) {
    static constexpr const char* kFieldNames[16] = {
        "type",       "truncation",  "occlusion",  "alpha", "bbox left", "bbox top",
        "bbox right", "bbox bottom", "height",     "width", "length",    "location x",
        "location y", "location z",  "rotation_y", "score"};
    std::vector<KittiLabel> labels;
    ForEachLine(text, [&](int number, std::string_view line) {
        const auto fields = SplitFields(line);
        if (fields.empty()) return;  // blank lines (e.g. a trailing newline) carry no object
        if (fields.size() != 15 && fields.size() != 16) {
            throw DatasetError(path,
                               LineError(number, std::to_string(fields.size()) +
                                                     " fields, expected 15 (16 with a score)"));
        }
        double v[16] = {};
        for (size_t i = 1; i < fields.size(); ++i) {
            if (!ParseDouble(fields[i], &v[i])) {
                throw DatasetError(path, LineError(number, std::string(kFieldNames[i]) + " '" +
                                                               std::string(fields[i]) +
                                                               "' is not a finite number"));
            }
        }
        // Occlusion is an integer state; some writers print it as "1.00", which is still fine.
        if (v[2] != std::round(v[2]) || std::abs(v[2]) > 1000.0) {
            throw DatasetError(path, LineError(number, "occlusion '" + std::string(fields[2]) +
                                                           "' is not an integer"));
        }
        if (const std::string problem = LabelValueProblem(v); !problem.empty()) {
            throw DatasetError(path, LineError(number, problem));
        }
        if (const std::string problem = LabelBoxProblem(v, fields.size() == 16); !problem.empty()) {
            if (skipped == nullptr) throw DatasetError(path, LineError(number, problem));
            skipped->push_back(problem);
            return;
        }
        KittiLabel label;
        label.type = std::string(fields[0]);
        label.truncation = v[1];
        label.occlusion = int(v[2]);
        label.alpha = v[3];
        label.bbox = Box2D{v[4], v[5], v[6], v[7]};
        label.h = v[8];
        label.w = v[9];
        label.l = v[10];
        label.location = Eigen::Vector3d(v[11], v[12], v[13]);
        label.rotation_y = v[14];
        if (fields.size() == 16) label.score = v[15];
        labels.push_back(std::move(label));
    });
    return labels;
}

std::vector<KittiLabel> ReadKittiLabels(const std::string& path) {
    return ParseKittiLabels(ReadTextFile(path, "label file"), path, nullptr);
}

std::vector<KittiLabel> ReadKittiLabels(const std::string& path,
                                        std::vector<std::string>* skipped) {
    if (skipped == nullptr) throw std::invalid_argument("ReadKittiLabels: null skipped");
    return ParseKittiLabels(ReadTextFile(path, "label file"), path, skipped);
}

namespace {

void AppendFixed(std::string* out, double value, int precision) {
    char buffer[64];
    const auto [ptr, ec] =
        std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::fixed, precision);
    if (ec != std::errc()) throw std::invalid_argument("WriteKittiLabels: value out of range");
    out->append(buffer, ptr);
}

}  // namespace

namespace {

// The label's numbers in file order after type and occlusion: truncation, alpha, bbox, h w l,
// location, rotation_y.
std::array<double, 13> LabelNumbers(const KittiLabel& label) {
    return {label.truncation,
            label.alpha,
            label.bbox.x1,
            label.bbox.y1,
            label.bbox.x2,
            label.bbox.y2,
            label.h,
            label.w,
            label.l,
            label.location.x(),
            label.location.y(),
            label.location.z(),
            label.rotation_y};
}

}  // namespace

bool KittiLabelIsFinite(const KittiLabel& label) {
    const auto values = LabelNumbers(label);
    return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); }) &&
           std::isfinite(label.score.value_or(0.0));
}

namespace {

std::string FormatLabel(const KittiLabel& label, size_t index) {
    const std::string where = "WriteKittiLabels: label " + std::to_string(index);
    if (label.type.empty() || std::any_of(label.type.begin(), label.type.end(),
                                          [](char c) { return IsSpace(c) || c == '\n'; })) {
        throw std::invalid_argument(where + ": type '" + label.type + "' is empty or has spaces");
    }
    if (!KittiLabelIsFinite(label)) throw std::invalid_argument(where + ": non-finite value");
    const auto values = LabelNumbers(label);
    // KITTI's own files use 2 decimals; 4 keep sub-millimetre boxes for our own round trips and
    // the devkit reads any precision.
    std::string line = label.type;
    line += ' ';
    AppendFixed(&line, label.truncation, 2);
    line += ' ';
    line += std::to_string(label.occlusion);
    for (size_t i = 1; i < 13; ++i) {
        line += ' ';
        AppendFixed(&line, values[i], 4);
    }
    if (label.score) {
        line += ' ';
        AppendFixed(&line, *label.score, 4);
    }
    line += '\n';
    return line;
}

}  // namespace

void WriteKittiLabels(const std::string& path, const std::vector<KittiLabel>& labels) {
    std::string text;
    for (size_t i = 0; i < labels.size(); ++i) text += FormatLabel(labels[i], i);

    WriteFileAtomic(path, text);
}

// ------------------------------------------------------------------------------- conversions

Box3D KittiLabelToLidarBox(const KittiLabel& label, const KittiCalib& calib) {
    const Transform velo_from_rect = calib.T_rect_velo().inverse(Eigen::Affine);
    // The label's location is the bottom centre and camera y points down: the centre is h/2 up.
    const Eigen::Vector3d center_rect = label.location - Eigen::Vector3d(0.0, 0.5 * label.h, 0.0);
    // rotation_y turns the heading about camera +y, starting from +x.
    const Eigen::Vector3d heading_rect(std::cos(label.rotation_y), 0.0,
                                       -std::sin(label.rotation_y));
    const Eigen::Vector3d heading_velo = velo_from_rect.linear() * heading_rect;
    Box3D box;
    box.center = velo_from_rect * center_rect;
    box.w = label.w;
    box.l = label.l;
    box.h = label.h;
    box.yaw = WrapAngle(std::atan2(heading_velo.y(), heading_velo.x()));
    return box;
}

void LidarBoxToKittiLabel(const Box3D& box, const KittiCalib& calib, KittiLabel* label) {
    const Transform rect_from_velo = calib.T_rect_velo();
    const Eigen::Matrix3d velo_from_rect = rect_from_velo.inverse(Eigen::Affine).linear();
    // Exact inverse of the yaw above: the camera heading lies in the camera x-z plane (y = 0) and
    // maps to a velodyne vector whose x-y part points along yaw, i.e. it is orthogonal to the
    // velodyne normal n = (-sin yaw, cos yaw, 0). Mapping (cos yaw, sin yaw, 0) forward instead
    // would drop the small z part the tilt of R0_rect * Tr adds and miss ry by ~1e-4 rad.
    const Eigen::Vector3d normal_velo(-std::sin(box.yaw), std::cos(box.yaw), 0.0);
    const Eigen::Vector3d normal_rect = velo_from_rect.transpose() * normal_velo;
    Eigen::Vector3d heading_rect(normal_rect.z(), 0.0, -normal_rect.x());  // e_y x normal_rect
    const Eigen::Vector3d heading_velo = velo_from_rect * heading_rect;
    if (heading_velo.x() * std::cos(box.yaw) + heading_velo.y() * std::sin(box.yaw) < 0.0) {
        heading_rect = -heading_rect;
    }
    label->h = box.h;
    label->w = box.w;
    label->l = box.l;
    label->location = rect_from_velo * box.center + Eigen::Vector3d(0.0, 0.5 * box.h, 0.0);
    label->rotation_y = WrapAngle(std::atan2(-heading_rect.z(), heading_rect.x()));
}

KittiDifficulty ComputeKittiDifficulty(const KittiLabel& label) {
    if (label.type == "DontCare") return KittiDifficulty::kNone;
    // The devkit's MIN_HEIGHT, MAX_OCCLUSION and MAX_TRUNCATION, with its comparisons.
    static constexpr double kMinHeight[3] = {40.0, 25.0, 25.0};
    static constexpr int kMaxOcclusion[3] = {0, 1, 2};
    static constexpr double kMaxTruncation[3] = {0.15, 0.3, 0.5};
    const double height = label.bbox.y2 - label.bbox.y1;
    for (int level = 0; level < 3; ++level) {
        if (height > kMinHeight[level] && label.occlusion <= kMaxOcclusion[level] &&
            label.truncation <= kMaxTruncation[level]) {
            return KittiDifficulty(level);
        }
    }
    return KittiDifficulty::kNone;
}

// --------------------------------------------------------------------------------------- PNG

std::pair<int, int> ReadPngSize(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        std::error_code ec;
        throw DatasetError(path,
                           fs::exists(path, ec) ? "image cannot be opened" : "image is missing");
    }
    // 8-byte signature, then the IHDR chunk: length (13), "IHDR", width, height (big-endian).
    unsigned char header[24] = {};
    in.read(reinterpret_cast<char*>(header), sizeof(header));
    static constexpr unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (in.gcount() < 8 || !std::equal(kSignature, kSignature + 8, header)) {
        throw DatasetError(path, "not a PNG file (no PNG signature)");
    }
    if (in.gcount() < std::streamsize(sizeof(header))) {
        throw DatasetError(path, "PNG file is truncated before the end of its IHDR header");
    }
    auto be32 = [&](int offset) {
        return (uint32_t(header[offset]) << 24) | (uint32_t(header[offset + 1]) << 16) |
               (uint32_t(header[offset + 2]) << 8) | uint32_t(header[offset + 3]);
    };
    if (be32(8) != 13 ||
        std::string_view(reinterpret_cast<const char*>(header + 12), 4) != "IHDR") {
        throw DatasetError(path, "PNG file does not start with an IHDR chunk");
    }
    const uint32_t width = be32(16);
    const uint32_t height = be32(20);
    // The PNG specification limits both to 1 .. 2^31 - 1.
    if (width == 0 || height == 0 || width > 0x7fffffffu || height > 0x7fffffffu) {
        throw DatasetError(path, "PNG IHDR has an invalid size " + std::to_string(width) + "x" +
                                     std::to_string(height));
    }
    return {int(width), int(height)};
}

// ----------------------------------------------------------------------------------- dataset

KittiDataset::KittiDataset(std::string dataroot, const DatasetOptions& options)
    : split_(options.split.empty() ? "training" : options.split),
      filter_(options.filter),
      limits_(options.plausibility) {
    CheckPlausibilityLimits(limits_);
    if (!options.time.part.empty()) {
        throw std::invalid_argument(
            "KITTI frames have no scenes in time: --time-part needs nuScenes");
    }
    root_ = (fs::path(std::move(dataroot)) / split_).string();
    std::error_code ec;
    if (!fs::is_directory(root_, ec)) {
        throw DatasetError(root_, "KITTI split folder is missing (expected <dataroot>/" + split_ +
                                      " with velodyne/, calib/, image_2/)");
    }
    for (const char* folder : {"velodyne", "calib", "image_2"}) {
        const fs::path dir = fs::path(root_) / folder;
        if (!fs::is_directory(dir, ec)) throw DatasetError(dir.string(), "KITTI folder is missing");
    }
    has_labels_ = fs::is_directory(fs::path(root_) / "label_2", ec);
    if (!has_labels_ && split_ == "training") {
        throw DatasetError((fs::path(root_) / "label_2").string(),
                           "KITTI folder is missing (the training split has labels)");
    }

    const fs::path velodyne = fs::path(root_) / "velodyne";
    for (fs::directory_iterator it(velodyne, ec), end; !ec && it != end; it.increment(ec)) {
        std::error_code type_ec;
        if (it->path().extension() == ".bin" && it->is_regular_file(type_ec)) {
            frame_ids_.push_back(it->path().stem().string());
        }
    }
    if (ec) throw DatasetError(velodyne.string(), "cannot list folder: " + ec.message());
    if (frame_ids_.empty()) throw DatasetError(velodyne.string(), "holds no .bin point files");
    std::sort(frame_ids_.begin(), frame_ids_.end());
}

std::string KittiDataset::LabelDir() const { return (fs::path(root_) / "label_2").string(); }

std::string KittiDataset::CalibPath(const std::string& frame_id) const {
    return (fs::path(root_) / "calib" / (frame_id + ".txt")).string();
}

bool KittiDataset::SkipImplausible(const KittiLabel& label, const Box3D& box,
                                   const std::string& path, size_t index) const {
    if (label.h == -1.0 && label.w == -1.0 && label.l == -1.0) return false;  // no 3D box
    ImplausibleKind kind = ImplausibleKind::kNone;
    const std::string problem = ImplausibleBoxProblem(box, limits_, &kind);
    if (problem.empty()) return false;
    const std::string record = "line " + std::to_string(index + 1) + " (" + label.type + ")";
    skipped_.Note(path, record, kind, problem);
    ProcessSkipLog().Note(path, record, kind, problem);
    return true;
}

Frame KittiDataset::LoadFrame(size_t index, bool with_points) const {
    if (index >= frame_ids_.size()) {
        throw std::out_of_range("KittiDataset::LoadFrame: index " + std::to_string(index) +
                                " >= " + std::to_string(frame_ids_.size()) + " frames");
    }
    const std::string& id = frame_ids_[index];
    const fs::path root(root_);
    Frame frame;
    frame.dataset = "kitti";
    frame.scene = split_;
    frame.token = id;
    frame.lidar_path = (root / "velodyne" / (id + ".bin")).string();

    const KittiCalib calib = ReadKittiCalib(CalibPath(id));
    CameraView view;
    view.name = "image_2";
    view.image_path = (root / "image_2" / (id + ".png")).string();
    const auto [width, height] = ReadPngSize(view.image_path);
    view.camera = calib.Camera2(width, height);
    // The image size is another file's: a calibration that does not fit it is noted, not fatal.
    if (const std::string problem = PrincipalPointProblem(view.camera.K, width, height, limits_);
        !problem.empty()) {
        const std::string record = "P2 (image " + view.image_path + ")";
        skipped_.Note(CalibPath(id), record, ImplausibleKind::kCalibration, problem);
        ProcessSkipLog().Note(CalibPath(id), record, ImplausibleKind::kCalibration, problem);
    }
    view.token = id;
    frame.cameras.push_back(std::move(view));

    // A point-count filter needs the points even when the caller does not want them back.
    const bool count_points = with_points || filter_.min_lidar_points > 0;
    if (count_points) ReadFloatPointFile(frame.lidar_path, 4, &frame.points, &frame.intensity);

    if (has_labels_) {
        const std::string label_path = (fs::path(LabelDir()) / (id + ".txt")).string();
        const auto labels = ReadKittiLabels(label_path);
        for (size_t i = 0; i < labels.size(); ++i) {
            const KittiLabel& label = labels[i];
            // DontCare marks an unlabelled image region, not an object: it has no 3D box (sizes
            // -1, location -1000). The KITTI evaluation reads it from ReadKittiLabels.
            if (label.type == "DontCare") continue;
            Annotation annotation;
            annotation.token = id + "_" + std::to_string(i);
            annotation.category = label.type;
            annotation.detection_class = KittiDetectionClass(label.type);
            annotation.box = KittiLabelToLidarBox(label, calib);
            if (SkipImplausible(label, annotation.box, label_path, i)) continue;
            annotation.box_global = annotation.box;
            annotation.truncation = label.truncation;
            annotation.occlusion = label.occlusion;
            annotation.alpha = label.alpha;
            annotation.bbox2d = label.bbox;
            annotation.difficulty = ComputeKittiDifficulty(label);
            if (count_points)
                annotation.num_lidar_pts = CountPointsInBox(frame.points, annotation.box);
            if (PassesFilter(annotation, filter_))
                frame.annotations.push_back(std::move(annotation));
        }
    }
    if (!with_points) {
        frame.points.resize(3, 0);
        frame.intensity.clear();
    }
    return frame;
}

}  // namespace frustum3d
