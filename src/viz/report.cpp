#include "frustum3d/viz/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "encoding.hpp"
#include "frustum3d/io/errors.hpp"
#include "frustum3d/io/files.hpp"
#include "frustum3d/io/staged_output.hpp"
#include "frustum3d/viz/plots.hpp"
#include "frustum3d/viz/viewer.hpp"
#include "frustum3d/viz/views.hpp"

namespace frustum3d {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

std::string EncodePng(const cv::Mat& image, const std::string& what) {
    return EncodeImage(image, what, ".png");
}

void WritePng(const std::string& path, const cv::Mat& image) {
    WriteFileAtomic(path, EncodePng(image, path));
}

std::string Escape(const std::string& text) { return EscapeHtml(text); }

std::string Fixed(const Json& value, int digits = 3) {
    if (!value.is_number()) return "–";
    char text[32];
    std::snprintf(text, sizeof text, "%.*f", digits, value.get<double>());
    return text;
}

Json ReadJson(const std::string& path) {
    const std::string text = ReadFile(path);
    try {
        return Json::parse(text);
    } catch (const std::exception& e) {
        throw DatasetError(path, std::string("malformed JSON: ") + e.what());
    }
}

Box3D BoxFromJson(const Json& j) {
    Box3D b;
    b.center = {j.at("x").get<double>(), j.at("y").get<double>(), j.at("z").get<double>()};
    b.w = j.at("w").get<double>();
    b.l = j.at("l").get<double>();
    b.h = j.at("h").get<double>();
    b.yaw = j.at("yaw").get<double>();
    return b;
}

// An image as an <img> with the PNG embedded, and written beside the page as well.
struct Page {
    std::string out_dir;
    std::string html;

