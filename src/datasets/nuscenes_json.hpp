#pragma once
// Internal to the nuScenes loader: reading one table with simdjson On-Demand (a table file mapped
// or read, each record's fields by key, the values' checks, references resolved to table
// indices), for the table readers (nuscenes_tables.cpp, nuscenes_sample_data.cpp,
// nuscenes_annotations.cpp). A problem is thrown as RecordError and named with the file, table,
// record and token by ForEachRecord.

#include <simdjson.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "frustum3d/core/geometry/transform.hpp"
#include "frustum3d/io/errors.hpp"
#include "frustum3d/io/files.hpp"
#include "nuscenes_tables.hpp"

namespace frustum3d::nuscenes_internal {

namespace fs = std::filesystem;
namespace od = simdjson::ondemand;

/// A problem with one record; ForEachRecord adds the file, table, record number and the token when
/// the record's fields are read (checks of values run then, so their messages name it).
class RecordError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
    RecordError(std::string_view token, const std::string& problem)
        : std::runtime_error(problem), token_(token) {}
    const std::string& token() const { return token_; }

  private:
    std::string token_;
};

inline std::string Quoted(std::string_view text) {
    std::string quoted;  // appended, not "'" + text + "'": GCC 12 -O3 warns (-Wrestrict) on that
    quoted.reserve(text.size() + 2);
    quoted += '\'';
    quoted += text;
    quoted += '\'';
    return quoted;
}

/// A table file mapped read-only with simdjson's padding after it. Mapping instead of reading
/// skips a copy and the page faults of a fresh buffer: sample_annotation.json of v1.0-trainval is
/// ~500 MB. The padding comes from an anonymous mapping reserved first, with the file mapped over
/// its start; the kernel zero-fills the file's last partial page.
class MappedFile {
  public:
    explicit MappedFile(const std::string& path);
    ~MappedFile();
    MappedFile(const MappedFile&) = delete;
    MappedFile& operator=(const MappedFile&) = delete;

    bool ok() const { return data_ != nullptr; }
    simdjson::padded_string_view view() const {
        return simdjson::padded_string_view(data_, size_, mapped_);
    }

  private:
    const char* data_ = nullptr;
    size_t size_ = 0;
    size_t mapped_ = 0;
};

/// The key of the field being read, for the messages of simdjson's type errors (which name no
/// field); a view into the table's document, set by Key and cleared per record.
inline thread_local std::string_view t_field;

/// A record's field key; remembers it as the field being read.
template <class Field>
od::raw_json_string Key(Field& field) {
    const od::raw_json_string key = field.key();
    const char* raw = key.raw();
    size_t n = 0;  // the document is padded and the key is quoted: the scan stops in it
    while (n < 64 && raw[n] != '"' && raw[n] != '\\' && raw[n] != '\0') ++n;
    t_field = std::string_view(raw, n);
    return key;
}

/// Parses DATAROOT/VERSION/<table>.json and calls `fn(object)` for every record.
template <class Fn>
size_t ForEachRecord(od::parser& parser, const std::string& version_dir, const std::string& table,
                     Fn&& fn) {
    const std::string path = (fs::path(version_dir) / (table + ".json")).string();
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) {
        throw DatasetError(path, "missing nuScenes table " + Quoted(table));
    }
    if (const auto bytes = fs::file_size(path, ec); !ec) {
        CheckFileSize(path, size_t(bytes), kMaxNuScenesTableBytes, "table",
                      "kMaxNuScenesTableBytes");
    }
    // Empty files and file systems without mmap take the plain read.
    const MappedFile mapped(path);
    simdjson::padded_string copy;
    if (!mapped.ok()) {
        if (const auto error = simdjson::padded_string::load(path).get(copy); error) {
            throw DatasetError(
                path, "cannot read table " + Quoted(table) + ": " + simdjson::error_message(error));
        }
    }
    const simdjson::padded_string_view json =
        mapped.ok() ? mapped.view() : simdjson::padded_string_view(copy);
    size_t record = 0;
    t_field = {};
    try {
        od::document doc = parser.iterate(json);
        od::array records = doc.get_array();
        for (auto element : records) {
            t_field = {};
            od::object object = element.get_object();
            fn(object);
            ++record;
        }
        t_field = {};
        // Anything after the closing bracket is an error; at the end there is no location.
        const char* rest = nullptr;
        if (doc.current_location().get(rest) == simdjson::SUCCESS) {
            throw simdjson::simdjson_error(simdjson::TRAILING_CONTENT);
        }
    } catch (const simdjson::simdjson_error& e) {
        if (e.error() == simdjson::CAPACITY) {
            throw DatasetError(path, "table " + Quoted(table) + " is larger than simdjson's 4 GiB");
        }
        const std::string field = t_field.empty() ? "" : ", field " + Quoted(t_field);
        t_field = {};
        throw DatasetError(path, "malformed JSON in table " + Quoted(table) + " (record " +
                                     std::to_string(record) + field + "): " + e.what());
    } catch (const RecordError& e) {
        const std::string token = e.token().empty() ? "" : " (token " + Quoted(e.token()) + ")";
        throw DatasetError(path, "table " + Quoted(table) + " record " + std::to_string(record) +
                                     token + ": " + e.what());
    }
    return record;
}

