// open_dataset, Dataset, Frame and Camera: the datasets' frames as numpy arrays. A frame's points
// and intensities are views of the loaded frame (no copy), read-only since the frame owns them.

#include <pybind11/stl.h>

#include <cstdio>
#include <limits>

#include "binding.hpp"
#include "frustum3d/datasets/dataset_options.hpp"
#include "frustum3d/proposals/proposal.hpp"
#include "frustum3d/workflows/detect.hpp"

namespace frustum3d::python {
namespace {

// A number as text that reads back to the same double.
std::string NumberText(double value) {
    char text[32];
    std::snprintf(text, sizeof(text), "%.17g", value);
    return text;
}

// A read-only view of `count` rows of `columns` floats at `data`, kept alive by `owner`.
py::array_t<float> FloatView(const float* data, Eigen::Index count, py::ssize_t columns,
                             py::handle owner) {
    std::vector<py::ssize_t> shape = {py::ssize_t(count)}, strides = {py::ssize_t(sizeof(float))};
    if (columns > 0) {
        shape.push_back(columns);
        strides = {columns * py::ssize_t(sizeof(float)), py::ssize_t(sizeof(float))};
    }
    py::array_t<float> view(shape, strides, data, owner);
    view.attr("setflags")(py::arg("write") = false);
    return view;
}

py::list Strings(const std::vector<std::string>& values) {
    py::list out;
    for (const std::string& v : values) out.append(v);
    return out;
}

py::dict BoxesOf(const Frame& frame) {
    const size_t n = frame.annotations.size();
    std::vector<Box3D> boxes, global;
    std::vector<std::string> classes, categories, tokens, instances;
    std::vector<int> points, visibility;
    Eigen::MatrixXd velocity(n, 2);
    for (size_t i = 0; i < n; ++i) {
        const Annotation& a = frame.annotations[i];
        boxes.push_back(a.box);
        global.push_back(a.box_global);
        classes.push_back(a.detection_class);
        categories.push_back(a.category);
        tokens.push_back(a.token);
        instances.push_back(a.instance_token);
        points.push_back(a.num_lidar_pts);
        visibility.push_back(a.visibility);
        velocity.row(Eigen::Index(i)) = a.velocity_global.transpose();
    }
    py::dict out;
    out["boxes_3d"] = BoxesToNumpy(boxes);
    out["boxes_3d_global"] = BoxesToNumpy(global);
    out["classes"] = Strings(classes);
    out["categories"] = Strings(categories);
    out["tokens"] = Strings(tokens);
    out["instance_tokens"] = Strings(instances);
    out["num_lidar_pts"] = ToNumpy(std::move(points));
    out["visibility"] = ToNumpy(std::move(visibility));
    out["velocity_global"] = ToNumpy(velocity);
    return out;
}

py::dict GtProposalsOf(const Frame& frame, bool all_cameras, py::object min_depth,
                       py::object near_plane) {
    GtProposalConfig config;
    config.all_cameras = all_cameras;
    config.crop_frustums = false;  // the detector crops its frustums itself
    if (!min_depth.is_none()) {
        config.frustum.min_depth = CastOf<double>(min_depth, "min_depth", "a number");
    }
    if (!near_plane.is_none()) {
        config.frustum.near_plane = CastOf<double>(near_plane, "near_plane", "a number");
    }
    std::vector<Proposal> proposals;
    {
        py::gil_scoped_release release;
        proposals = GenerateGtProposals(frame, config);
    }
    Eigen::MatrixXd boxes2d(Eigen::Index(proposals.size()), 4);
    std::vector<int> cameras, annotations;
    std::vector<std::string> classes, tokens, camera_names;
    std::vector<Box3D> truth;
    std::vector<double> scores;
    for (size_t i = 0; i < proposals.size(); ++i) {
        const Proposal& p = proposals[i];
        boxes2d.row(Eigen::Index(i)) << p.box2d.x1, p.box2d.y1, p.box2d.x2, p.box2d.y2;
        scores.push_back(p.score);
        cameras.push_back(p.camera_index);
        annotations.push_back(p.annotation_index);
        classes.push_back(p.detection_class);
        tokens.push_back(p.annotation_token);
        camera_names.push_back(p.camera_name);
        truth.push_back(p.gt_box.value_or(Box3D{}));
    }
    py::dict out;
    out["boxes2d"] = ToNumpy(boxes2d);
    out["camera_ids"] = ToNumpy(std::move(cameras));
    out["scores"] = ToNumpy(scores);
    out["classes"] = Strings(classes);
    out["annotation_index"] = ToNumpy(std::move(annotations));
    out["annotation_tokens"] = Strings(tokens);
    out["camera_names"] = Strings(camera_names);
    out["gt_boxes_3d"] = BoxesToNumpy(truth);
    return out;
}

CameraView MakeCamera(py::handle K, py::handle T_cam_lidar, int width, int height,
                      std::string name) {
    CameraView view;
    view.name = std::move(name);
    view.camera.K = MatrixOf(K, 3, 3, "K");
    view.camera.T_cam_lidar = TransformOf(T_cam_lidar, "T_cam_lidar");
    view.camera.width = width;
    view.camera.height = height;
    ValidateCamera(view.camera, "Camera");
    return view;
}

void BindCamera(py::module_& m) {
    py::class_<CameraView>(m, "Camera",
                           "A pinhole camera seen from the LiDAR frame: intrinsics K (3x3), "
                           "T_cam_lidar (4x4: LiDAR frame -> camera frame, x right, y down, z "
                           "forward) and the image size [px].")
        .def(py::init(&MakeCamera), py::arg("K"), py::arg("T_cam_lidar"), py::arg("width"),
             py::arg("height"), py::arg("name") = "")
        .def_property_readonly("K", [](const CameraView& c) { return ToNumpy(c.camera.K); })
        .def_property_readonly("T_cam_lidar",
                               [](const CameraView& c) { return ToNumpy(c.camera.T_cam_lidar); })
        .def_property_readonly("width", [](const CameraView& c) { return c.camera.width; })
        .def_property_readonly("height", [](const CameraView& c) { return c.camera.height; })
        .def_property_readonly(
            "image_size",
            [](const CameraView& c) { return py::make_tuple(c.camera.width, c.camera.height); })
        .def_readonly("name", &CameraView::name)
        .def_readonly("image_path", &CameraView::image_path)
        .def_readonly("token", &CameraView::token)
        .def_readonly("timestamp", &CameraView::timestamp)
        .def("__repr__", [](const CameraView& c) {
            return "<frustum3d.Camera " + (c.name.empty() ? std::string("(unnamed)") : c.name) +
                   " " + std::to_string(c.camera.width) + "x" + std::to_string(c.camera.height) +
                   ">";
        });
}

// The frame's past scans, each a dict of its token, timestamp, pose and (N, 3) points (a view).
py::list PastScansOf(py::object self) {
    const Frame& f = self.cast<const Frame&>();
    py::list out;
    for (const PastScan& scan : f.past_scans) {
        py::dict d;
        d["token"] = scan.token;
        d["timestamp"] = scan.timestamp;
        d["lidar_path"] = scan.lidar_path;
        d["T_global_lidar"] = ToNumpy(scan.T_global_lidar);
        d["points"] = FloatView(scan.points.data(), scan.points.cols(), 3, self);
        out.append(d);
    }
    return out;
}

// Step 5a for boxes of this frame: their velocities from its past scans (global; NaN rows where
// none is measured), with the class's top speed as the search's bound.
py::dict ScanVelocitiesOf(const Frame& f, py::handle boxes_3d, py::handle classes) {
    const Eigen::MatrixXd rows = MatrixOf(boxes_3d, -1, 7, "boxes_3d");
    const std::vector<std::string> names = ClassesOf(classes, size_t(rows.rows()));
    std::vector<Box3D> boxes(size_t(rows.rows()));
    for (Eigen::Index i = 0; i < rows.rows(); ++i) {
        Box3D& box = boxes[size_t(i)];
        box.center = rows.row(i).head<3>().transpose();
        box.l = rows(i, 3), box.w = rows(i, 4), box.h = rows(i, 5), box.yaw = rows(i, 6);
    }
    std::vector<ScanVelocity> measured;
    {
        py::gil_scoped_release release;
        measured = frustum3d::ScanVelocitiesOf(f, boxes, names);
    }
    Eigen::MatrixXd velocities(rows.rows(), 2), matches(rows.rows(), 1);
    py::array_t<int> points(rows.rows());
    auto p = points.mutable_unchecked<1>();
    for (size_t i = 0; i < measured.size(); ++i) {
        velocities.row(Eigen::Index(i)) = measured[i].velocity_global.transpose();
        matches(Eigen::Index(i), 0) = measured[i].match;
        p(py::ssize_t(i)) = measured[i].points;
    }
    py::dict out;
    out["velocities_global"] = ToNumpy(velocities);
    out["matches"] = ToNumpy(matches);
    out["points"] = points;
    return out;
}

void BindFrame(py::module_& m) {
    py::class_<Frame, std::shared_ptr<Frame>>(
        m, "Frame",
        "One frame (a KITTI frame or a nuScenes keyframe sample): the LiDAR sweep in its sensor "
        "frame, its cameras and its ground truth in the LiDAR frame.")
        .def_readonly("dataset", &Frame::dataset)
        .def_readonly("scene", &Frame::scene)
        .def_readonly("token", &Frame::token)
        .def_readonly("timestamp", &Frame::timestamp)
        .def_readonly("lidar_path", &Frame::lidar_path)
        .def_readonly("lidar_token", &Frame::lidar_token)
        .def_property_readonly(
            "points",
            [](py::object self) {
                const Frame& f = self.cast<const Frame&>();
                return FloatView(f.points.data(), f.points.cols(), 3, self);
            },
            "(N, 3) float32 x, y, z in the LiDAR frame: a read-only view of the frame (no copy)")
        .def_property_readonly(
            "intensity",
            [](py::object self) {
                const Frame& f = self.cast<const Frame&>();
                return FloatView(f.intensity.data(), Eigen::Index(f.intensity.size()), 0, self);
            },
            "(N,) float32, one per point (read-only view)")
        .def_readonly("cameras", &Frame::cameras, "list of Camera")
        .def_property_readonly("T_global_lidar",
                               [](const Frame& f) { return ToNumpy(f.T_global_lidar); })
        .def_property_readonly("T_global_ego",
                               [](const Frame& f) { return ToNumpy(f.T_global_ego); })
        .def_property_readonly(
            "T_ego_lidar", [](const Frame& f) { return ToNumpy(DetectorContextOf(f).T_ego_lidar); },
            "LiDAR -> ego (x forward): Detector.detect's T_ego_lidar for this frame")
        .def_property_readonly("boxes", &BoxesOf,
                               "The ground truth: dict of boxes_3d (K, 7) [x, y, z, dx, dy, dz, "
                               "yaw] in the LiDAR frame (dx along the heading), boxes_3d_global, "
                               "classes, categories, tokens, instance_tokens, num_lidar_pts, "
                               "visibility, velocity_global (K, 2)")
        .def_property_readonly("past_scans", &PastScansOf,
                               "The LiDAR scans before this one, newest first (open_dataset's "
                               "past_scans): dicts of token, timestamp [us], lidar_path, "
                               "T_global_lidar and points (N, 3) float32 in that scan's own LiDAR "
                               "frame (read-only views)")
        .def("scan_velocities", &ScanVelocitiesOf, py::arg("boxes_3d"),
             py::arg("classes") = py::none(),
             "Step 5a: each box's velocity from the frame's past scans, as detect --past-scans "
             "measures it. boxes_3d (K, 7) [x, y, z, dx, dy, dz, yaw] in the LiDAR frame (dx "
             "along the heading), classes None, one name or K names (the class's top speed "
             "bounds the search; cones and barriers are static). Returns velocities_global "
             "(K, 2) [m/s], NaN where none is measured, matches (K, 1), the points' mean "
             "match 0..1, and points (K,) int32, the box's points compared (-1: none were; "
             "Tracker.update's points)")
        .def("gt_proposals", &GtProposalsOf, py::arg("all_cameras") = false,
             py::arg("min_depth") = py::none(), py::arg("near_plane") = py::none(),
             "Every annotation's projected 2D box in the camera where it is largest (all_cameras: "
             "in every camera that sees it), as a dict of boxes2d (M, 4), camera_ids, scores, "
             "classes (Detector.detect's inputs), annotation_index, annotation_tokens, "
             "camera_names and gt_boxes_3d (M, 7)")
        .def("__repr__", [](const Frame& f) {
            return "<frustum3d.Frame " + f.dataset + " " + f.token + ": " +
                   std::to_string(f.points.cols()) + " points, " +
                   std::to_string(f.cameras.size()) + " cameras, " +
                   std::to_string(f.annotations.size()) + " boxes>";
        });
}

std::shared_ptr<Frame> LoadFrame(const PyDataset& d, py::ssize_t index, bool with_points) {
    const auto n = py::ssize_t(d.dataset->NumFrames());
    if (index < 0) index += n;
    if (index < 0 || index >= n) {
        throw py::index_error("frame index out of range (" + std::to_string(n) + " frames)");
    }
    py::gil_scoped_release release;
    return std::make_shared<Frame>(d.dataset->LoadFrame(size_t(index), with_points));
}

std::shared_ptr<PyDataset> Open(const std::string& name, py::handle root,
                                const std::string& version, const std::string& split,
                                std::vector<std::string> scenes, const std::string& time_part,
                                std::vector<std::string> classes, int min_visibility,
                                int min_lidar_points, py::object max_distance, int past_scans,
                                double past_scan_age) {
    auto d = std::make_shared<PyDataset>();
    d->name = name;
    d->root = PathOf(root);
    // The CLI's options by the same names (DatasetOptionsOf): only max_distance None is absent.
    OptionValues values = {{"version", {version}},
                           {"split", {split}},
                           {"scenes", std::move(scenes)},
                           {"time-part", {time_part}},
                           {"classes", std::move(classes)},
                           {"min-visibility", {std::to_string(min_visibility)}},
                           {"min-lidar-points", {std::to_string(min_lidar_points)}},
                           {"past-scans", {std::to_string(past_scans)}},
                           {"past-scan-age", {NumberText(past_scan_age)}}};
    if (!max_distance.is_none()) {
        values["max-distance"] = {
            NumberText(CastOf<double>(max_distance, "max_distance", "a number"))};
    }
    d->options = DatasetOptionsOf(values);
    py::gil_scoped_release release;
    d->dataset = OpenDataset(d->name, d->root, d->options);
    return d;
}

}  // namespace

std::vector<PinholeCamera> CamerasOf(py::handle cameras) {
    if (py::isinstance<CameraView>(cameras) || py::isinstance<py::dict>(cameras)) {
        return CamerasOf(py::make_tuple(cameras));
    }
    std::vector<PinholeCamera> out;
    for (const py::handle c : py::iter(cameras)) {
        if (py::isinstance<CameraView>(c)) {
            out.push_back(c.cast<const CameraView&>().camera);
            continue;
        }
        if (!py::isinstance<py::dict>(c)) {
            throw py::type_error(
                "cameras: expected Camera objects or dicts with K, T_cam_lidar, "
                "width and height");
        }
        const auto d = py::reinterpret_borrow<py::dict>(c);
        for (const char* key : {"K", "T_cam_lidar"}) {
            if (!d.contains(key)) throw py::value_error(std::string("cameras: no '") + key + "'");
        }
        py::object width, height;
        if (d.contains("image_size")) {
            const auto size = CastOf<std::pair<int, int>>(d["image_size"], "cameras: image_size",
                                                          "(width, height) integers");
            width = py::int_(size.first);
            height = py::int_(size.second);
        } else if (d.contains("width") && d.contains("height")) {
            width = d["width"];
            height = d["height"];
        } else {
            throw py::value_error("cameras: no image size ('width' and 'height', or 'image_size')");
        }
        out.push_back(MakeCamera(d["K"], d["T_cam_lidar"],
                                 CastOf<int>(width, "cameras: width", "an integer"),
                                 CastOf<int>(height, "cameras: height", "an integer"), "")
                          .camera);
    }
    return out;
}

void BindDatasets(py::module_& m) {
    BindCamera(m);
    BindFrame(m);
    py::class_<PyDataset, std::shared_ptr<PyDataset>>(
        m, "Dataset", "A dataset opened by open_dataset: frames by index (len, [i], iteration)")
        .def_readonly("name", &PyDataset::name)
        .def_readonly("root", &PyDataset::root)
        .def_property_readonly("scenes", [](const PyDataset& d) { return d.dataset->SceneNames(); })
        .def("__len__", [](const PyDataset& d) { return d.dataset->NumFrames(); })
        .def(
            "__getitem__", [](const PyDataset& d, py::ssize_t i) { return LoadFrame(d, i, true); },
            py::arg("index"))
        .def("frame", &LoadFrame, py::arg("index"), py::arg("with_points") = true,
             "Frame `index`; with_points=False skips reading the point cloud")
        .def("__repr__", [](const PyDataset& d) {
            return "<frustum3d.Dataset " + d.name + " " + d.root + ": " +
                   std::to_string(d.dataset->NumFrames()) + " frames>";
        });
    m.def("open_dataset", &Open, py::arg("name"), py::arg("root"), py::kw_only(),
          py::arg("version") = DatasetOptions{}.version, py::arg("split") = "",
          py::arg("scenes") = std::vector<std::string>{}, py::arg("time_part") = "",
          py::arg("classes") = std::vector<std::string>{}, py::arg("min_visibility") = 0,
          py::arg("min_lidar_points") = 0, py::arg("max_distance") = py::none(),
          py::arg("past_scans") = 0, py::arg("past_scan_age") = PastScanOptions{}.max_age,
          "Opens 'kitti' or 'nuscenes' at root, as the CLI's --dataset, --dataroot, --version, "
          "--split, --scenes, --time-part, --classes, --min-visibility, --min-lidar-points and "
          "--max-distance do (KITTI: split 'training' by default or 'testing'). past_scans: "
          "nuScenes frames carry at most this many earlier LiDAR scans within past_scan_age "
          "seconds (Frame.past_scans, Frame.scan_velocities; detect's --past-scans).");
}

}  // namespace frustum3d::python