    void Image(const std::string& file_name, const cv::Mat& image, const std::string& alt) {
        const std::string png = EncodePng(image, out_dir + "/" + file_name);
        WriteFileAtomic(out_dir + "/" + file_name, png);
        html += "<img src=\"data:image/png;base64," + Base64(png) + "\" alt=\"" + Escape(alt) +
                "\" title=\"" + Escape(file_name) + "\">\n";
    }
};

const std::vector<std::string> kTargets = {"x", "y", "z", "w", "l", "h", "yaw"};

// The heading's axis beside the best constant axis (absent from older metrics files): a share
// that the constant reaches too measures the road, not the method.
void HeadingAxisTable(const Json& m, std::string* html) {
    if (!m.contains("heading_axis")) return;
    *html +=
        "<h2>Heading axis against a constant</h2>\n<p>Share of objects whose box axis is within "
        "0.3 rad of the truth (mod π), and the share the best single axis, chosen with hindsight, "
        "gets on the same objects.</p>\n<table><tr><th>objects</th><th>count</th>"
        "<th>axis right</th><th>constant axis</th><th>constant [rad]</th></tr>\n";
    auto row = [&](const std::string& name, const Json& h) {
        *html += "<tr><td>" + Escape(name) + "</td><td>" + std::to_string(h.value("objects", 0)) +
                 "</td><td>" + Fixed(h.value("share_right", Json())) + "</td><td>" +
                 Fixed(h.value("constant_share", Json())) + "</td><td>" +
                 Fixed(h.value("constant_axis_rad", Json())) + "</td></tr>\n";
    };
    row("all", m["heading_axis"]);
    if (m.contains("dense") && m["dense"].contains("heading_axis")) {
        row("≥ " + std::to_string(m["dense"].value("min_cluster_points", 0)) + " cluster points",
            m["dense"]["heading_axis"]);
    }
    *html += "</table>\n";
}

void MetricsTables(const Json& m, std::string* html) {
    *html +=
        "<h2>Table 1: R² per target (the paper's \"accuracy\") and mean IoU</h2>\n<table><tr>"
        "<th>objects</th>";
    for (const auto& t : kTargets) *html += "<th>" + t + "</th>";
    *html += "<th>mean</th><th>IoU3D</th><th>IoU BEV</th></tr>\n<tr><td>" +
             std::to_string(m.value("instances", 0)) + "</td>";
    for (const auto& t : kTargets) *html += "<td>" + Fixed(m["r2"][t]) + "</td>";
    *html += "<td>" + Fixed(m["r2"]["mean"]) + "</td><td>" + Fixed(m["iou3d_mean"]) + "</td><td>" +
             Fixed(m["iou_bev_mean"]) + "</td></tr></table>\n";

    *html +=
        "<h2>Honest extras</h2>\n<table><tr><th>3D IoU ≥ 0.5</th><th>3D IoU ≥ 0.7</th>"
        "<th>ATE [m]</th><th>ASE</th><th>AOE [rad]</th><th>AOE mod π</th>";
    for (const auto& t : kTargets) *html += "<th>MAE " + t + "</th>";
    *html += "</tr>\n<tr><td>" + Fixed(m["iou3d_ge_0.5"]) + "</td><td>" + Fixed(m["iou3d_ge_0.7"]) +
             "</td><td>" + Fixed(m["ate"]) + "</td><td>" + Fixed(m["ase"]) + "</td><td>" +
             Fixed(m["aoe"]) + "</td><td>" + Fixed(m["aoe_mod_pi"]) + "</td>";
    for (const auto& t : kTargets) *html += "<td>" + Fixed(m["mae"][t]) + "</td>";
    *html += "</tr></table>\n";
    HeadingAxisTable(m, html);

    if (m.contains("timing_ms")) {
        *html += "<h2>Table 2: inference time per module [ms per object]</h2>\n<table><tr>";
        const Json& t = m["timing_ms"];
        const Json& s = m.contains("timing_ms_std") ? m["timing_ms_std"] : Json::object();
        for (auto it = t.begin(); it != t.end(); ++it) *html += "<th>" + Escape(it.key()) + "</th>";
        *html += "</tr>\n<tr>";
        for (auto it = t.begin(); it != t.end(); ++it) {
            *html += "<td>" + Fixed(it.value()) +
                     (s.contains(it.key()) ? " ± " + Fixed(s[it.key()]) : std::string()) + "</td>";
        }
        *html += "</tr></table>\n";
    }
}

// Metrics by distance band, within 50 m and by camera (absent from older metrics files).
void BreakdownTable(const Json& m, std::string* html) {
    if (!m.contains("by_distance_m") || !m.contains("by_camera")) return;
    *html +=
        "<h2>By distance band [m] and camera</h2>\n<table><tr><th>group</th><th>objects</th>"
        "<th>IoU3D</th><th>IoU BEV</th><th>ATE [m]</th><th>median [m]</th><th>AOE [rad]</th>"
        "<th>axis right</th><th>constant axis</th><th>fallbacks</th></tr>\n";
    auto row = [&](const std::string& name, const Json& g) {
        const Json axis = g.value("heading_axis", Json::object());
        *html += "<tr><td>" + Escape(name) + "</td><td>" + std::to_string(g.value("instances", 0)) +
                 "</td><td>" + Fixed(g["iou3d_mean"]) + "</td><td>" + Fixed(g["iou_bev_mean"]) +
                 "</td><td>" + Fixed(g["ate"], 2) + "</td><td>" + Fixed(g["ate_median"], 2) +
                 "</td><td>" + Fixed(g["aoe"]) + "</td><td>" +
                 Fixed(axis.value("share_right", Json())) + "</td><td>" +
                 Fixed(axis.value("constant_share", Json())) + "</td><td>" +
                 std::to_string(g.value("fallbacks", 0)) + "</td></tr>\n";
    };
    for (auto it = m["by_distance_m"].begin(); it != m["by_distance_m"].end(); ++it)
        row(it.key(), it.value());
    if (m.contains("within_50m")) row("within 50 m", m["within_50m"]);
    if (m.contains("dense")) {
        row("≥ " + std::to_string(m["dense"].value("min_cluster_points", 0)) + " cluster points",
            m["dense"]);
    }
    for (auto it = m["by_camera"].begin(); it != m["by_camera"].end(); ++it)
        row(it.key(), it.value());
    *html += "</table>\n";
}

void ObjectPlots(const Json& objects, Page* page) {
    std::vector<double> iou, distance;
    std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> scatter;
    for (const Json& o : objects) {
        iou.push_back(o["iou3d"].is_number() ? o["iou3d"].get<double>() : 0.0);
        distance.push_back(o.value("distance", 0.0));
        for (const auto& t : kTargets) {
            scatter[t].first.push_back(o["truth"][t].get<double>());
            scatter[t].second.push_back(o["predicted"][t].get<double>());
        }
    }
    page->html += "<h2>Plots</h2>\n<div class=\"grid\">\n";
    PlotConfig config;
    config.title = "3D IoU over " + std::to_string(objects.size()) + " objects";
    config.x_label = "3D IoU";
    config.y_label = "objects";
    page->Image("iou_histogram.png", PlotHistogram(iou, 20, 0.0, 1.0, config), config.title);
    for (const auto& t : kTargets) {
        PlotConfig c;
        c.title = "predicted vs true " + t;
        c.x_label = "true " + t;
        c.y_label = "predicted";
        c.width_px = 420;
        c.height_px = 360;
        page->Image("scatter_" + t + ".png",
                    PlotScatter(scatter[t].first, scatter[t].second, true, c), c.title);
    }
    // Error by distance: mean 3D IoU and mean centre error per 10 m bin.
    std::map<int, std::vector<size_t>> bins;
    for (size_t i = 0; i < distance.size(); ++i) bins[int(distance[i] / 10.0)].push_back(i);
    Curve iou_curve{"mean 3D IoU", {}, {}}, ate_curve{"mean centre error / 10 m", {}, {}};
    for (const auto& [bin, members] : bins) {
        double iou_sum = 0.0, err_sum = 0.0;
        for (const size_t i : members) {
            iou_sum += iou[i];
            const Json& o = objects[i];
            const Box3D truth = BoxFromJson(o["truth"]), predicted = BoxFromJson(o["predicted"]);
            err_sum += (truth.center - predicted.center).head<2>().norm();
        }
        const double centre = 10.0 * bin + 5.0;
        iou_curve.x.push_back(centre);
        iou_curve.y.push_back(iou_sum / double(members.size()));
        ate_curve.x.push_back(centre);
        ate_curve.y.push_back(err_sum / double(members.size()) / 10.0);
    }
    PlotConfig d;
    d.title = "error by distance (10 m bins)";
    d.x_label = "BEV distance from the LiDAR [m]";
    d.y_label = "IoU / (error / 10 m)";
    page->Image("error_by_distance.png", PlotCurves({iou_curve, ate_curve}, d), d.title);
    page->html += "</div>\n";
}

void TimeBars(const Json& metrics, Page* page) {
    if (!metrics.contains("timing_ms")) return;
    std::vector<std::string> labels;
    std::vector<double> values, errors;
    for (const char* key : {"frustum", "ground", "segmentation", "features", "regression"}) {
        if (!metrics["timing_ms"].contains(key)) continue;
        labels.push_back(key);
        values.push_back(metrics["timing_ms"][key].get<double>());
        const Json& s = metrics.contains("timing_ms_std") ? metrics["timing_ms_std"] : Json();
        errors.push_back(s.is_object() && s.contains(key) ? s[key].get<double>() : 0.0);
    }
    PlotConfig config;
    config.title = "inference time per module (mean +- std)";
    config.y_label = "ms per object";
    page->Image("time_per_module.png", PlotBars(labels, values, errors, config), config.title);
}

// Precision-recall curves from a nuScenes details JSON ({"class:threshold": {recall,
// precision, ...}}), one plot per class that has any precision.
void PrCurves(const Json& details, Page* page) {
    std::map<std::string, std::vector<Curve>> by_class;
    for (auto it = details.begin(); it != details.end(); ++it) {
        const std::string key = it.key();
        const size_t colon = key.find(':');
        if (colon == std::string::npos || !it.value().contains("precision")) continue;
        std::vector<double> recall, precision;
        for (const Json& v : it.value()["recall"])
            recall.push_back(v.is_number() ? v.get<double>() : 0.0);
        for (const Json& v : it.value()["precision"])
            precision.push_back(v.is_number() ? v.get<double>() : 0.0);
        if (*std::max_element(precision.begin(), precision.end()) <= 0.0) continue;
        by_class[key.substr(0, colon)].push_back(
            {"d = " + key.substr(colon + 1) + " m", recall, precision});
    }
    if (by_class.empty()) return;
    page->html += "<h2>nuScenes precision-recall</h2>\n<div class=\"grid\">\n";
    for (const auto& [name, curves] : by_class) {
        PlotConfig config;
        config.title = "precision-recall: " + name;
        config.x_label = "recall";
        config.y_label = "precision";
        config.width_px = 480;
        config.height_px = 380;
        page->Image("pr_" + name + ".png", PlotCurves(curves, config, {0, 1}, {0, 1.05}),
                    config.title);
    }
    page->html += "</div>\n";
}

void NuScenesTable(const Json& s, std::string* html) {
    *html +=
        "<h2>nuScenes detection metrics</h2>\n<table><tr><th>mAP</th><th>mATE</th>"
        "<th>mASE</th><th>mAOE</th><th>mAVE</th><th>mAAE</th><th>NDS</th></tr>\n<tr><td>" +
        Fixed(s["mean_ap"], 4) + "</td>";
    for (const char* key : {"trans_err", "scale_err", "orient_err", "vel_err", "attr_err"})
        *html += "<td>" + Fixed(s["tp_errors"][key], 4) + "</td>";
    *html += "<td>" + Fixed(s["nd_score"], 4) + "</td></tr></table>\n";
    if (!s.contains("label_aps")) return;
    *html +=
        "<table><tr><th>class</th><th>AP</th><th>ATE</th><th>ASE</th><th>AOE</th>"
        "<th>AVE</th><th>AAE</th></tr>\n";
    for (auto it = s["label_aps"].begin(); it != s["label_aps"].end(); ++it) {
        double ap = 0.0;
        for (auto th = it.value().begin(); th != it.value().end(); ++th)
            ap += th.value().get<double>() / double(it.value().size());
        *html += "<tr><td>" + Escape(it.key()) + "</td><td>" + Fixed(Json(ap)) + "</td>";
        const Json& e = s["label_tp_errors"][it.key()];
        for (const char* key : {"trans_err", "scale_err", "orient_err", "vel_err", "attr_err"})
            *html += "<td>" + Fixed(e.contains(key) ? e[key] : Json()) + "</td>";
        *html += "</tr>\n";
    }
    *html += "</table>\n";
}

GalleryEntry SaveGalleryEntry(const std::string& dir, const std::string& stem,
                              const std::string& title, const cv::Mat& camera_view,
                              const cv::Mat& bev_view) {
    GalleryEntry entry{title, stem + "_camera.png", stem + "_bev.png"};
    WritePng(dir + "/" + entry.camera_png, camera_view);
    WritePng(dir + "/" + entry.bev_png, bev_view);
    return entry;
}

void WriteGalleryListing(const std::string& dir, const std::vector<GalleryEntry>& entries) {
    Json listing = Json::array();
    for (const GalleryEntry& e : entries)
        listing.push_back({{"title", e.title}, {"camera", e.camera_png}, {"bev", e.bev_png}});
    WriteFileAtomic(dir + "/gallery.json", listing.dump(1));
}

// The report's 3D view of one frame: `dir/scene3d.json`, when this build has the viewer.
void WriteGalleryScene(const std::string& dir, const Frame& frame,
                       const std::vector<ViewerObject>& objects, const std::string& title) {
    if (ViewerAvailable())
        WriteFileAtomic(dir + "/scene3d.json", ViewerSceneJson(frame, objects, title));
}

// The frame with the most evaluated objects, with their predicted boxes, in 3D.
void RenderEvaluationScene(const Dataset& dataset, const Detector& detector,
                           const std::vector<const ObjectRecord*>& objects, const EvalResult& eval,
                           const std::string& dir) {
    if (objects.empty() || !ViewerAvailable()) return;
    std::map<size_t, std::vector<size_t>> by_frame;
    for (size_t i = 0; i < objects.size(); ++i) by_frame[objects[i]->frame_index].push_back(i);
    const auto most = std::max_element(
        by_frame.begin(), by_frame.end(),
        [](const auto& a, const auto& b) { return a.second.size() < b.second.size(); });
    const Frame frame = dataset.LoadFrame(most->first, true);
    std::vector<Proposal> proposals;
    std::vector<size_t> members;
    for (const size_t i : most->second) {
        Proposal p;
        for (size_t c = 0; c < frame.cameras.size(); ++c)
            if (frame.cameras[c].name == objects[i]->camera) p.camera_index = int(c);
        for (size_t a = 0; a < frame.annotations.size(); ++a)
            if (frame.annotations[a].token == objects[i]->annotation_token)
                p.annotation_index = int(a);
        if (p.camera_index < 0) continue;
        p.box2d = objects[i]->box2d;
        p.detection_class = objects[i]->detection_class;
        proposals.push_back(p);
        members.push_back(i);
    }
    std::vector<ViewerObject> views = ViewerObjectsOf(frame, detector, proposals);
    for (size_t k = 0; k < views.size(); ++k) {
        const Detection& d = eval.detections[members[k]];
        views[k].truth = objects[members[k]]->gt_box;
        views[k].predicted = d.box;
        views[k].score = d.score;
        views[k].fallback = d.fallback;
        views[k].empty = d.empty;
    }
    WriteGalleryScene(dir, frame, views,
                      "frame " + frame.token + ": the " + std::to_string(views.size()) +
                          " evaluated objects of the frame with the most");
}

// The 3D view of the gallery's scene3d.json, or a note when this build has no viewer.
std::string ReportViewerSection(const std::string& gallery) {
    if (!ViewerAvailable()) {
        return "<h2>3D view</h2>\n<p>Not in this build: " + Escape(ViewerUnavailableMessage()) +
               ".</p>\n";
    }
    const std::string scene = gallery + "/scene3d.json";
    if (gallery.empty() || !fs::exists(scene)) return "";
    return "<h2>3D view</h2>\n<p>Drag to orbit, right-drag to pan, scroll to zoom; click a box "
           "for its numbers.</p>\n" +
           ViewerSection(ReadFile(scene));
}

}  // namespace