/// Bit flags for the fields a record has seen, to report missing required fields.
class FieldSet {
  public:
    void Set(int bit) { bits_ |= 1u << bit; }
    /// Throws RecordError naming the first field of `names` whose bit is not set.
    template <size_t N>
    void Require(const std::array<const char*, N>& names) const {
        for (size_t i = 0; i < N; ++i) {
            if ((bits_ & (1u << i)) == 0) throw RecordError("missing field " + Quoted(names[i]));
        }
    }

  private:
    uint32_t bits_ = 0;
};

/// A string value as a view: into the input when it holds no escapes (nearly always: tokens,
/// names, file names), else unescaped by simdjson. Valid while the table's document is alive.
/// Skipping the unescaping into simdjson's string buffer saves time and memory on big tables.
inline std::string_view Str(od::value value) {
    std::string_view raw = value.raw_json_token();
    while (!raw.empty() &&
           (raw.back() == ' ' || raw.back() == '\n' || raw.back() == '\r' || raw.back() == '\t')) {
        raw.remove_suffix(1);
    }
    if (raw.size() >= 2 && raw.front() == '"' && raw.back() == '"') {
        const std::string_view inner = raw.substr(1, raw.size() - 2);
        if (inner.find('\\') == std::string_view::npos) return inner;
    }
    return value.get_string();  // escapes, or not a string (an error)
}

template <size_t N>
std::array<double, N> ReadDoubles(od::value value, const char* field) {
    std::array<double, N> out{};
    size_t n = 0;
    for (auto element : value.get_array()) {
        if (n == N)
            throw RecordError(std::string(field) + " has more than " + std::to_string(N) +
                              " numbers");
        out[n] = element.get_double();
        if (!std::isfinite(out[n])) throw RecordError(std::string(field) + " is not finite");
        ++n;
    }
    if (n != N)
        throw RecordError(std::string(field) + " must have " + std::to_string(N) +
                          " numbers, not " + std::to_string(n));
    return out;
}

template <size_t N>
inline std::string FormatList(const std::array<double, N>& values) {
    std::string text = "[";
    for (size_t i = 0; i < N; ++i) {
        char buffer[32];
        std::snprintf(buffer, sizeof buffer, "%.9g", values[i]);
        text += (i ? ", " : "") + std::string(buffer);
    }
    return text + "]";
}

/// camera_intrinsic: [] for non-cameras, else a 3x3 row-major matrix.
inline bool ReadIntrinsic(od::value value, Eigen::Matrix3d* K) {
    int rows = 0;
    for (auto row : value.get_array()) {
        if (rows == 3) throw RecordError("camera_intrinsic has more than 3 rows");
        const auto values = ReadDoubles<3>(row.value(), "camera_intrinsic row");
        for (int c = 0; c < 3; ++c) (*K)(rows, c) = values[size_t(c)];
        ++rows;
    }
    if (rows != 0 && rows != 3) throw RecordError("camera_intrinsic must be [] or 3x3");
    return rows == 3;
}

/// Projection reads fx, fy, cx, cy only (and divides by the focal lengths): anything else of a
/// pinhole matrix [[fx, 0, cx], [0, fy, cy], [0, 0, 1]] would be ignored silently.
inline void CheckPinhole(const Eigen::Matrix3d& K, std::string_view token) {
    const bool pinhole = K(0, 0) > 0.0 && K(1, 1) > 0.0 && K(0, 1) == 0.0 && K(1, 0) == 0.0 &&
                         K(2, 0) == 0.0 && K(2, 1) == 0.0 && std::abs(K(2, 2) - 1.0) < 1e-9;
    if (!pinhole) {
        throw RecordError(token,
                          "camera_intrinsic is not a pinhole matrix [[fx,0,cx],[0,fy,cy],"
                          "[0,0,1]] with fx, fy > 0");
    }
}

