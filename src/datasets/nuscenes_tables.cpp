// Parsing of the nuScenes v1.0 tables with simdjson On-Demand. Each table is one JSON array of
// objects; fields are read in whatever order a file has them, and only what frames need is kept.
// References between tables are resolved (and dangling tokens reported) while reading, which is
// why the tables are read in dependency order.

#include "nuscenes_tables.hpp"

#include <fcntl.h>
#include <simdjson.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include "frustum3d/core/detector/detection_classes.hpp"
#include "frustum3d/core/geometry/transform.hpp"
#include "frustum3d/io/errors.hpp"
#include "frustum3d/io/files.hpp"

namespace frustum3d::nuscenes_internal {
namespace {

namespace fs = std::filesystem;
namespace od = simdjson::ondemand;

// ---------------------------------------------------------------------------------------------
// Tokens.

int HexDigit(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    return -1;
}

}  // namespace

bool ParseHexToken(std::string_view text, HexToken* token) {
    if (text.size() != 32) return false;
    uint64_t halves[2] = {0, 0};
    for (size_t i = 0; i < 32; ++i) {
        const int digit = HexDigit(text[i]);
        if (digit < 0) return false;
        halves[i / 16] = (halves[i / 16] << 4) | uint64_t(digit);
    }
    token->hi = halves[0];
    token->lo = halves[1];
    return true;
}

namespace {

std::string FormatHexToken(const HexToken& token) {
    static constexpr char kDigits[] = "0123456789abcdef";
    std::string text(32, '0');
    for (int i = 0; i < 16; ++i) {
        text[size_t(15 - i)] = kDigits[(token.hi >> (4 * i)) & 0xF];
        text[size_t(31 - i)] = kDigits[(token.lo >> (4 * i)) & 0xF];
    }
    return text;
}

}  // namespace

uint32_t TokenList::Append(std::string_view token) {
    const auto index = uint32_t(keys_.size());
    HexToken key;
    if (!ParseHexToken(token, &key)) {
        other_.emplace(index, std::string(token));
        key = HexToken{};
    }
    keys_.push_back(key);
    return index;
}

std::string TokenList::Get(uint32_t index) const {
    if (!other_.empty()) {
        if (const auto it = other_.find(index); it != other_.end()) return it->second;
    }
    return FormatHexToken(keys_.at(index));
}

void TokenTable::Reserve(size_t n) {
    TokenList::Reserve(n);
    hex_index_.reserve(n);
}

uint32_t TokenTable::Insert(std::string_view token) {
    const auto index = uint32_t(keys_.size());
    HexToken key;
    if (ParseHexToken(token, &key)) {
        if (!hex_index_.emplace(key, index).second) return kNone;
    } else if (!other_index_.emplace(std::string(token), index).second) {
        return kNone;
    }
    Append(token);
    return index;
}

uint32_t TokenTable::Find(std::string_view token) const {
    HexToken key;
    if (ParseHexToken(token, &key)) {
        const auto it = hex_index_.find(key);
        return it == hex_index_.end() ? kNone : it->second;
    }
    const auto it = other_index_.find(token);
    return it == other_index_.end() ? kNone : it->second;
}

namespace {

// ---------------------------------------------------------------------------------------------
// Reading one table.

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

std::string Quoted(std::string_view text) {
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
    explicit MappedFile(const std::string& path) {
        const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
        if (fd < 0) return;
        struct stat info {};
        if (::fstat(fd, &info) == 0 && S_ISREG(info.st_mode) && info.st_size > 0) {
            size_ = size_t(info.st_size);
            const size_t page = size_t(::sysconf(_SC_PAGESIZE));
            mapped_ = (size_ + simdjson::SIMDJSON_PADDING + page - 1) / page * page;
            void* area = ::mmap(nullptr, mapped_, PROT_READ, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
            if (area != MAP_FAILED) {
                void* file =
                    ::mmap(area, size_, PROT_READ, MAP_PRIVATE | MAP_FIXED | MAP_POPULATE, fd, 0);
                if (file == MAP_FAILED) {
                    ::munmap(area, mapped_);
                } else {
                    data_ = static_cast<const char*>(file);
                }
            }
        }
        ::close(fd);
    }
    ~MappedFile() {
        if (data_ != nullptr) ::munmap(const_cast<char*>(data_), mapped_);
    }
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
thread_local std::string_view t_field;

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
std::string_view Str(od::value value) {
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
std::string FormatList(const std::array<double, N>& values) {
    std::string text = "[";
    for (size_t i = 0; i < N; ++i) {
        char buffer[32];
        std::snprintf(buffer, sizeof buffer, "%.9g", values[i]);
        text += (i ? ", " : "") + std::string(buffer);
    }
    return text + "]";
}

/// camera_intrinsic: [] for non-cameras, else a 3x3 row-major matrix.
bool ReadIntrinsic(od::value value, Eigen::Matrix3d* K) {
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
void CheckPinhole(const Eigen::Matrix3d& K, std::string_view token) {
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
constexpr double kUnitNormTolerance = 1e-3;

Eigen::Quaterniond UnitQuaternion(const std::array<double, 4>& wxyz, const char* field,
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

Eigen::Vector3d ReadVector3(od::value value, const char* field) {
    const auto xyz = ReadDoubles<3>(value, field);
    return {xyz[0], xyz[1], xyz[2]};
}

int64_t ReadInt(od::value value) { return value.get_int64(); }

/// Looks up a referenced token; a miss is a dangling reference.
uint32_t Resolve(const TokenTable& table, std::string_view token, const char* field,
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

void InsertToken(TokenTable* table, std::string_view token) {
    if (token.empty()) throw RecordError("empty token");
    if (table->Insert(token) == kNone) throw RecordError("duplicate token " + Quoted(token));
}

uint8_t SlotOfChannel(std::string_view channel) {
    if (channel == "LIDAR_TOP") return 0;
    for (size_t i = 0; i < kNuScenesCameras.size(); ++i) {
        if (channel == kNuScenesCameras[i]) return uint8_t(i + 1);
    }
    return kNoSlot;
}

/// "v0-40" -> 1 ... "v80-100" -> 4; the devkit's tokens "1".."4" as a fallback; else 0.
int8_t VisibilityLevel(std::string_view level, std::string_view token) {
    static constexpr std::array<std::string_view, 4> kLevels = {"v0-40", "v40-60", "v60-80",
                                                                "v80-100"};
    for (size_t i = 0; i < kLevels.size(); ++i) {
        if (level == kLevels[i]) return int8_t(i + 1);
    }
    if (token.size() == 1 && token[0] >= '1' && token[0] <= '4') return int8_t(token[0] - '0');
    return 0;
}

// ---------------------------------------------------------------------------------------------
// The tables, in dependency order.

using Tables = NuScenesDataset::Tables;

void ReadSensors(od::parser& parser, Tables* t) {
    t->counts.sensor = ForEachRecord(parser, t->version_dir, "sensor", [&](od::object& object) {
        static constexpr std::array<const char*, 2> kRequired = {"token", "channel"};
        FieldSet seen;
        SensorRecord record;
        std::string_view token;
        for (auto field : object) {
            const od::raw_json_string key = Key(field);
            if (key == "token") {
                token = Str(field.value());
                seen.Set(0);
            } else if (key == "channel") {
                record.channel = Str(field.value());
                seen.Set(1);
            } else if (key == "modality") {
                record.modality = Str(field.value());
            }
        }
        seen.Require(kRequired);
        InsertToken(&t->sensor_tokens, token);
        record.slot = SlotOfChannel(record.channel);
        t->sensors.push_back(std::move(record));
    });
}

void ReadCalibratedSensors(od::parser& parser, Tables* t) {
    t->counts.calibrated_sensor =
        ForEachRecord(parser, t->version_dir, "calibrated_sensor", [&](od::object& object) {
            static constexpr std::array<const char*, 4> kRequired = {"token", "sensor_token",
                                                                     "translation", "rotation"};
            FieldSet seen;
            CalibratedSensorRecord record;
            std::string_view token;
            Eigen::Vector3d translation;
            std::array<double, 4> rotation{};
            for (auto field : object) {
                const od::raw_json_string key = Key(field);
                if (key == "token") {
                    token = Str(field.value());
                    seen.Set(0);
                } else if (key == "sensor_token") {
                    record.sensor =
                        Resolve(t->sensor_tokens, Str(field.value()), "sensor_token", "sensor");
                    seen.Set(1);
                } else if (key == "translation") {
                    translation = ReadVector3(field.value(), "translation");
                    seen.Set(2);
                } else if (key == "rotation") {
                    rotation = ReadDoubles<4>(field.value(), "rotation");
                    seen.Set(3);
                } else if (key == "camera_intrinsic") {
                    record.has_intrinsic = ReadIntrinsic(field.value(), &record.K);
                }
            }
            seen.Require(kRequired);
            if (record.has_intrinsic) CheckPinhole(record.K, token);
            InsertToken(&t->calibrated_sensor_tokens, token);
            record.T_ego_sensor =
                MakeTransform(translation, UnitQuaternion(rotation, "rotation", token));
            t->calibrated_sensors.push_back(record);
        });
}

void ReadLogs(od::parser& parser, Tables* t) {
    t->counts.log = ForEachRecord(parser, t->version_dir, "log", [&](od::object& object) {
        static constexpr std::array<const char*, 1> kRequired = {"token"};
        FieldSet seen;
        LogRecord record;
        std::string_view token;
        for (auto field : object) {
            const od::raw_json_string key = Key(field);
            if (key == "token") {
                token = Str(field.value());
                seen.Set(0);
            } else if (key == "logfile") {
                record.logfile = Str(field.value());
            } else if (key == "location") {
                record.location = Str(field.value());
            }
        }
        seen.Require(kRequired);
        InsertToken(&t->log_tokens, token);
        t->logs.push_back(std::move(record));
    });
}

void ReadScenes(od::parser& parser, Tables* t) {
    t->counts.scene = ForEachRecord(parser, t->version_dir, "scene", [&](od::object& object) {
        static constexpr std::array<const char*, 3> kRequired = {"token", "name", "log_token"};
        FieldSet seen;
        SceneRecord record;
        std::string_view token;
        for (auto field : object) {
            const od::raw_json_string key = Key(field);
            if (key == "token") {
                token = Str(field.value());
                seen.Set(0);
            } else if (key == "name") {
                record.name = Str(field.value());
                seen.Set(1);
            } else if (key == "log_token") {
                record.log = Resolve(t->log_tokens, Str(field.value()), "log_token", "log");
                seen.Set(2);
            } else if (key == "description") {
                record.description = Str(field.value());
            }
        }
        seen.Require(kRequired);
        InsertToken(&t->scene_tokens, token);
        t->scenes.push_back(std::move(record));
    });
    // Scene names select scenes, so they must be unique.
    std::vector<std::string_view> names;
    for (const auto& scene : t->scenes) names.push_back(scene.name);
    std::sort(names.begin(), names.end());
    if (const auto it = std::adjacent_find(names.begin(), names.end()); it != names.end()) {
        throw DatasetError((fs::path(t->version_dir) / "scene.json").string(),
                           "duplicate scene name " + Quoted(*it));
    }
}

/// A scene's samples chain by prev/next in increasing timestamps, each in the scene of its
/// neighbours, and each naming its neighbour back. `links[s]` = {prev, next} tokens of sample s.
void CheckSampleChains(const Tables& t, const std::vector<std::array<std::string, 2>>& links) {
    const std::string path = (fs::path(t.version_dir) / "sample.json").string();
    for (uint32_t s = 0; s < links.size(); ++s) {
        for (int side = 0; side < 2; ++side) {
            const std::string& link = links[s][size_t(side)];
            if (link.empty()) continue;
            const char* field = side == 0 ? "prev" : "next";
            const std::string where =
                "sample " + Quoted(t.sample_tokens.Get(s)) + ": " + field + " " + Quoted(link);
            const uint32_t other = t.sample_tokens.Find(link);
            if (other == kNone) throw DatasetError(path, where + " is not in sample.json");
            if (t.samples[other].scene != t.samples[s].scene) {
                throw DatasetError(path, where + " is a sample of another scene_token");
            }
            const int64_t before = t.samples[side == 0 ? other : s].timestamp;
            const int64_t after = t.samples[side == 0 ? s : other].timestamp;
            if (!(after > before)) {
                throw DatasetError(path, where + ": timestamps do not increase along prev/next (" +
                                             std::to_string(before) + " then " +
                                             std::to_string(after) + ")");
            }
            const std::string& back = links[other][size_t(1 - side)];
            if (back != t.sample_tokens.Get(s)) {
                throw DatasetError(path, where + " does not name this sample as its " +
                                             (side == 0 ? "next" : "prev"));
            }
        }
    }
}

void ReadSamples(od::parser& parser, Tables* t) {
    // The prev/next tokens (copies: the table's file is unmapped after it is read), checked once
    // every sample is known.
    std::vector<std::array<std::string, 2>> links;
    t->counts.sample = ForEachRecord(parser, t->version_dir, "sample", [&](od::object& object) {
        static constexpr std::array<const char*, 3> kRequired = {"token", "timestamp",
                                                                 "scene_token"};
        FieldSet seen;
        SampleRecord record;
        record.keyframes.fill(kNone);
        std::string_view token;
        std::array<std::string, 2> link;
        for (auto field : object) {
            const od::raw_json_string key = Key(field);
            if (key == "token") {
                token = Str(field.value());
                seen.Set(0);
            } else if (key == "timestamp") {
                record.timestamp = ReadInt(field.value());
                seen.Set(1);
            } else if (key == "scene_token") {
                record.scene = Resolve(t->scene_tokens, Str(field.value()), "scene_token", "scene");
                seen.Set(2);
            } else if (key == "prev" || key == "next") {
                link[key == "prev" ? 0 : 1] = std::string(Str(field.value()));
            }
        }
        seen.Require(kRequired);
        InsertToken(&t->sample_tokens, token);
        t->samples.push_back(record);
        links.push_back(std::move(link));
    });
    CheckSampleChains(*t, links);
}

void ReadCategories(od::parser& parser, Tables* t) {
    t->counts.category = ForEachRecord(parser, t->version_dir, "category", [&](od::object& object) {
        static constexpr std::array<const char*, 2> kRequired = {"token", "name"};
        FieldSet seen;
        CategoryRecord record;
        std::string_view token;
        for (auto field : object) {
            const od::raw_json_string key = Key(field);
            if (key == "token") {
                token = Str(field.value());
                seen.Set(0);
            } else if (key == "name") {
                record.name = Str(field.value());
                seen.Set(1);
            }
        }
        seen.Require(kRequired);
        InsertToken(&t->category_tokens, token);
        record.detection_class = NuScenesDetectionClass(record.name);
        t->categories.push_back(std::move(record));
    });
}

void ReadAttributes(od::parser& parser, Tables* t) {
    t->counts.attribute =
        ForEachRecord(parser, t->version_dir, "attribute", [&](od::object& object) {
            static constexpr std::array<const char*, 2> kRequired = {"token", "name"};
            FieldSet seen;
            std::string_view token;
            std::string name;
            for (auto field : object) {
                const od::raw_json_string key = Key(field);
                if (key == "token") {
                    token = Str(field.value());
                    seen.Set(0);
                } else if (key == "name") {
                    name = Str(field.value());
                    seen.Set(1);
                }
            }
            seen.Require(kRequired);
            if (t->attribute_names.size() >= 0xFFFF) throw RecordError("too many attributes");
            InsertToken(&t->attribute_tokens, token);
            t->attribute_names.push_back(std::move(name));
        });
}

void ReadVisibilities(od::parser& parser, Tables* t) {
    t->counts.visibility =
        ForEachRecord(parser, t->version_dir, "visibility", [&](od::object& object) {
            static constexpr std::array<const char*, 1> kRequired = {"token"};
            FieldSet seen;
            std::string_view token;
            std::string_view level;
            for (auto field : object) {
                const od::raw_json_string key = Key(field);
                if (key == "token") {
                    token = Str(field.value());
                    seen.Set(0);
                } else if (key == "level") {
                    level = Str(field.value());
                }
            }
            seen.Require(kRequired);
            InsertToken(&t->visibility_tokens, token);
            t->visibility_levels.push_back(VisibilityLevel(level, token));
        });
}

void ReadInstances(od::parser& parser, Tables* t) {
    t->counts.instance = ForEachRecord(parser, t->version_dir, "instance", [&](od::object& object) {
        static constexpr std::array<const char*, 2> kRequired = {"token", "category_token"};
        FieldSet seen;
        std::string_view token;
        uint32_t category = kNone;
        for (auto field : object) {
            const od::raw_json_string key = Key(field);
            if (key == "token") {
                token = Str(field.value());
                seen.Set(0);
            } else if (key == "category_token") {
                category =
                    Resolve(t->category_tokens, Str(field.value()), "category_token", "category");
                seen.Set(1);
            }
        }
        seen.Require(kRequired);
        InsertToken(&t->instance_tokens, token);
        t->instance_categories.push_back(category);
    });
}

/// A kept record's ego pose: its slot in `ego_pose_slots` (token -> index into
/// Tables::ego_poses), requested by `requester` (a keyframe or a kSweepBit sweep reference) for
/// ReadEgoPoses to fill.
uint32_t EgoPoseSlot(std::string_view ego_pose_token, uint32_t requester,
                     TokenTable* ego_pose_slots, std::vector<uint32_t>* ego_pose_requester) {
    if (ego_pose_token.empty()) throw RecordError("empty ego_pose_token");
    uint32_t ego = ego_pose_slots->Find(ego_pose_token);
    if (ego == kNone) {
        ego = ego_pose_slots->Insert(ego_pose_token);
        ego_pose_requester->push_back(requester);
    }
    return ego;
}

/// The LIDAR_TOP records' prev links, resolved once every record is read.
struct ScanLinks {
    TokenTable tokens;              ///< LIDAR_TOP sample_data tokens kept, in reading order
    std::vector<uint32_t> refs;     ///< per token: its keyframe or kSweepBit sweep reference
    std::vector<std::string> prev;  ///< per token: the prev token as written ("" at the start)
};

void ResolveScanLinks(const ScanLinks& links, Tables* t) {
    for (size_t i = 0; i < links.refs.size(); ++i) {
        if (links.prev[i].empty()) continue;
        const uint32_t prev = links.tokens.Find(links.prev[i]);
        // A prev that is no kept LIDAR_TOP record (another sensor's, or missing) ends the chain.
        if (prev == kNone) continue;
        const uint32_t ref = links.refs[i];
        KeyframeRecord& record = ref & kSweepBit ? t->sweeps[ref & ~kSweepBit] : t->keyframes[ref];
        record.prev_scan = links.refs[prev];
    }
}

/// Keyframes of LIDAR_TOP and the cameras are kept (with `keep_sweeps` also the LIDAR_TOP
/// sweeps and the prev links of every LIDAR_TOP record); their ego_pose tokens are collected in
/// `ego_pose_slots` (token -> index into Tables::ego_poses) for ReadEgoPoses to fill.
void ReadSampleData(od::parser& parser, bool keep_sweeps, Tables* t, TokenTable* ego_pose_slots,
                    std::vector<uint32_t>* ego_pose_requester) {
    size_t kept = 0;
    ScanLinks links;
    CachedResolver sample_of(t->sample_tokens, "sample_token", "sample");
    t->counts.sample_data =
        ForEachRecord(parser, t->version_dir, "sample_data", [&](od::object& object) {
            static constexpr std::array<const char*, 5> kRequired = {
                "token", "sample_token", "ego_pose_token", "calibrated_sensor_token",
                "is_key_frame"};
            FieldSet seen;
            std::string_view token, ego_pose_token, filename, prev;
            uint32_t sample = kNone, calibrated = kNone;
            int64_t timestamp = 0, width = 0, height = 0;
            bool key_frame = false;
            for (auto field : object) {
                const od::raw_json_string key = Key(field);
                if (key == "token") {
                    token = Str(field.value());
                    seen.Set(0);
                } else if (key == "sample_token") {
                    sample = sample_of(Str(field.value()));
                    seen.Set(1);
                } else if (key == "ego_pose_token") {
                    ego_pose_token = Str(field.value());
                    seen.Set(2);
                } else if (key == "calibrated_sensor_token") {
                    calibrated = Resolve(t->calibrated_sensor_tokens, Str(field.value()),
                                         "calibrated_sensor_token", "calibrated_sensor");
                    seen.Set(3);
                } else if (key == "is_key_frame") {
                    key_frame = field.value().get_bool();
                    seen.Set(4);
                } else if (key == "timestamp") {
                    timestamp = ReadInt(field.value());
                } else if (key == "width") {
                    width = ReadInt(field.value());
                } else if (key == "height") {
                    height = ReadInt(field.value());
                } else if (key == "filename") {
                    filename = Str(field.value());
                } else if (key == "prev" && keep_sweeps) {
                    prev = Str(field.value());
                }
            }
            seen.Require(kRequired);
            const CalibratedSensorRecord& calib = t->calibrated_sensors[calibrated];
            const uint8_t slot = t->sensors[calib.sensor].slot;
            if (slot == kNoSlot || (!key_frame && (slot != 0 || !keep_sweeps))) return;
            if (slot > 0 && !calib.has_intrinsic) {
                throw RecordError("camera " + t->sensors[calib.sensor].channel +
                                  ": calibrated_sensor " +
                                  Quoted(t->calibrated_sensor_tokens.Get(calibrated)) +
                                  " has no camera_intrinsic");
            }
            if (slot > 0 && (width <= 0 || height <= 0)) {
                throw RecordError("camera keyframe without a positive width and height");
            }
            if (filename.empty()) throw RecordError("empty filename");
            KeyframeRecord record;
            record.calibrated_sensor = calibrated;
            record.timestamp = timestamp;
            record.width = int32_t(width);
            record.height = int32_t(height);
            record.filename = std::string(filename);
            uint32_t ref = 0;
            if (key_frame) {
                uint32_t& keyframe_of_slot = t->samples[sample].keyframes[slot];
                if (keyframe_of_slot != kNone) {
                    throw RecordError("sample " + Quoted(t->sample_tokens.Get(sample)) +
                                      " has two keyframes of " + t->sensors[calib.sensor].channel);
                }
                ref = keyframe_of_slot = uint32_t(kept++);
                t->keyframe_tokens.Append(token);
                record.ego_pose =
                    EgoPoseSlot(ego_pose_token, ref, ego_pose_slots, ego_pose_requester);
                t->keyframes.push_back(std::move(record));
            } else {
                ref = kSweepBit | uint32_t(t->sweeps.size());
                t->sweep_tokens.Append(token);
                record.ego_pose =
                    EgoPoseSlot(ego_pose_token, ref, ego_pose_slots, ego_pose_requester);
                t->sweeps.push_back(std::move(record));
            }
            if (slot == 0 && keep_sweeps) {
                if (links.tokens.Insert(token) == kNone) {
                    throw RecordError("duplicate token " + Quoted(token));
                }
                links.refs.push_back(ref);
                links.prev.emplace_back(prev);
            }
        });
    t->counts.keyframe_sample_data = kept;
    ResolveScanLinks(links, t);
}

void ReadEgoPoses(od::parser& parser, Tables* t, const TokenTable& ego_pose_slots,
                  const std::vector<uint32_t>& ego_pose_requester) {
    t->ego_poses.assign(ego_pose_slots.Size(), Transform::Identity());
    std::vector<bool> found(ego_pose_slots.Size(), false);
    t->counts.ego_pose = ForEachRecord(parser, t->version_dir, "ego_pose", [&](od::object& object) {
        static constexpr std::array<const char*, 3> kRequired = {"token", "translation",
                                                                 "rotation"};
        FieldSet seen;
        std::string_view token;
        Eigen::Vector3d translation;
        std::array<double, 4> rotation{};
        for (auto field : object) {
            const od::raw_json_string key = Key(field);
            if (key == "token") {
                token = Str(field.value());
                seen.Set(0);
            } else if (key == "translation") {
                translation = ReadVector3(field.value(), "translation");
                seen.Set(1);
            } else if (key == "rotation") {
                rotation = ReadDoubles<4>(field.value(), "rotation");
                seen.Set(2);
            }
        }
        seen.Require(kRequired);
        const Eigen::Quaterniond unit = UnitQuaternion(rotation, "rotation", token);
        const uint32_t slot = ego_pose_slots.Find(token);
        if (slot == kNone) return;  // a pose no kept record references
        if (found[slot]) throw RecordError("duplicate token " + Quoted(token));
        found[slot] = true;
        t->ego_poses[slot] = MakeTransform(translation, unit);
    });
    for (size_t slot = 0; slot < found.size(); ++slot) {
        if (!found[slot]) {
            const uint32_t requester = ego_pose_requester[slot];
            const std::string data_token = requester & kSweepBit
                                               ? t->sweep_tokens.Get(requester & ~kSweepBit)
                                               : t->keyframe_tokens.Get(requester);
            throw DatasetError((fs::path(t->version_dir) / "sample_data.json").string(),
                               "sample_data " + Quoted(data_token) + ": ego_pose_token " +
                                   Quoted(ego_pose_slots.Get(uint32_t(slot))) +
                                   " is not in ego_pose.json");
        }
    }
}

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

/// Groups annotations by sample (stable counting sort) and samples by scene and timestamp.
void BuildIndices(Tables* t) {
    const size_t num_samples = t->samples.size();
    t->annotation_offsets.assign(num_samples + 1, 0);
    for (const auto& a : t->annotations) ++t->annotation_offsets[a.sample + 1];
    std::partial_sum(t->annotation_offsets.begin(), t->annotation_offsets.end(),
                     t->annotation_offsets.begin());
    t->annotation_order.resize(t->annotations.size());
    std::vector<uint32_t> next(t->annotation_offsets.begin(), t->annotation_offsets.end() - 1);
    for (uint32_t i = 0; i < t->annotations.size(); ++i) {
        t->annotation_order[next[t->annotations[i].sample]++] = i;
    }

    t->scene_samples.assign(t->scenes.size(), {});
    for (uint32_t s = 0; s < num_samples; ++s) t->scene_samples[t->samples[s].scene].push_back(s);
    for (auto& samples : t->scene_samples) {
        std::stable_sort(samples.begin(), samples.end(), [&](uint32_t a, uint32_t b) {
            return t->samples[a].timestamp < t->samples[b].timestamp;
        });
    }

    for (uint32_t s = 0; s < num_samples; ++s) {
        if (t->samples[s].keyframes[0] == kNone) {
            throw DatasetError((fs::path(t->version_dir) / "sample_data.json").string(),
                               "sample " + Quoted(t->sample_tokens.Get(s)) +
                                   " has no LIDAR_TOP keyframe sample_data");
        }
    }
}

}  // namespace

std::unique_ptr<NuScenesDataset::Tables> ReadTables(const std::string& version_dir,
                                                    bool keep_sweeps) {
    auto tables = std::make_unique<NuScenesDataset::Tables>();
    tables->version_dir = version_dir;
    od::parser parser;
    ReadSensors(parser, tables.get());
    ReadCalibratedSensors(parser, tables.get());
    ReadLogs(parser, tables.get());
    ReadScenes(parser, tables.get());
    ReadSamples(parser, tables.get());
    ReadCategories(parser, tables.get());
    ReadAttributes(parser, tables.get());
    ReadVisibilities(parser, tables.get());
    ReadInstances(parser, tables.get());
    {
        TokenTable ego_pose_slots;
        std::vector<uint32_t> ego_pose_requester;
        ReadSampleData(parser, keep_sweeps, tables.get(), &ego_pose_slots, &ego_pose_requester);
        ReadEgoPoses(parser, tables.get(), ego_pose_slots, ego_pose_requester);
    }
    ReadAnnotations(parser, tables.get());
    BuildIndices(tables.get());
    return tables;
}

}  // namespace frustum3d::nuscenes_internal