std::string ObjectsPathFor(const std::string& metrics_json) {
    fs::path p(metrics_json);
    return (p.parent_path() / (p.stem().string() + ".objects.json")).string();
}

std::string GalleryPathFor(const std::string& metrics_json) {
    fs::path p(metrics_json);
    return (p.parent_path() / (p.stem().string() + ".gallery")).string();
}

std::vector<GalleryEntry> RenderGallery(const Dataset& dataset, const Detector& detector,
                                        const std::vector<const ObjectRecord*>& objects,
                                        const EvalResult& eval, const std::string& dir,
                                        int per_group) {
    if (objects.size() != eval.detections.size()) {
        throw std::invalid_argument("RenderGallery: objects and detections differ in count");
    }
    std::vector<size_t> order(objects.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::vector<double> iou(objects.size());
    for (size_t i = 0; i < objects.size(); ++i)
        iou[i] = Iou3D(objects[i]->gt_box, eval.detections[i].box);
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return iou[a] > iou[b]; });
    // Best, median and worst groups, without repeats when there are few objects.
    std::vector<std::pair<std::string, size_t>> chosen;
    const size_t n = order.size(), k = size_t(std::max(0, per_group));
    std::vector<bool> taken(n, false);
    auto take = [&](const std::string& group, size_t start) {
        for (size_t j = 0, rank = 1; j < k && start + j < n; ++j) {
            const size_t at = start + j;
            if (taken[at]) continue;
            taken[at] = true;
            chosen.push_back({group + " " + std::to_string(rank++), order[at]});
        }
    };
    take("best", 0);
    take("median", n > k ? (n - k) / 2 : 0);
    take("worst", n > k ? n - k : 0);

    StagedFolder staged(dir);  // the gallery appears whole or not at all
    std::vector<GalleryEntry> entries;
    for (size_t e = 0; e < chosen.size(); ++e) {
        const auto& [title, index] = chosen[e];
        const ObjectRecord& object = *objects[index];
        const Detection& detection = eval.detections[index];
        const Frame frame = dataset.LoadFrame(object.frame_index, true);
        int camera = -1;
        std::vector<PinholeCamera> cameras;
        for (size_t c = 0; c < frame.cameras.size(); ++c) {
            cameras.push_back(frame.cameras[c].camera);
            if (frame.cameras[c].name == object.camera) camera = int(c);
        }
        if (camera < 0) continue;  // cannot happen for records of this dataset
        std::vector<ObjectTrace> traces;
        detector.Observe(frame.points, cameras,
                         {{camera, object.box2d, 1.0, object.detection_class}}, nullptr, &traces,
                         DetectorContextOf(frame));
        ViewObject view;
        view.camera = camera;
        view.box2d = object.box2d;
        view.truth = object.gt_box;
        view.predicted = detection.box;
        view.trace = &traces[0];
        char caption[96];
        std::snprintf(caption, sizeof caption, "3D IoU %.2f", iou[index]);
        view.caption = caption;
        const cv::Mat image = cv::imread(frame.cameras[camera].image_path, cv::IMREAD_COLOR);
        cv::Mat full = DrawCameraView(image, cameras, camera, frame.points, {view});
        // Crop around the 2D box (2.5 times its size, at least 480 x 320 px), then scale.
        const double cx = 0.5 * (object.box2d.x1 + object.box2d.x2);
        const double cy = 0.5 * (object.box2d.y1 + object.box2d.y2);
        const double half_w = std::max(240.0, 1.25 * (object.box2d.x2 - object.box2d.x1));
        const double half_h = std::max(160.0, 1.25 * (object.box2d.y2 - object.box2d.y1));
        cv::Rect crop(int(cx - half_w), int(cy - half_h), int(2 * half_w), int(2 * half_h));
        crop &= cv::Rect(0, 0, full.cols, full.rows);
        cv::Mat camera_view = crop.area() > 0 ? full(crop).clone() : full;
        const double scale = 560.0 / std::max(camera_view.cols, camera_view.rows);
        cv::resize(camera_view, camera_view, cv::Size(), scale, scale, cv::INTER_AREA);
        BevStyle bev;
        bev.centre = object.gt_box.center.head<2>();
        bev.half_extent_m = 12.0;
        bev.size_px = 420;
        bev.grid_m = 5.0;
        const cv::Mat bev_view = DrawBev(frame.points, cameras, {view}, bev);

        char text[160];
        std::snprintf(text, sizeof text, "%s: %s %s, 3D IoU %.2f, %.1f m, %d cluster points%s",
                      title.c_str(), object.sample_token.substr(0, 8).c_str(),
                      object.camera.c_str(), iou[index], object.gt_box.center.head<2>().norm(),
                      object.observation.cluster_points, detection.fallback ? " (fallback)" : "");
        entries.push_back(SaveGalleryEntry(staged.path(), "object_" + std::to_string(e), text,
                                           camera_view, bev_view));
    }
    WriteGalleryListing(staged.path(), entries);
    RenderEvaluationScene(dataset, detector, objects, eval, staged.path());
    staged.Commit();
    return entries;
}

