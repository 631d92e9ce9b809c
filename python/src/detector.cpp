// Detector: load, train, save, detect, evaluate. detect converts numpy inputs into the library's
// proposals and runs Detector::Observe + Regress (what Detector::Detect does) with the GIL
// released.

#include <pybind11/stl.h>

#include <limits>
#include <utility>

#include "binding.hpp"
#include "frustum3d/core/base/text.hpp"
#include "frustum3d/io/config_json.hpp"
#include "frustum3d/io/detector_options.hpp"

namespace frustum3d::python {

namespace {

// Overlays `from` on `into` field by field; a field the schema does not have is an error.
void Merge(py::dict into, py::dict from, const std::string& path) {
    for (const auto& [key, value] : from) {
        const std::string name = path + py::str(key).cast<std::string>();
        if (!into.contains(key)) {
            throw py::value_error("config: no field '" + name +
                                  "' (frustum3d.default_config() lists them)");
        }
        py::object current = into[key];
        if (py::isinstance<py::dict>(current) && py::isinstance<py::dict>(value)) {
            Merge(current, py::reinterpret_borrow<py::dict>(value), name + ".");
        } else {
            into[key] = value;
        }
    }
}

}  // namespace

DetectorConfig ConfigOf(py::handle config, bool paper) {
    const DetectorConfig base = paper ? DetectorConfig::Paper() : DetectorConfig{};
    if (config.is_none()) return base;
    if (!py::isinstance<py::dict>(config)) throw py::type_error("config: expected a dict");
    if (config.cast<py::dict>().contains("classes")) {
        throw py::value_error("config: give the classes as train(..., classes=...)");
    }
    py::dict merged = FromJson(DetectorConfigJson(base));
    Merge(merged, py::reinterpret_borrow<py::dict>(config), "");
    return DetectorConfigFromJson(ToJson(merged));
}

namespace {

std::vector<Proposal2D> ProposalsOf(py::handle boxes2d, py::handle camera_ids, py::handle scores,
                                    py::handle classes, size_t cameras) {
    const Eigen::MatrixXd boxes = MatrixOf(boxes2d, -1, 4, "boxes2d");
    const py::ssize_t n = boxes.rows();
    // No image is this large; the library's frustum index (CropFrustum's float -> int column)
    // overflows, and crashes, from about 1.7e10 px.
    constexpr double kMaxPixel = 1e9;
    for (py::ssize_t i = 0; i < n; ++i) {
        if (boxes.row(i).cwiseAbs().maxCoeff() > kMaxPixel) {
            throw py::value_error("boxes2d: box " + std::to_string(i) +
                                  " has a coordinate beyond 1e9 px, which no image has");
        }
    }
    std::vector<int> ids(size_t(n), 0);
    if (!camera_ids.is_none()) {
        ids = IndicesOf(camera_ids, n, "camera_ids");
    } else if (cameras != 1 && n > 0) {
        throw py::value_error("camera_ids: needed with " + std::to_string(cameras) +
                              " cameras (the camera index of each box)");
    }
    const Eigen::VectorXd s =
        scores.is_none() ? Eigen::VectorXd::Ones(n) : VectorOf(scores, n, "scores");
    const std::vector<std::string> names = ClassesOf(classes, size_t(n));
    std::vector<Proposal2D> proposals;
    for (py::ssize_t i = 0; i < n; ++i) {
        if (size_t(ids[size_t(i)]) >= cameras) {
            throw py::value_error("camera_ids: box " + std::to_string(i) + " has camera " +
                                  std::to_string(ids[size_t(i)]) + " of " +
                                  std::to_string(cameras) + " cameras");
        }
        const Box2D box{boxes(i, 0), boxes(i, 1), boxes(i, 2), boxes(i, 3)};
        proposals.emplace_back(ids[size_t(i)], box, s[i], names[size_t(i)]);
    }
    return proposals;
}

// A proposal of a class that training skipped (too few objects) gets no box; an unknown class is
// the caller's mistake, and Observe's error names the model's classes.
bool Skipped(const Detector& d, const std::string& detection_class) {
    if (!d.per_class()) return false;
    const std::vector<std::string>& classes = d.config().classes;
    for (size_t k = 0; k < classes.size(); ++k) {
        if (classes[k] == detection_class || (detection_class.empty() && classes.size() == 1)) {
            return !d.models()[k].fitted();
        }
    }
    return false;
}

// One row per proposal; those of a skipped class keep NaN boxes, score 0 and served False.
py::dict DetectOutputs(size_t n, const std::vector<size_t>& at,
                       const std::vector<ObjectObservation>& observations,
                       const std::vector<Detection>& detections, std::vector<ObjectTrace>* traces) {
    constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
    std::vector<Box3D> boxes(n, Box3D{Eigen::Vector3d::Constant(kNaN), kNaN, kNaN, kNaN, kNaN});
    std::vector<double> scores(n, 0.0), front_margins(n, 0.0);
    std::vector<int> frustum_points(n, 0), cluster_points(n, 0);
    py::list heading_sources;
    for (size_t i = 0; i < n; ++i) heading_sources.append(py::none());
    py::array_t<bool> fallback{py::ssize_t(n)}, empty{py::ssize_t(n)}, served{py::ssize_t(n)};
    for (auto* flags : {&fallback, &empty, &served}) {
        std::fill(flags->mutable_data(), flags->mutable_data() + n, false);
    }
    for (size_t j = 0; j < at.size(); ++j) {
        const size_t i = at[j];
        boxes[i] = detections[j].box;
        scores[i] = detections[j].score;
        front_margins[i] = detections[j].front_margin;
        heading_sources[i] = HeadingSourceName(detections[j].heading_source);
        fallback.mutable_at(i) = detections[j].fallback;
        empty.mutable_at(i) = detections[j].empty;
        served.mutable_at(i) = true;
        frustum_points[i] = observations[j].frustum_points;
        cluster_points[i] = observations[j].cluster_points;
    }
    py::dict out;
    out["boxes_3d"] = BoxesToNumpy(boxes);
    out["scores"] = ToNumpy(scores);
    out["front_margins"] = ToNumpy(front_margins);
    out["heading_sources"] = heading_sources;
    out["fallback"] = fallback;
    out["empty"] = empty;
    out["served"] = served;
    out["frustum_points"] = ToNumpy(std::move(frustum_points));
    out["cluster_points"] = ToNumpy(std::move(cluster_points));
    if (traces != nullptr) {
        py::list clusters, frustums;
        std::vector<std::vector<int>> chosen(n), frustum(n);
        for (size_t j = 0; j < at.size(); ++j) {
            chosen[at[j]] = std::move((*traces)[j].chosen);
            frustum[at[j]] = std::move((*traces)[j].frustum);
        }
        for (size_t i = 0; i < n; ++i) {
            clusters.append(ToNumpy(std::move(chosen[i])));
            frustums.append(ToNumpy(std::move(frustum[i])));
        }
        out["clusters"] = clusters;
        out["frustums"] = frustums;
    }
    return out;
}

py::dict Detect(const PyDetector& self, py::handle points, py::handle cameras, py::handle boxes2d,
                py::handle camera_ids, py::handle scores, py::handle classes,
                py::handle T_ego_lidar, bool return_clusters) {
    Points storage;
    const PointsView cloud = PointsOf(points, &storage);
    const std::vector<PinholeCamera> views = CamerasOf(cameras);
    const std::vector<Proposal2D> proposals =
        ProposalsOf(boxes2d, camera_ids, scores, classes, views.size());
    FrameContext context;
    if (!T_ego_lidar.is_none()) context.T_ego_lidar = TransformOf(T_ego_lidar, "T_ego_lidar");
    std::vector<Proposal2D> served;
    std::vector<size_t> at;
    for (size_t i = 0; i < proposals.size(); ++i) {
        if (Skipped(self.detector, proposals[i].detection_class)) continue;
        served.push_back(proposals[i]);
        at.push_back(i);
    }
    std::vector<ObjectObservation> observations;
    std::vector<Detection> detections;
    std::vector<ObjectTrace> traces;
    {
        py::gil_scoped_release release;
        observations = self.detector.Observe(cloud, views, served, nullptr,
                                             return_clusters ? &traces : nullptr, context);
        for (size_t j = 0; j < served.size(); ++j) {
            detections.push_back(self.detector.Regress(observations[j], served[j].score));
        }
    }
    return DetectOutputs(proposals.size(), at, observations, detections,
                         return_clusters ? &traces : nullptr);
}

}  // namespace

Run RunOf(const PyDataset& data, const std::vector<std::string>& classes, bool paper_filters,
          bool all_cameras, py::handle min_depth, py::handle near_plane, int threads) {
    Run r;
    r.run.name = data.name;
    r.run.root = data.root;
    r.run.options = data.options;
    r.run.options.filter.classes = classes;
    r.run.filter.paper = paper_filters;
    r.run.proposals.all_cameras = all_cameras;
    if (!min_depth.is_none()) {
        r.run.proposals.frustum.min_depth = CastOf<double>(min_depth, "min_depth", "a number");
    }
    if (!near_plane.is_none()) {
        r.run.proposals.frustum.near_plane = CastOf<double>(near_plane, "near_plane", "a number");
    }
    r.run.threads = threads;
    if (classes == data.options.filter.classes) {
        r.owner = data.dataset;
    } else {
        py::gil_scoped_release release;
        r.owner = OpenDataset(r.run.name, r.run.root, r.run.options);
    }
    return r;
}

std::vector<std::string> RunClasses(const PyDataset& data, py::handle classes,
                                    std::vector<std::string> fallback) {
    if (py::isinstance<py::str>(classes)) return {classes.cast<std::string>()};
    if (!classes.is_none()) {
        return CastOf<std::vector<std::string>>(classes, "classes", "a name or a list of names");
    }
    if (!data.options.filter.classes.empty()) return data.options.filter.classes;
    return fallback;
}

namespace {

// The text the CLI's --name takes for a Python value: True for a flag, a number, a word, or a
// list of words (joined by commas).
std::string OptionText(const DetectorOption& option, py::handle value) {
    if (option.IsFlag()) {
        if (!py::isinstance<py::bool_>(value) || !value.cast<bool>()) {
            throw py::value_error("options: " + option.name + " is a flag: give it as True");
        }
        return "";
    }
    if (py::isinstance<py::str>(value)) return value.cast<std::string>();
    if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
        return Join(CastOf<std::vector<std::string>>(value, "options: " + option.name, "words"),
                    ",");
    }
    return ToJson(value);
}

// The named options of `options` (a dict: CLI name without "--" -> value) over `config`.
DetectorConfig WithPythonOptions(DetectorConfig config, py::handle options) {
    if (options.is_none()) return config;
    if (!py::isinstance<py::dict>(options)) throw py::type_error("options: expected a dict");
    std::vector<std::pair<std::string, std::string>> named;
    for (const auto& [key, value] : options.cast<py::dict>()) {
        const std::string name = py::str(key);
        named.emplace_back(name, OptionText(DetectorOptionNamed(name), value));
    }
    return WithOptions(std::move(config), named);
}

py::list OptionsTable() {
    py::list table;
    for (const DetectorOption& option : DetectorOptions()) {
        py::dict row;
        row["name"] = option.name;
        row["path"] = option.path;
        row["help"] = option.help;
        row["kind"] = option.IsFlag() ? std::string("flag") : ValueKind(option);
        row["default"] = DefaultText(option);
        row["choices"] = option.choices;
        table.append(row);
    }
    return table;
}

std::shared_ptr<PyDetector> Train(const PyDataset& data, py::handle classes, py::handle config,
                                  py::handle options, bool paper, bool shared_model,
                                  bool paper_filters, bool all_cameras, py::handle min_depth,
                                  py::handle near_plane, int threads) {
    const std::vector<std::string> names = RunClasses(data, classes, {"car"});
    DetectorConfig c = WithPythonOptions(ConfigOf(config, paper), options);
    if (!shared_model) c.classes = names;
    c.regression.threads = threads;
    const Run r = RunOf(data, names, paper_filters, all_cameras, min_depth, near_plane, threads);
    py::gil_scoped_release release;
    DatasetTraining trained = TrainOnDataset(r.run, *r.owner, c);
    return std::make_shared<PyDetector>(
        PyDetector{std::move(trained.detector), std::move(trained.record), ""});
}

py::object Evaluate(const PyDetector& self, const PyDataset& data, py::handle classes,
                    bool paper_filters, bool all_cameras, py::handle min_depth,
                    py::handle near_plane, int threads, bool return_objects) {
    const std::vector<std::string> names =
        RunClasses(data, classes,
                   self.detector.per_class() ? self.detector.config().classes
                                             : std::vector<std::string>{"car"});
    const Run r = RunOf(data, names, paper_filters, all_cameras, min_depth, near_plane, threads);
    std::string metrics_json, objects_json;
    {
        py::gil_scoped_release release;
        const Evaluation evaluation = EvaluateOnDataset(r.run, *r.owner, self.detector);
        RunInfo info = InfoOf(r.run, "eval");
        info.model = self.path;
        metrics_json = MetricsJson(info, evaluation.eval, self.detector);
        if (return_objects) objects_json = ObjectsJson(evaluation.objects, evaluation.eval);
    }
    py::object metrics = FromJson(metrics_json);
    if (!return_objects) return metrics;
    return py::make_tuple(metrics, FromJson(objects_json)["objects"]);
}

py::dict RecordOf(const TrainingRecord& r) {
    py::dict out;
    out["dataset"] = r.dataset;
    out["dataroot"] = r.dataroot;
    out["version"] = r.version;
    out["split"] = r.split;
    out["classes"] = r.classes;
    out["filters"] = r.filters;
    out["instances"] = r.instances;
    out["seconds"] = r.seconds;
    return out;
}

std::string Describe(const PyDetector& self) {
    const Detector& d = self.detector;
    if (!d.per_class()) return "<frustum3d.Detector: one model for every class>";
    std::string out = "<frustum3d.Detector per class: " + Join(d.config().classes, ", ");
    std::vector<std::string> skipped;
    for (const SkippedClass& c : d.skipped()) skipped.push_back(c.detection_class);
    if (!skipped.empty()) out += " (skipped: " + Join(skipped, ", ") + ")";
    return out + ">";
}

const char* kDetectDoc = R"(Detects one 3D box per 2D box (the four steps of the method).

points: (N, >=3) float32 in the LiDAR frame (x, y, z first; further columns such as intensity are
  ignored). Read in place when a point's x, y, z are adjacent floats (C-contiguous (N, 3) or
  (N, 4) arrays, row slices, Frame.points); other layouts are copied once.
