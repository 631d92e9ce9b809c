#include "frustum3d/viz/viewer.hpp"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "encoding.hpp"
#include "frustum3d/viz/views.hpp"
#include "viewer_bundle.hpp"

namespace frustum3d {
namespace {

using Json = nlohmann::json;

// Per-point cluster codes of the page, and their precedence where frustums overlap.
constexpr int kOutside = -1, kGround = -2, kNoise = -3;
int Rank(int code) { return code >= 0 ? 3 : code == kNoise ? 2 : code == kGround ? 1 : 0; }

Json BoxJson(const std::optional<Box3D>& box) {
    if (!box) return nullptr;
    return {{"x", box->center.x()}, {"y", box->center.y()}, {"z", box->center.z()}, {"w", box->w},
            {"l", box->l},          {"h", box->h},          {"yaw", box->yaw}};
}

template <typename T>
std::string Base64Of(const std::vector<T>& values) {
    std::string bytes(values.size() * sizeof(T), '\0');
    if (!values.empty()) std::memcpy(bytes.data(), values.data(), bytes.size());
    return Base64(bytes);  // x86 and ARM are little-endian, as the page's typed arrays read them
}

// The points that go into the page (ascending indices): every frustum point, then the others
// evenly thinned to fill the limit; frustum points alone over the limit are thinned too.
std::vector<int> KeptPoints(const Points& points, const std::vector<int>& code, size_t limit) {
    std::vector<int> inside, outside;
    for (Eigen::Index i = 0; i < points.cols(); ++i) {
        if (!points.col(i).allFinite()) continue;
        (code[i] != kOutside ? inside : outside).push_back(int(i));
    }
    // `room` of `from`, evenly spaced (the k-th at k * size / room).
    auto stride = [](const std::vector<int>& from, size_t room) {
        if (room >= from.size()) return from;
        std::vector<int> kept(room);
        for (size_t k = 0; k < room; ++k) kept[k] = from[k * from.size() / room];
        return kept;
    };
    if (limit == 0) limit = inside.size() + outside.size();
    std::vector<int> kept = stride(inside, limit);
    const std::vector<int> rest = stride(outside, limit - kept.size());
    kept.insert(kept.end(), rest.begin(), rest.end());
    std::sort(kept.begin(), kept.end());
    return kept;
}

// Codes every point (kOutside .. cluster id) from the objects' traces; `chosen` receives each
// object's cluster id (its chosen points, also a fallback's).
std::vector<int> ClusterCodes(size_t n, const std::vector<ViewerObject>& objects,
                              std::vector<int>* chosen) {
    std::vector<int> code(n, kOutside);
    auto mark = [&](int i, int c) {
        if (i >= 0 && size_t(i) < n && Rank(c) >= Rank(code[i])) code[i] = c;
    };
    int next = 0;
    for (const ViewerObject& o : objects) {
        const ObjectTrace& t = o.trace;
        for (const int i : t.frustum) mark(i, kGround);
        const int own = std::min(next++, 32767);
        std::map<int, int> ids;
        for (size_t k = 0; k < t.object.size() && k < t.labels.size(); ++k) {
            const int label = t.labels[k];
            if (label < 0) {
                mark(t.object[k], kNoise);
            } else if (label == t.chosen_label) {
                mark(t.object[k], own);
            } else {
                if (!ids.count(label)) ids[label] = std::min(next++, 32767);
                mark(t.object[k], ids[label]);
            }
        }
        for (const int i : t.chosen) mark(i, own);
        chosen->push_back(t.chosen.empty() ? -1 : own);
    }
    return code;
}

Json PointsJson(const Points& points, const std::vector<int>& code, size_t limit) {
    const std::vector<int> kept = KeptPoints(points, code, limit);
    std::vector<float> xyz;
    std::vector<int16_t> clusters;
    xyz.reserve(3 * kept.size());
    clusters.reserve(kept.size());
    for (const int i : kept) {
        for (int a = 0; a < 3; ++a) xyz.push_back(points(a, i));
        clusters.push_back(int16_t(code[i]));
    }
    return {{"count", kept.size()},
            {"total", size_t(points.cols())},
            {"limit", limit},
            {"positions", Base64Of(xyz)},
            {"clusters", Base64Of(clusters)}};
}

// [camera origin, the 2D box's corners at `range` m camera depth] in the LiDAR frame.
Json WedgeJson(const PinholeCamera& camera, const Box2D& box, double range) {
    const Transform T_lidar_cam = camera.T_cam_lidar.inverse();
    const Eigen::Matrix3d K_inv = camera.K.inverse();
    const Eigen::Vector3d origin = T_lidar_cam.translation();
    Json wedge = Json::array({{origin.x(), origin.y(), origin.z()}});
    for (const auto& [u, v] : {std::pair{box.x1, box.y1}, std::pair{box.x2, box.y1},
                               std::pair{box.x2, box.y2}, std::pair{box.x1, box.y2}}) {
        const Eigen::Vector3d p = T_lidar_cam * (range * (K_inv * Eigen::Vector3d(u, v, 1.0)));
        wedge.push_back({p.x(), p.y(), p.z()});
    }
    return wedge;
}

Json ObjectJson(const Frame& frame, const ViewerObject& o, size_t id, int cluster,
                const ViewerConfig& config) {
    Json j = {{"id", id},
              {"class", o.detection_class},
              {"camera", size_t(o.camera) < frame.cameras.size() ? frame.cameras[o.camera].name
                                                                 : std::string()},
              {"box2d", {o.box2d.x1, o.box2d.y1, o.box2d.x2, o.box2d.y2}},
              {"score", o.score},
              {"score_2d", o.score_2d},
              {"annotation", o.annotation_index},
              {"truth", BoxJson(o.truth)},
              {"predicted", BoxJson(o.predicted)},
              {"fallback", o.fallback},
              {"empty", o.empty},
              {"frustum_points", o.trace.frustum.size()},
              {"cluster_points", o.trace.chosen.size()},
              {"cluster", cluster},
              {"iou3d", nullptr},
              {"iou_bev", nullptr},
              {"centre_error", nullptr},
              {"centre_error_bev", nullptr}};
    if (o.truth && o.predicted) {
        j["iou3d"] = Iou3D(*o.truth, *o.predicted);
        j["iou_bev"] = BevIou(*o.truth, *o.predicted);
        j["centre_error"] = (o.truth->center - o.predicted->center).norm();
        j["centre_error_bev"] = (o.truth->center - o.predicted->center).head<2>().norm();
    }
    if (size_t(o.camera) < frame.cameras.size()) {
        j["wedge"] = WedgeJson(frame.cameras[o.camera].camera, o.box2d, config.wedge_range_m);
    }
    return j;
}

// Each camera's image with its objects drawn (proposal, frustum points, boxes), scaled, as JPEG.
Json CamerasJson(const Frame& frame, const std::vector<ViewerObject>& objects,
                 const ViewerConfig& config) {
    Json cameras = Json::array();
    if (!config.images) return cameras;
    const std::vector<PinholeCamera> pinholes = CamerasOf(frame);
    for (size_t c = 0; c < frame.cameras.size(); ++c) {
        const std::string& path = frame.cameras[c].image_path;
        // A frame without its images (synth --no-images) still shows its points.
        if (path.empty() || !std::filesystem::exists(path)) continue;
        const cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
        if (image.empty()) continue;
        std::vector<ViewObject> views;
        for (const ViewerObject& o : objects) {
            if (size_t(o.camera) != c) continue;
            ViewObject view;
            view.camera = o.camera;
            view.box2d = o.box2d;
            view.truth = o.truth;
            view.predicted = o.predicted;
            view.trace = &o.trace;
            view.caption = o.detection_class;
            views.push_back(view);
        }
        cv::Mat drawn = DrawCameraView(image, pinholes, int(c), frame.points, views);
        const double scale = double(config.image_width_px) / std::max(1, drawn.cols);
        if (scale < 1.0) cv::resize(drawn, drawn, cv::Size(), scale, scale, cv::INTER_AREA);
        const std::string jpeg =
            EncodeImage(drawn, frame.cameras[c].image_path, ".jpg", config.jpeg_quality);
        cameras.push_back({{"name", frame.cameras[c].name},
                           {"width", drawn.cols},
                           {"height", drawn.rows},
                           {"image", "data:image/jpeg;base64," + Base64(jpeg)}});
    }
    return cameras;
}

// The viewer's script may not close the <script> element it is in.
void CheckScript(std::string_view script) {
    for (size_t at = script.find("</"); at != std::string_view::npos;
         at = script.find("</", at + 1)) {
        std::string tag(script.substr(at, 8));
        std::transform(tag.begin(), tag.end(), tag.begin(), ::tolower);
        if (tag == "</script") throw std::logic_error("the viewer's script holds </script");
    }
}

std::string ScriptOrThrow() {
    if (!ViewerAvailable()) throw std::runtime_error(ViewerUnavailableMessage());
    const std::string_view script = ViewerBundle();
    CheckScript(script);
    return std::string(script);
}

}  // namespace

std::vector<ViewerObject> ViewerObjectsOf(const Frame& frame, const Detector& detector,
                                          const std::vector<Proposal>& proposals) {
    std::vector<ObjectTrace> traces;
    const std::vector<ObjectObservation> observations =
        detector.Observe(frame.points, CamerasOf(frame), DetectorInputs(proposals), nullptr,
                         &traces, DetectorContextOf(frame));
    std::vector<ViewerObject> objects;
    for (size_t i = 0; i < proposals.size(); ++i) {
        ViewerObject o;
        o.detection_class = proposals[i].detection_class;
        o.camera = proposals[i].camera_index;
        o.box2d = proposals[i].box2d;
        o.score_2d = proposals[i].score;
        o.annotation_index = proposals[i].annotation_index;
        if (o.annotation_index >= 0 && size_t(o.annotation_index) < frame.annotations.size())
            o.truth = frame.annotations[o.annotation_index].box;
        o.fallback = observations[i].fallback;
        o.empty = observations[i].empty;
        o.trace = std::move(traces[i]);
        objects.push_back(std::move(o));
    }
    return objects;
}

std::vector<ViewerObject> ViewerObjectsOf(const Frame& frame, const Detector& detector,
                                          const FrameDetections& detections) {
    std::vector<Proposal> proposals;
    for (const DetectedObject& d : detections.objects) {
        Proposal p;
        p.camera_index = d.camera_index;
        p.camera_name = d.camera_name;
        p.annotation_index = d.annotation_index;
        p.detection_class = d.detection_class;
        p.box2d = d.box2d;
        p.score = d.score_2d;
        proposals.push_back(std::move(p));
    }
    std::vector<ViewerObject> objects = ViewerObjectsOf(frame, detector, proposals);
    for (size_t i = 0; i < objects.size(); ++i) {
        const Detection& d = detections.objects[i].detection;
        objects[i].predicted = d.box;
        objects[i].score = d.score;
        objects[i].fallback = d.fallback;
        objects[i].empty = d.empty;
    }
    return objects;
}

std::string ViewerSceneJson(const Frame& frame, const std::vector<ViewerObject>& objects,
                            const std::string& title, const ViewerConfig& config) {
    std::vector<int> chosen;
    const std::vector<int> code = ClusterCodes(size_t(frame.points.cols()), objects, &chosen);
    // The vehicle's forward axis in the LiDAR frame (KITTI: +x; nuScenes' LIDAR_TOP: about +y),
    // for the page's starting view from behind the vehicle.
    Eigen::Vector2d forward =
        (DetectorContextOf(frame).T_ego_lidar.linear().transpose() * Eigen::Vector3d::UnitX())
            .head<2>();
    forward = forward.norm() > 1e-6 ? forward.normalized() : Eigen::Vector2d::UnitX();
    Json scene = {{"format", 1},
                  {"forward", {forward.x(), forward.y()}},
                  {"title", title},
                  {"dataset", frame.dataset},
                  {"scene", frame.scene},
                  {"token", frame.token},
                  {"points", PointsJson(frame.points, code, config.max_points)},
                  {"objects", Json::array()},
                  {"ground_truth", Json::array()},
                  {"cameras", CamerasJson(frame, objects, config)}};
    std::vector<bool> matched(frame.annotations.size(), false);
    for (size_t i = 0; i < objects.size(); ++i) {
        scene["objects"].push_back(ObjectJson(frame, objects[i], i, chosen[i], config));
        const int a = objects[i].annotation_index;
        if (a >= 0 && size_t(a) < matched.size()) matched[a] = true;
    }
    for (size_t a = 0; a < frame.annotations.size(); ++a) {
        const Annotation& annotation = frame.annotations[a];
        if (matched[a] || annotation.box.l <= 0.0 || annotation.category == "DontCare") continue;
        scene["ground_truth"].push_back({{"class", annotation.detection_class},
                                         {"category", annotation.category},
                                         {"box", BoxJson(annotation.box)}});
    }
    // Inside <script>: no '<' at all (JSON has it only in strings, where \u003c is the same).
    std::string text = scene.dump();
    std::string out;
    out.reserve(text.size());
    for (const char c : text) {
        if (c == '<') {
            out += "\\u003c";
        } else {
            out += c;
        }
    }
    return out;
}

bool ViewerAvailable() { return !ViewerBundle().empty(); }

std::string ViewerUnavailableMessage() {
    return "the 3D viewer is not in this build: it needs npm at build time (Debian package npm) "
           "and the CMake option FRUSTUM3D_BUILD_VIEWER=ON (cmake -DFRUSTUM3D_BUILD_VIEWER=ON, "
           "then rebuild)";
}

std::string ViewerSection(const std::string& scene_json) {
    const std::string script = ScriptOrThrow();
    return "<div id=\"frustum3d-viewer\"></div>\n"
           "<script type=\"application/json\" id=\"frustum3d-scene\">" +
           scene_json + "</script>\n<script>" + script + "</script>\n";
}

std::string ViewerPage(const std::string& scene_json, const std::string& title) {
    const std::string section = ViewerSection(scene_json);
    // The policy forbids every fetch: the page can only use what it holds.
    return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
           "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; "
           "img-src data:; style-src 'unsafe-inline'; script-src 'unsafe-inline'\">"
           "<meta name=\"viewport\" content=\"width=device-width\"><title>" +
           EscapeHtml(title) + "</title></head>\n<body class=\"f3d-page\">\n" + section +
           "</body></html>\n";
}

}  // namespace frustum3d