void WriteReport(const ReportInputs& inputs, const std::string& out_dir) {
    const Json metrics =
        inputs.metrics_json.empty() ? Json::object() : ReadJson(inputs.metrics_json);
    fs::create_directories(out_dir);
    Page page{out_dir, ""};
    page.html =
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
        "<title>frustum3d report</title><style>"
        "body{font-family:sans-serif;margin:24px;color:#222}"
        "table{border-collapse:collapse;margin:8px 0 16px}"
        "td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}"
        "th{background:#eee}.grid{display:flex;flex-wrap:wrap;gap:8px}"
        ".gallery figure{display:inline-block;margin:6px;vertical-align:top}"
        "figcaption{font-size:13px;max-width:980px}img{border:1px solid #ccc}"
        "pre{background:#f6f6f6;padding:8px}"
        "</style></head><body>\n<h1>frustum3d report</h1>\n<p>";
    for (const char* key :
         {"dataset", "dataroot", "version", "split", "protocol", "classes", "filters", "model"}) {
        if (metrics.contains(key) && metrics[key].is_string()) {
            page.html += "<b>" + std::string(key) +
                         "</b>: " + Escape(metrics[key].get<std::string>()) + "<br>\n";
        }
    }
    if (metrics.contains("fallbacks")) {
        page.html +=
            "<b>fallbacks</b>: " + std::to_string(metrics["fallbacks"].value("no_cluster", 0)) +
            " without a cluster, " + std::to_string(metrics["fallbacks"].value("no_points", 0)) +
            " without points<br>\n";
    }
    if (metrics.contains("cluster_choice")) {
        const Json& c = metrics["cluster_choice"];
        page.html +=
            "<b>cluster choice</b>: the right cluster (most of the true box's points) for " +
            std::to_string(c.value("right_chosen", 0)) + " of the " +
            std::to_string(c.value("right_possible", 0)) +
            " objects where a candidate holds any<br>\n";
    }
    page.html += "</p>\n";
    if (!inputs.metrics_json.empty()) {
        MetricsTables(metrics, &page.html);
        BreakdownTable(metrics, &page.html);
    }
    if (!inputs.nuscenes_summary_json.empty()) {
        NuScenesTable(ReadJson(inputs.nuscenes_summary_json), &page.html);
    }
    if (!inputs.evaluation_text.empty()) {
        page.html +=
            "<h2>Official evaluation</h2>\n<pre>" + Escape(inputs.evaluation_text) + "</pre>\n";
    }
    if (!inputs.metrics_json.empty()) {
        const std::string objects_path =
            inputs.objects_json.empty() ? ObjectsPathFor(inputs.metrics_json) : inputs.objects_json;
        const Json objects_file = ReadJson(objects_path);
        if (!objects_file.contains("objects") || !objects_file["objects"].is_array()) {
            throw DatasetError(objects_path, "no \"objects\" list");
        }
        ObjectPlots(objects_file["objects"], &page);
        page.html += "<div class=\"grid\">\n";
        TimeBars(metrics, &page);
        page.html += "</div>\n";
    }
    if (!inputs.nuscenes_details_json.empty()) {
        PrCurves(ReadJson(inputs.nuscenes_details_json), &page);
    }

    const std::string gallery = !inputs.gallery_dir.empty()   ? inputs.gallery_dir
                                : inputs.metrics_json.empty() ? std::string()
                                                              : GalleryPathFor(inputs.metrics_json);
    if (!gallery.empty() && fs::exists(gallery + "/gallery.json")) {
        page.html += "<h2>Gallery</h2>\n<div class=\"gallery\">\n";
        for (const Json& entry : ReadJson(gallery + "/gallery.json")) {
            page.html += "<figure>";
            for (const char* key : {"camera", "bev"}) {
                const std::string path = gallery + "/" + entry.at(key).get<std::string>();
                const cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
                if (image.empty()) throw DatasetError(path, "missing or unreadable image");
                page.Image("gallery_" + entry.at(key).get<std::string>(), image,
                           entry.at("title").get<std::string>());
            }
            page.html += "<figcaption>" + Escape(entry.at("title").get<std::string>()) +
                         "</figcaption></figure>\n";
        }
        page.html += "</div>\n";
    }
    if (!gallery.empty()) page.html += ReportViewerSection(gallery);
    page.html += "</body></html>\n";
    WriteFileAtomic(out_dir + "/index.html", page.html);
}