/// |norm - 1| a rotation quaternion may have: files print 6 to 17 digits, a quaternion of
/// another norm is a damaged record rather than rounding.
inline constexpr double kUnitNormTolerance = 1e-3;

inline Eigen::Quaterniond UnitQuaternion(const std::array<double, 4>& wxyz, const char* field,
                                         std::string_view token) {
    const double norm =
        std::sqrt(wxyz[0] * wxyz[0] + wxyz[1] * wxyz[1] + wxyz[2] * wxyz[2] + wxyz[3] * wxyz[3]);
    if (!(std::abs(norm - 1.0) <= kUnitNormTolerance)) {
        char buffer[32];
        std::snprintf(buffer, sizeof buffer, "%.6g", norm);
        throw RecordError(token, std::string(field) + " (w, x, y, z) " + FormatList(wxyz) +
                                     " has norm " + buffer +
                                     ", not 1 (a rotation quaternion is of unit norm within 1e-3)");
    }
    return QuaternionFromWxyz(wxyz);
}

inline Eigen::Vector3d ReadVector3(od::value value, const char* field) {
    const auto xyz = ReadDoubles<3>(value, field);
    return {xyz[0], xyz[1], xyz[2]};
}

inline int64_t ReadInt(od::value value) { return value.get_int64(); }

/// Looks up a referenced token; a miss is a dangling reference.
inline uint32_t Resolve(const TokenTable& table, std::string_view token, const char* field,
                        const char* target_table) {
    const uint32_t index = table.Find(token);
    if (index == kNone) {
        throw RecordError(std::string(field) + " " + Quoted(token) + " is not in " + target_table +
                          ".json");
    }
    return index;
}

/// Resolve with a memory of the last token: annotations and sample_data come grouped by sample,
/// so most lookups repeat the previous one.
class CachedResolver {
  public:
    CachedResolver(const TokenTable& table, const char* field, const char* target_table)
        : table_(table), field_(field), target_table_(target_table) {}
    uint32_t operator()(std::string_view token) {
        if (index_ == kNone || token != last_) {
            index_ = Resolve(table_, token, field_, target_table_);
            last_ = token;
        }
        return index_;
    }

  private:
    const TokenTable& table_;
    const char* field_;
    const char* target_table_;
    std::string_view last_;  ///< into the current document
    uint32_t index_ = kNone;
};

inline void InsertToken(TokenTable* table, std::string_view token) {
    if (token.empty()) throw RecordError("empty token");
    if (table->Insert(token) == kNone) throw RecordError("duplicate token " + Quoted(token));
}

inline uint8_t SlotOfChannel(std::string_view channel) {
    if (channel == "LIDAR_TOP") return 0;
    for (size_t i = 0; i < kNuScenesCameras.size(); ++i) {
        if (channel == kNuScenesCameras[i]) return uint8_t(i + 1);
    }
    return kNoSlot;
}

/// "v0-40" -> 1 ... "v80-100" -> 4; the devkit's tokens "1".."4" as a fallback; else 0.
inline int8_t VisibilityLevel(std::string_view level, std::string_view token) {
    static constexpr std::array<std::string_view, 4> kLevels = {"v0-40", "v40-60", "v60-80",
                                                                "v80-100"};
    for (size_t i = 0; i < kLevels.size(); ++i) {
        if (level == kLevels[i]) return int8_t(i + 1);
    }
    if (token.size() == 1 && token[0] >= '1' && token[0] <= '4') return int8_t(token[0] - '0');
    return 0;
}

// ---------------------------------------------------------------------------------------------
// The table readers of their own files.

using Tables = NuScenesDataset::Tables;

/// sample_data.json: keyframes of LIDAR_TOP and the cameras are kept (with `keep_sweeps` also the
/// LIDAR_TOP sweeps and the prev links of every LIDAR_TOP record); their ego_pose tokens are
/// collected in `ego_pose_slots` (token -> index into Tables::ego_poses) for ReadEgoPoses to fill
/// (nuscenes_sample_data.cpp).
void ReadSampleData(od::parser& parser, bool keep_sweeps, Tables* t, TokenTable* ego_pose_slots,
                    std::vector<uint32_t>* ego_pose_requester);
/// ego_pose.json: the poses ReadSampleData asked for (nuscenes_sample_data.cpp).
void ReadEgoPoses(od::parser& parser, Tables* t, const TokenTable& ego_pose_slots,
                  const std::vector<uint32_t>& ego_pose_requester);
/// sample_annotation.json (nuscenes_annotations.cpp).
void ReadAnnotations(od::parser& parser, Tables* t);

}  // namespace frustum3d::nuscenes_internal