cameras: a Camera, a dict {K (3x3), T_cam_lidar (4x4), width, height (or image_size)}, or a list.
boxes2d: (M, 4) [x1, y1, x2, y2] pixels of the full image (finite, within +-1e9); camera_ids:
  (M,) camera indices (optional with one camera); scores: (M,) 2D confidences (default 1);
  classes: None, one class name for every box, or M names (a per-class detector sends each box to its class's model; a
  one-class model accepts empty names).
T_ego_lidar: 4x4 LiDAR -> ego (x forward), Frame.T_ego_lidar; identity by default.
return_clusters: also return the point indices of each box's chosen cluster and frustum.

Returns a dict of numpy arrays, one row per box: boxes_3d (M, 7) [x, y, z, dx, dy, dz, yaw] in the
LiDAR frame (dx along the heading, OpenPCDet's layout), scores, fallback (no cluster found),
empty (no points: the prior box), served (False for a class training skipped: NaN box, score 0),
frustum_points, cluster_points, and with return_clusters lists `clusters` and `frustums` of int32
index arrays into points.)";

}  // namespace

void BindDetector(py::module_& m) {
    m.def(
        "_points_in_place",
        [](py::handle points) {
            Points storage;
            return PointsOf(points, &storage).data() != storage.data();
        },
        py::arg("points"),
        "Testing aid: whether detect() reads these points in place (True) or copies them once");
    m.def("detector_options", &OptionsTable,
          "The detector's named options, as the CLI's --name flags: a list of {name, path (the "
          "setting in default_config()'s schema), help, kind, default, choices}");
    m.def(
        "default_config",
        [](bool paper) {
            return FromJson(DetectorConfigJson(paper ? DetectorConfig::Paper() : DetectorConfig{}));
        },
        py::arg("paper") = false,
        "The detector configuration (the model file's \"config\" schema) of DetectorConfig{} or, "
        "with paper=True, of the paper's method; Detector.train(config=...) takes any part of it");
    py::class_<PyDetector, std::shared_ptr<PyDetector>>(
        m, "Detector",
        "A trained detector: Detector.load(model_file) or Detector.train(dataset, classes)")
        .def_static(
            "load",
            [](py::handle path) {
                auto d = std::make_shared<PyDetector>(PyDetector{Detector{}, {}, PathOf(path)});
                py::gil_scoped_release release;
                d->detector = LoadModel(d->path, &d->record);
                return d;
            },
            py::arg("path"), "Reads a model file written by `frustum3d train` or save()")
        .def_static("train", &Train, py::arg("dataset"), py::arg("classes") = py::none(),
                    py::kw_only(), py::arg("config") = py::none(), py::arg("options") = py::none(),
                    py::arg("paper") = false, py::arg("shared_model") = false,
                    py::arg("paper_filters") = false, py::arg("all_cameras") = false,
                    py::arg("min_depth") = py::none(), py::arg("near_plane") = py::none(),
                    py::arg("threads") = 0,
                    "`frustum3d train` on a Dataset: one model per class of `classes` (default: "
                    "the dataset's class filter, else car) unless shared_model; config: a dict "
                    "overlaid on default_config(paper); options: the CLI's named options, "
                    "{name: value} (detector_options() lists them), applied after config")
        .def(
            "save",
            [](PyDetector& self, py::handle path) {
                const std::string file = PathOf(path);
                {
                    py::gil_scoped_release release;
                    SaveModel(file, self.detector, self.record);
                }
                self.path = file;
            },
            py::arg("path"), "Writes the model file (the CLI's format), atomically")
        .def("detect", &Detect, py::arg("points"), py::arg("cameras"), py::arg("boxes2d"),
             py::arg("camera_ids") = py::none(), py::arg("scores") = py::none(),
             py::arg("classes") = py::none(), py::kw_only(), py::arg("T_ego_lidar") = py::none(),
             py::arg("return_clusters") = false, kDetectDoc)
        .def("evaluate", &Evaluate, py::arg("dataset"), py::arg("classes") = py::none(),
             py::kw_only(), py::arg("paper_filters") = false, py::arg("all_cameras") = false,
             py::arg("min_depth") = py::none(), py::arg("near_plane") = py::none(),
             py::arg("threads") = 0, py::arg("return_objects") = false,
             "`frustum3d eval` on a Dataset's ground-truth proposals: the metrics JSON as a dict "
             "(with return_objects, also the list of METRICS.objects.json's records)")
        .def(
            "serves",
            [](const PyDetector& self, const std::string& c) { return self.detector.Serves(c); },
            py::arg("detection_class"), "Whether boxes of this class get a 3D box")
        .def_property_readonly(
            "classes", [](const PyDetector& self) { return self.detector.config().classes; })
        .def_property_readonly("per_class",
                               [](const PyDetector& self) { return self.detector.per_class(); })
        .def_property_readonly(
            "skipped",
            [](const PyDetector& self) {
                py::dict out;
                for (const SkippedClass& c : self.detector.skipped())
                    out[py::str(c.detection_class)] = c.objects;
                return out;
            },
            "Classes training skipped: {class: training objects with points}")
        .def_property_readonly("config",
                               [](const PyDetector& self) {
                                   return FromJson(DetectorConfigJson(self.detector.config()));
                               })
        .def_property_readonly("training",
                               [](const PyDetector& self) { return RecordOf(self.record); })
        .def_readonly("path", &PyDetector::path)
        .def("__repr__", &Describe);
}

}  // namespace frustum3d::python
