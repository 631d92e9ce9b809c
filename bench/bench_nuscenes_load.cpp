// Load time and peak memory of the nuScenes loader on synthetic tables the size of v1.0-trainval
// (850 scenes, 34 149 samples, ~1.2 M sample_annotation, ~64 k instances; 7 keyframe sample_data
// and ego poses per sample, plus optional sweeps). The tables are written to a temporary folder in
// the devkit's layout (one field per line), loaded once, and removed.
//
//   bench_nuscenes_load [--sweeps-per-sample N] [--annotations N] [--dir PATH] [--keep]
//                       [--reuse]   (load the tables a previous --keep run left in --dir)
//
// N = 70 sweeps per sample gives the real v1.0-trainval sample_data/ego_pose size (~2.6 M each).

#include <sys/resource.h>
#include <unistd.h>

#include <charconv>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "frustum3d/datasets/nuscenes.hpp"

namespace fs = std::filesystem;

namespace {

struct Config {
    int scenes = 850;
    int samples = 34149;
    long annotations = 1200000;
    int instances = 64000;
    int logs = 68;
    int sweeps_per_sample = 0;
    fs::path dir;
    bool keep = false;
    bool reuse = false;  ///< load an existing --dir instead of generating
};

uint64_t SplitMix(uint64_t x) {
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

/// A deterministic 32-hex token for record `index` of table `table`.
std::string Token(uint64_t table, uint64_t index) {
    static constexpr char kDigits[] = "0123456789abcdef";
    const uint64_t key = (table << 40) ^ index;
    const uint64_t halves[2] = {SplitMix(key), SplitMix(key ^ 0xA5A5A5A5A5A5A5A5ull)};
    std::string token(32, '0');
    for (int h = 0; h < 2; ++h) {
        for (int i = 0; i < 16; ++i)
            token[size_t(h * 16 + i)] = kDigits[(halves[h] >> (60 - 4 * i)) & 0xF];
    }
    return token;
}

enum TableId : uint64_t {
    kScene = 1,
    kSample,
    kSampleData,
    kCalibrated,
    kSensor,
    kAnnotation,
    kInstance,
    kCategory,
    kAttribute,
    kLog,
    kMap
};

double Unit(uint64_t* state) {
    *state = SplitMix(*state);
    return double(*state >> 11) * 0x1.0p-53;
}

/// Streams one table in the devkit's formatting: "[", then "{", one "key": value per line, "}".
class TableWriter {
  public:
    explicit TableWriter(const fs::path& path)
        : file_(std::fopen(path.c_str(), "wb")), path_(path) {
        if (file_ == nullptr) {
            std::fprintf(stderr, "cannot write %s\n", path.c_str());
            std::exit(1);
        }
        buffer_ = "[\n";
    }
    ~TableWriter() {
        buffer_ += "\n]";
        Flush(true);
        std::fclose(file_);
    }
    void Begin() {
        buffer_ += first_ ? "{\n" : ",\n{\n";
        first_ = false;
        first_field_ = true;
    }
    void End() {
        buffer_ += "\n}";
        Flush(false);
    }
    void String(const char* key, std::string_view value) {
        Key(key);
        buffer_ += '"';
        buffer_ += value;
        buffer_ += '"';
    }
    void Int(const char* key, int64_t value) {
        Key(key);
        buffer_ += std::to_string(value);
    }
    void Bool(const char* key, bool value) {
        Key(key);
        buffer_ += value ? "true" : "false";
    }
    void Raw(const char* key, std::string_view json) {
        Key(key);
        buffer_ += json;
    }
    void Doubles(const char* key, std::initializer_list<double> values) {
        Key(key);
        buffer_ += '[';
        bool first = true;
        for (const double v : values) {
            if (!first) buffer_ += ", ";
            first = false;
            char text[32];
            const auto result = std::to_chars(text, text + sizeof(text), v);
            buffer_.append(text, result.ptr);
        }
        buffer_ += ']';
    }

  private:
    void Key(const char* key) {
        if (!first_field_) buffer_ += ",\n";
        first_field_ = false;
        buffer_ += '"';
        buffer_ += key;
        buffer_ += "\": ";
    }
    void Flush(bool force) {
        if (!force && buffer_.size() < (1u << 20)) return;
        if (std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size()) {
            std::fprintf(stderr, "write failed: %s\n", path_.c_str());
            std::exit(1);
        }
        buffer_.clear();
    }

    std::FILE* file_;
    fs::path path_;
    std::string buffer_;
    bool first_ = true;
    bool first_field_ = true;
};

double Round3(double v) { return double(int64_t(v * 1000.0 + (v >= 0 ? 0.5 : -0.5))) / 1000.0; }

const char* const kChannels[] = {"LIDAR_TOP", "CAM_FRONT",     "CAM_FRONT_RIGHT", "CAM_BACK_RIGHT",
                                 "CAM_BACK",  "CAM_BACK_LEFT", "CAM_FRONT_LEFT"};

const char* const kCategories[] = {"human.pedestrian.adult",
                                   "human.pedestrian.child",
                                   "human.pedestrian.wheelchair",
                                   "human.pedestrian.stroller",
                                   "human.pedestrian.personal_mobility",
                                   "human.pedestrian.police_officer",
                                   "human.pedestrian.construction_worker",
                                   "animal",
                                   "vehicle.car",
                                   "vehicle.motorcycle",
                                   "vehicle.bicycle",
                                   "vehicle.bus.bendy",
                                   "vehicle.bus.rigid",
                                   "vehicle.truck",
                                   "vehicle.construction",
                                   "vehicle.emergency.ambulance",
                                   "vehicle.emergency.police",
                                   "vehicle.trailer",
                                   "movable_object.barrier",
                                   "movable_object.trafficcone",
                                   "movable_object.pushable_pullable",
                                   "movable_object.debris",
                                   "static_object.bicycle_rack"};

void Generate(const Config& config, const fs::path& version_dir) {
    fs::create_directories(version_dir);
    uint64_t rng = 12345;
    const int num_categories = int(std::size(kCategories));

    {
        TableWriter w(version_dir / "sensor.json");
        for (int c = 0; c < 7; ++c) {
            w.Begin();
            w.String("token", Token(kSensor, uint64_t(c)));
            w.String("channel", kChannels[c]);
            w.String("modality", c == 0 ? "lidar" : "camera");
            w.End();
        }
    }
    {
        TableWriter w(version_dir / "calibrated_sensor.json");
        for (int l = 0; l < config.logs; ++l) {
            for (int c = 0; c < 7; ++c) {
                w.Begin();
                w.String("token", Token(kCalibrated, uint64_t(l * 7 + c)));
                w.String("sensor_token", Token(kSensor, uint64_t(c)));
                w.Doubles("translation", {0.943713, 0.0, 1.84023});
                w.Doubles("rotation", {0.7077955, -0.0064922, 0.0106462, -0.7063073});
                w.Raw("camera_intrinsic",
                      c == 0 ? "[]"
                             : "[[1266.417203046554, 0.0, 816.2670197447984], [0.0, "
                               "1266.417203046554, 491.50706579294757], [0.0, 0.0, 1.0]]");
                w.End();
            }
        }
    }
    {
        TableWriter w(version_dir / "log.json");
        for (int l = 0; l < config.logs; ++l) {
            w.Begin();
            w.String("token", Token(kLog, uint64_t(l)));
            w.String("logfile", "n015-2018-07-24-11-22-45+0800");
            w.String("vehicle", "n015");
            w.String("date_captured", "2018-07-24");
            w.String("location", "singapore-onenorth");
            w.End();
        }
    }
    {
        TableWriter w(version_dir / "map.json");
        w.Begin();
        w.String("token", Token(kMap, 0));
        w.Raw("log_tokens", "[]");
        w.String("category", "semantic_prior");
        w.String("filename", "maps/x.png");
        w.End();
    }
    {
        TableWriter w(version_dir / "category.json");
        for (int c = 0; c < num_categories; ++c) {
            w.Begin();
            w.String("token", Token(kCategory, uint64_t(c)));
            w.String("name", kCategories[c]);
            w.String("description", "A category.");
            w.End();
        }
    }
    {
        TableWriter w(version_dir / "attribute.json");
        for (int a = 0; a < 8; ++a) {
            w.Begin();
            w.String("token", Token(kAttribute, uint64_t(a)));
            w.String("name", "attribute." + std::to_string(a));
            w.String("description", "An attribute.");
            w.End();
        }
    }
    {
        TableWriter w(version_dir / "visibility.json");
        const char* levels[] = {"v0-40", "v40-60", "v60-80", "v80-100"};
        for (int v = 0; v < 4; ++v) {
            w.Begin();
            w.String("description", "visibility");
            w.String("token", std::to_string(v + 1));
            w.String("level", levels[v]);
            w.End();
        }
    }

    // Scenes and samples; sample s belongs to scene s * scenes / samples.
    std::vector<int> scene_of_sample(size_t(config.samples));
    std::vector<int> first_sample(size_t(config.scenes) + 1, 0);
    for (int s = 0; s < config.samples; ++s) {
        scene_of_sample[size_t(s)] = int(int64_t(s) * config.scenes / config.samples);
    }
    for (int s = config.samples - 1; s >= 0; --s)
        first_sample[size_t(scene_of_sample[size_t(s)])] = s;
    first_sample[size_t(config.scenes)] = config.samples;
    auto timestamp = [](int sample) {
        return int64_t(1532402927647951) + int64_t(sample) * 500000;
    };
    {
        TableWriter w(version_dir / "scene.json");
        for (int c = 0; c < config.scenes; ++c) {
            w.Begin();
            w.String("token", Token(kScene, uint64_t(c)));
            w.String("log_token", Token(kLog, uint64_t(c % config.logs)));
            w.Int("nbr_samples", first_sample[size_t(c + 1)] - first_sample[size_t(c)]);
            w.String("first_sample_token", Token(kSample, uint64_t(first_sample[size_t(c)])));
            w.String("last_sample_token",
                     Token(kSample, uint64_t(first_sample[size_t(c + 1)] - 1)));
            char name[32];
            std::snprintf(name, sizeof(name), "scene-%04d", c + 1);
            w.String("name", name);
            w.String("description", "Synthetic scene, parked cars, intersection.");
            w.End();
        }
    }
    {
        TableWriter w(version_dir / "sample.json");
        for (int s = 0; s < config.samples; ++s) {
            const int scene = scene_of_sample[size_t(s)];
            w.Begin();
            w.String("token", Token(kSample, uint64_t(s)));
            w.Int("timestamp", timestamp(s));
            w.String("prev",
                     s == first_sample[size_t(scene)] ? "" : Token(kSample, uint64_t(s - 1)));
            w.String("next", s + 1 == first_sample[size_t(scene + 1)]
                                 ? ""
                                 : Token(kSample, uint64_t(s + 1)));
            w.String("scene_token", Token(kScene, uint64_t(scene)));
            w.End();
        }
    }
    {
        // Keyframes first for each sample, then its sweeps; ego_pose tokens equal sd tokens.
        TableWriter sd(version_dir / "sample_data.json");
        TableWriter ego(version_dir / "ego_pose.json");
        uint64_t index = 0;
        for (int s = 0; s < config.samples; ++s) {
            const int log = scene_of_sample[size_t(s)] % config.logs;
            for (int k = 0; k < 7 + config.sweeps_per_sample; ++k, ++index) {
                const bool key_frame = k < 7;
                const int c = key_frame ? k : k % 7;
                const int64_t t = timestamp(s) - (key_frame ? 0 : 50000 * (k / 7)) - c * 5000;
                const std::string token = Token(kSampleData, index);
                const std::string filename = std::string(key_frame ? "samples/" : "sweeps/") +
                                             kChannels[c] + "/n015-2018-07-24-11-22-45+0800__" +
                                             kChannels[c] + "__" + std::to_string(t) +
                                             (c == 0 ? ".pcd.bin" : ".jpg");
                sd.Begin();
                sd.String("token", token);
                sd.String("sample_token", Token(kSample, uint64_t(s)));
                sd.String("ego_pose_token", token);
                sd.String("calibrated_sensor_token", Token(kCalibrated, uint64_t(log * 7 + c)));
                sd.Int("timestamp", t);
                sd.String("fileformat", c == 0 ? "pcd" : "jpg");
                sd.Bool("is_key_frame", key_frame);
                sd.Int("height", c == 0 ? 0 : 900);
                sd.Int("width", c == 0 ? 0 : 1600);
                sd.String("filename", filename);
                sd.String("prev", "");
                sd.String("next", "");
                sd.End();
                ego.Begin();
                ego.String("token", token);
                ego.Int("timestamp", t);
                ego.Doubles("rotation", {0.5720320374256815, -0.0016977768560200173,
                                         0.01179800196323081, -0.8201446658133226 + 1e-9 * k});
                ego.Doubles("translation", {411.3039245605469 + 0.1 * s, 1180.890380859375, 0.0});
                ego.End();
            }
        }
    }

    // Instances: each scene owns a block of instances; annotation j of sample s uses instance
    // (s * 7 + j) mod block, so that a sample never repeats an instance.
    const int per_scene = config.instances / config.scenes;
    const long per_sample = config.annotations / config.samples;
    const long extra = config.annotations % config.samples;
    {
        TableWriter w(version_dir / "instance.json");
        for (int i = 0; i < per_scene * config.scenes; ++i) {
            w.Begin();
            w.String("token", Token(kInstance, uint64_t(i)));
            w.String("category_token", Token(kCategory, uint64_t(i % num_categories)));
            w.Int("nbr_annotations", 40);
            w.String("first_annotation_token", Token(kAnnotation, uint64_t(i)));
            w.String("last_annotation_token", Token(kAnnotation, uint64_t(i)));
            w.End();
        }
    }
    {
        TableWriter w(version_dir / "sample_annotation.json");
        uint64_t index = 0;
        for (int s = 0; s < config.samples; ++s) {
            const int scene = scene_of_sample[size_t(s)];
            const long count = per_sample + (s < extra ? 1 : 0);
            for (long j = 0; j < count; ++j, ++index) {
                const int instance = scene * per_scene + int((s * 7 + j) % per_scene);
                const double yaw = 6.283185307179586 * Unit(&rng);
                w.Begin();
                w.String("token", Token(kAnnotation, index));
                w.String("sample_token", Token(kSample, uint64_t(s)));
                w.String("instance_token", Token(kInstance, uint64_t(instance)));
                w.String("visibility_token", std::to_string(1 + index % 4));
                w.Raw("attribute_tokens", "[\"" + Token(kAttribute, index % 8) + "\"]");
                w.Doubles("translation", {Round3(300 + 200 * Unit(&rng)),
                                          Round3(1000 + 200 * Unit(&rng)), Round3(Unit(&rng))});
                w.Doubles("size", {Round3(0.5 + 2 * Unit(&rng)), Round3(0.5 + 5 * Unit(&rng)),
                                   Round3(1 + Unit(&rng))});
                w.Doubles("rotation", {std::cos(0.5 * yaw), 0.0, 0.0, std::sin(0.5 * yaw)});
                w.String("prev", "");
                w.String("next", "");
                w.Int("num_lidar_pts", int64_t(index % 300));
                w.Int("num_radar_pts", int64_t(index % 7));
                w.End();
            }
        }
    }
}

/// A field of /proc/self/status in kB ("VmHWM", "VmRSS").
long StatusKb(const char* field) {
    std::ifstream in("/proc/self/status");
    std::string line;
    const size_t n = std::strlen(field);
    while (std::getline(in, line)) {
        if (line.compare(0, n, field) == 0 && line.size() > n && line[n] == ':') {
            return std::atol(line.c_str() + n + 1);
        }
    }
    return -1;
}

/// User + system CPU time of the process so far [s]; wall time suffers on a shared machine.
double CpuSeconds() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return double(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
           1e-6 * double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

double Seconds(std::chrono::steady_clock::time_point since) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

}  // namespace

int main(int argc, char** argv) {
    Config config;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "%s needs a value\n", arg.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        if (arg == "--sweeps-per-sample") {
            config.sweeps_per_sample = std::stoi(next());
        } else if (arg == "--annotations") {
            config.annotations = std::stol(next());
        } else if (arg == "--dir") {
            config.dir = next();
        } else if (arg == "--keep") {
            config.keep = true;
        } else if (arg == "--reuse") {
            config.reuse = config.keep = true;
        } else if (arg.rfind("--benchmark", 0) == 0) {
            // Google Benchmark flags from a runner that starts every bench_* program: ignored.
        } else {
            std::fprintf(stderr,
                         "usage: %s [--sweeps-per-sample N] [--annotations N] [--dir PATH] "
                         "[--keep] [--reuse]\n",
                         argv[0]);
            return arg == "--help" ? 0 : 2;
        }
    }
    if (config.dir.empty()) {
        config.dir =
            fs::temp_directory_path() / ("frustum3d_bench_nuscenes_" + std::to_string(::getpid()));
    }
    const fs::path version_dir = config.dir / "v1.0-bench";

    auto start = std::chrono::steady_clock::now();
    if (!config.reuse || !fs::exists(version_dir / "sample_annotation.json")) {
        Generate(config, version_dir);
        std::printf("generated %s in %.1f s\n", version_dir.c_str(), Seconds(start));
    }
    uintmax_t total = 0;
    for (const auto& entry : fs::directory_iterator(version_dir)) {
        total += entry.file_size();
        std::printf("  %-24s %9.1f MiB\n", entry.path().filename().c_str(),
                    double(entry.file_size()) / (1 << 20));
    }
    std::printf("  %-24s %9.1f MiB\n", "total", double(total) / (1 << 20));

    // Reset the peak so that it measures the load only (Linux >= 4.0).
    std::ofstream("/proc/self/clear_refs") << "5";
    const long rss_before = StatusKb("VmRSS");
    frustum3d::DatasetOptions options;
    options.version = "v1.0-bench";
    start = std::chrono::steady_clock::now();
    const double cpu_start = CpuSeconds();
    int rc = 0;
    try {
        const frustum3d::NuScenesDataset dataset(config.dir.string(), options);
        const double load_s = Seconds(start);
        const double load_cpu = CpuSeconds() - cpu_start;
        const long hwm = StatusKb("VmHWM");
        const long rss = StatusKb("VmRSS");
        const auto& counts = dataset.Counts();
        std::printf(
            "loaded: %zu scenes, %zu samples, %zu sample_data (%zu keyframes kept), %zu ego_pose, "
            "%zu sample_annotation, %zu instances\n",
            counts.scene, counts.sample, counts.sample_data, counts.keyframe_sample_data,
            counts.ego_pose, counts.sample_annotation, counts.instance);
        std::printf("load time          %.2f s wall, %.2f s CPU (user + sys)\n", load_s, load_cpu);
        std::printf("peak RSS (VmHWM)   %.0f MiB (RSS before load %.0f MiB)\n", hwm / 1024.0,
                    rss_before / 1024.0);
        std::printf("RSS after load     %.0f MiB\n", rss / 1024.0);

        start = std::chrono::steady_clock::now();
        size_t annotations = 0;
        for (size_t i = 0; i < dataset.NumFrames(); ++i) {
            annotations += dataset.LoadFrame(i, false).annotations.size();
        }
        std::printf("LoadFrame(no points) x %zu: %.2f s (%zu annotations)\n", dataset.NumFrames(),
                    Seconds(start), annotations);
        if (load_s > 20.0 || hwm > 4L * 1024 * 1024) {
            std::printf("OVER TARGET (20 s, 4 GiB)\n");
            rc = 1;
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "load failed: %s\n", e.what());
        rc = 1;
    }
    if (!config.keep) fs::remove_all(config.dir);
    return rc;
}