std::vector<GalleryEntry> RenderDetectionGallery(const Dataset& dataset, const Detector& detector,
                                                 const DetectRunResult& run, const std::string& dir,
                                                 int frames) {
    std::vector<size_t> order(run.frames.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
        return run.frames[a].objects.size() > run.frames[b].objects.size();
    });
    order.resize(std::min(order.size(), size_t(std::max(0, frames))));
    StagedFolder staged(dir);  // the gallery appears whole or not at all
    std::vector<GalleryEntry> entries;
    for (size_t e = 0; e < order.size(); ++e) {
        const FrameDetections& detections = run.frames[order[e]];
        if (detections.objects.empty()) continue;
        const Frame frame = dataset.LoadFrame(detections.frame_index, true);
        std::vector<PinholeCamera> cameras;
        for (const CameraView& view : frame.cameras) cameras.push_back(view.camera);
        std::vector<Proposal2D> proposals;
        std::map<int, int> per_camera;
        for (const DetectedObject& o : detections.objects) {
            proposals.push_back({o.camera_index, o.box2d, o.score_2d, o.detection_class});
            ++per_camera[o.camera_index];
        }
        std::vector<ObjectTrace> traces;
        detector.Observe(frame.points, cameras, proposals, nullptr, &traces,
                         DetectorContextOf(frame));
        std::vector<ViewObject> views;
        for (size_t i = 0; i < detections.objects.size(); ++i) {
            const DetectedObject& o = detections.objects[i];
            ViewObject view;
            view.camera = o.camera_index;
            view.box2d = o.box2d;
            view.predicted = o.detection.box;
            if (o.annotation_index >= 0 && size_t(o.annotation_index) < frame.annotations.size())
                view.truth = frame.annotations[o.annotation_index].box;
            view.trace = &traces[i];
            char caption[64];
            std::snprintf(caption, sizeof caption, "%s %.2f", o.detection_class.c_str(),
                          o.detection.score);
            view.caption = caption;
            views.push_back(view);
        }
        const int camera =
            std::max_element(per_camera.begin(), per_camera.end(),
                             [](const auto& a, const auto& b) { return a.second < b.second; })
                ->first;
        const cv::Mat image = cv::imread(frame.cameras[camera].image_path, cv::IMREAD_COLOR);
        cv::Mat camera_view = DrawCameraView(image, cameras, camera, frame.points, views);
        const double scale = 960.0 / std::max(camera_view.cols, camera_view.rows);
        cv::resize(camera_view, camera_view, cv::Size(), scale, scale, cv::INTER_AREA);
        BevStyle bev;
        bev.half_extent_m = 45.0;
        bev.size_px = 640;
        const cv::Mat bev_view = DrawBev(frame.points, cameras, views, bev);
        const std::string title = "frame " + frame.token + ": " +
                                  std::to_string(detections.objects.size()) + " boxes; camera " +
                                  frame.cameras[camera].name;
        entries.push_back(SaveGalleryEntry(staged.path(), "frame_" + std::to_string(e), title,
                                           camera_view, bev_view));
        if (e == 0) {
            WriteGalleryScene(staged.path(), frame, ViewerObjectsOf(frame, detector, detections),
                              title);
        }
    }
    WriteGalleryListing(staged.path(), entries);
    staged.Commit();
    return entries;
}

}  // namespace frustum3d
