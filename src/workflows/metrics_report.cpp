// The metrics JSON, the objects JSON and the paper's tables as text (declared in
// frustum3d/workflows/metrics_report.hpp; named apart from viz/report.cpp, the HTML report).

#include "frustum3d/workflows/metrics_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "frustum3d/io/config_json.hpp"
#include "frustum3d/io/json_values.hpp"

namespace frustum3d {
namespace {

using Json = nlohmann::ordered_json;

std::string Format(const char* format, double value) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, format, value);
    return buffer;
}

Json BoxJson(const Box3D& b) {
    return {{"x", b.center.x()}, {"y", b.center.y()}, {"z", b.center.z()}, {"w", b.w},
            {"l", b.l},          {"h", b.h},          {"yaw", b.yaw}};
}

}  // namespace

std::string ObjectsJson(const std::vector<const ObjectRecord*>& objects, const EvalResult& eval) {
    if (objects.size() != eval.detections.size()) {
        throw std::invalid_argument("ObjectsJson: objects and detections differ in count");
    }
    Json list = Json::array();
    for (size_t i = 0; i < objects.size(); ++i) {
        const ObjectRecord& o = *objects[i];
        const Detection& d = eval.detections[i];
        const ObjectTimes& t = d.times;
        list.push_back({
            {"frame_index", o.frame_index},
            {"sample_token", o.sample_token},
            {"scene", o.scene},
            {"camera", o.camera},
            {"annotation_token", o.annotation_token},
            {"class", o.detection_class},
            {"box2d", {o.box2d.x1, o.box2d.y1, o.box2d.x2, o.box2d.y2}},
            {"truth", BoxJson(o.gt_box)},
            {"predicted", BoxJson(d.box)},
            {"iou3d", JsonNumber(Iou3D(o.gt_box, d.box))},
            {"iou_bev", JsonNumber(BevIou(o.gt_box, d.box))},
            {"distance", o.gt_box.center.head<2>().norm()},
            {"frustum_points", o.observation.frustum_points},
            {"cluster_points", o.observation.cluster_points},
            {"chosen_cluster_points", d.cluster_points},
            {"heading_source", HeadingSourceName(d.heading_source)},
            {"fallback", d.fallback},
            {"empty", d.empty},
            {"right_cluster",
             eval.right_cluster[i] < 0 ? Json() : Json(eval.right_cluster[i] == 1)},
            {"score", d.score},
            {"times_ms",
             {{"frustum", t.frustum_ms},
              {"ground", t.ground_ms},
              {"segmentation", t.segmentation_ms},
              {"features", t.features_ms},
              {"regression", t.regression_ms}}},
        });
    }
    return Json{{"objects", list}}.dump(1);
}

namespace {

// The heading's axis beside the best constant axis on the same objects.
Json HeadingAxisJson(const HeadingAxisMetrics& h) {
    return Json{{"objects", h.objects},
                {"tolerance_rad", kHeadingAxisTolerance},
                {"share_right", JsonNumber(h.share_right)},
                {"constant_share", JsonNumber(h.constant_share)},
                {"constant_axis_rad", JsonNumber(h.constant_axis)}};
}

}  // namespace

std::string MetricsJson(const RunInfo& info, const EvalResult& eval, const Detector& detector) {
    const BoxMetrics& m = eval.metrics;
    Json j;
    j["dataset"] = info.dataset;
    j["dataroot"] = info.dataroot;
    if (!info.version.empty()) j["version"] = info.version;
    j["split"] = info.split;
    j["protocol"] = info.protocol;
    j["classes"] = info.classes;
    j["filters"] = info.filters;
    if (!info.model.empty()) j["model"] = info.model;
    j["instances"] = m.instances;
    j["fallbacks"] = {{"no_cluster", eval.fallbacks}, {"no_points", eval.empties}};
    j["cluster_choice"] = {{"right_possible", eval.right_cluster_possible},
                           {"right_chosen", eval.right_cluster_chosen},
                           {"right_share", JsonNumber(eval.right_cluster_possible > 0
                                                          ? double(eval.right_cluster_chosen) /
                                                                eval.right_cluster_possible
                                                          : std::nan(""))}};
    Json r2, mae;
    for (size_t t = 0; t < kBoxTargetNames.size(); ++t) {
        r2[kBoxTargetNames[t]] = JsonNumber(m.r2[t]);
        mae[kBoxTargetNames[t]] = JsonNumber(m.mae[t]);
    }
    r2["mean"] = JsonNumber(m.r2_mean);
    j["r2"] = r2;
    j["mae"] = mae;
    j["iou3d_mean"] = JsonNumber(m.iou3d_mean);
    j["iou_bev_mean"] = JsonNumber(m.iou_bev_mean);
    j["iou3d_ge_0.5"] = JsonNumber(m.iou3d_ge_05);
    j["iou3d_ge_0.7"] = JsonNumber(m.iou3d_ge_07);
    j["ate"] = JsonNumber(m.ate);
    j["ate_median"] = JsonNumber(m.ate_median);
    j["ase"] = JsonNumber(m.ase);
    j["aoe"] = JsonNumber(m.aoe);
    j["aoe_mod_pi"] = JsonNumber(m.aoe_mod_pi);
    j["heading_axis"] = HeadingAxisJson(m.heading);
    j["timing_ms"] = {
        {"frustum", eval.frustum.mean},
        {"ground", eval.ground.mean},
        {"segmentation", eval.segmentation.mean},
        {"features", eval.features.mean},
        {"regression", eval.regression.mean},
        {"total_per_object", eval.total.mean},
        {"total_per_frame", eval.ground_fit_per_frame_ms + eval.projection_per_frame_ms},
        {"ground_fit_per_frame", eval.ground_fit_per_frame_ms},
        {"projection_per_frame", eval.projection_per_frame_ms}};
    j["timing_ms_std"] = {
        {"frustum", eval.frustum.std},           {"ground", eval.ground.std},
        {"segmentation", eval.segmentation.std}, {"features", eval.features.std},
        {"regression", eval.regression.std},     {"total_per_object", eval.total.std}};
    auto group_json = [](const MetricsGroup& g) {
        return Json{{"instances", g.metrics.instances},
                    {"iou3d_mean", JsonNumber(g.metrics.iou3d_mean)},
                    {"iou_bev_mean", JsonNumber(g.metrics.iou_bev_mean)},
                    {"iou3d_ge_0.5", JsonNumber(g.metrics.iou3d_ge_05)},
                    {"ate", JsonNumber(g.metrics.ate)},
                    {"ate_median", JsonNumber(g.metrics.ate_median)},
                    {"aoe", JsonNumber(g.metrics.aoe)},
                    {"heading_axis", HeadingAxisJson(g.metrics.heading)},
                    {"fallbacks", g.fallbacks}};
    };
    Json by_distance = Json::object(), by_camera = Json::object();
    for (const MetricsGroup& g : eval.by_distance) by_distance[g.name] = group_json(g);
    for (const MetricsGroup& g : eval.by_camera) by_camera[g.name] = group_json(g);
    j["by_distance_m"] = by_distance;
    j["by_camera"] = by_camera;
    j["within_50m"] = group_json(eval.within_50m);
    j["dense"] = group_json(eval.dense);
    j["dense"]["min_cluster_points"] = kDenseClusterPoints;
    j["config"] = nlohmann::json::parse(DetectorConfigJson(detector.config()));
    Json learners = Json::array();
    for (const auto& [name, model] : TrainedModels(detector)) {
        const std::vector<std::string> targets = RegressionTargetNames(model->config().regression);
        for (size_t t = 0; t < model->regressor().learners().size(); ++t) {
            const Learner& learner = *model->regressor().learners()[t];
            Json entry = {{"target", targets[t]},
                          {"learner", learner.Kind()},
                          {"settings", learner.UsedSettings()}};
            if (!name.empty()) entry["class"] = name;
            learners.push_back(entry);
        }
    }
    j["learners"] = learners;
    Json skipped = Json::object();
    for (const SkippedClass& c : detector.skipped()) skipped[c.detection_class] = c.objects;
    j["skipped_classes"] = skipped;
    return j.dump(2) + "\n";
}

std::string BreakdownTable(const EvalResult& eval) {
    std::string out =
        "By distance band [m] and camera: 3D IoU, BEV IoU, centre error (mean, median), AOE, and\n"
        "the share of axes within 0.3 rad (mod pi) beside the best constant axis' share\n";
    out +=
        "group            objects  IoU3D IoUBEV  ATE[m] median  AOE[rad] axis%  const% "
        "fallbacks\n";
    auto row = [&out](const MetricsGroup& g) {
        char line[192];
        const HeadingAxisMetrics& h = g.metrics.heading;
        std::snprintf(line, sizeof line,
                      "%-16s %7d %6.3f %6.3f %7.2f %6.2f %8.3f %5.1f %6.1f %9d\n", g.name.c_str(),
                      g.metrics.instances, g.metrics.iou3d_mean, g.metrics.iou_bev_mean,
                      g.metrics.ate, g.metrics.ate_median, g.metrics.aoe, 100.0 * h.share_right,
                      100.0 * h.constant_share, g.fallbacks);
        out += line;
    };
    for (const MetricsGroup& g : eval.by_distance) row(g);
    row(eval.within_50m);
    row(eval.dense);
    for (const MetricsGroup& g : eval.by_camera) row(g);
    return out;
}

std::string LearnerTable(const Detector& detector) {
    std::string out = "Learners (settings each target's fit used)\n";
    for (const auto& [class_name, model] : TrainedModels(detector)) {
        if (!class_name.empty()) out += "class " + class_name + ":\n";
        const std::vector<std::string> targets = RegressionTargetNames(model->config().regression);
        for (size_t t = 0; t < model->regressor().learners().size(); ++t) {
            const Learner& learner = *model->regressor().learners()[t];
            out += "  " + targets[t] +
                   std::string(9 - std::min<size_t>(8, targets[t].size()), ' ') + learner.Kind();
            for (const auto& [name, value] : learner.UsedSettings()) {
                out += " " + name + Format("=%.4g", value);
            }
            out += "\n";
        }
    }
    for (const SkippedClass& c : detector.skipped()) {
        out += "class " + c.detection_class + ": skipped, " + std::to_string(c.objects) +
               " training objects (< " + std::to_string(detector.config().min_class_objects) +
               ")\n";
    }
    return out;
}

std::string Table1(const std::vector<std::pair<std::string, const EvalResult*>>& rows) {
    std::string out = "Table 1: R^2 per target (the paper's \"accuracy\") and mean IoU\n";
    out +=
        "set      objects      x      y      z      w      l      h    yaw   mean  IoU3D  IoUBEV\n";
    for (const auto& [name, eval] : rows) {
        const BoxMetrics& m = eval->metrics;
        char line[256];
        std::snprintf(line, sizeof line, "%-8s %7d", name.c_str(), m.instances);
        out += line;
        for (double v : m.r2) out += Format(" %6.3f", v);
        out += Format(" %6.3f", m.r2_mean) + Format(" %6.3f", m.iou3d_mean) +
               Format(" %7.3f", m.iou_bev_mean) + "\n";
    }
    out += "\nHonest extras: IoU shares, nuScenes-style errors (wrapped heading), MAE\n";
    out +=
        "set      IoU>=0.5 IoU>=0.7  ATE[m]   ASE  AOE[rad] AOE%pi   MAE x    y    z    w    l    "
        "h  yaw\n";
    for (const auto& [name, eval] : rows) {
        const BoxMetrics& m = eval->metrics;
        char line[256];
        std::snprintf(line, sizeof line, "%-8s %8.3f %8.3f %7.3f %5.3f %8.3f %6.3f  ", name.c_str(),
                      m.iou3d_ge_05, m.iou3d_ge_07, m.ate, m.ase, m.aoe, m.aoe_mod_pi);
        out += line;
        for (double v : m.mae) out += Format(" %4.2f", v);
        out += "\n";
    }
    out +=
        "\nHeading axis within 0.3 rad (mod pi) against the best constant axis on the same "
        "objects\n";
    out += "set      objects  axis%  const%   dense objects  axis%  const%\n";
    for (const auto& [name, eval] : rows) {
        const HeadingAxisMetrics& h = eval->metrics.heading;
        const HeadingAxisMetrics& d = eval->dense.metrics.heading;
        out += name + std::string(8 - std::min<size_t>(8, name.size()), ' ') +
               Format(" %7.0f", h.objects) + Format(" %6.1f", 100.0 * h.share_right) +
               Format(" %7.1f", 100.0 * h.constant_share) + Format(" %15.0f", d.objects) +
               Format(" %6.1f", 100.0 * d.share_right) +
               Format(" %7.1f", 100.0 * d.constant_share) + "\n";
    }
    return out;
}

std::string Table2(const std::vector<const ObjectRecord*>& train, const TrainTimes& train_times,
                   const EvalResult& test) {
    double frustum = 0, ground = 0, segmentation = 0, features = 0;
    for (const ObjectRecord* r : train) {
        frustum += r->observation.times.frustum_ms;
        ground += r->observation.times.ground_ms;
        segmentation += r->observation.times.segmentation_ms;
        features += r->observation.times.features_ms;
    }
    std::string out = "Table 2: time per module (training over " + std::to_string(train.size()) +
                      " objects [s]; inference per object [ms])\n";
    out += "module          train [s]   inference [ms]\n";
    auto row = [&](const char* name, double train_s, const TimeSummary& inference) {
        char line[128];
        std::snprintf(line, sizeof line, "%-14s %10.3f   %7.3f +- %.3f\n", name, train_s,
                      inference.mean, inference.std);
        out += line;
    };
    row("frustum", frustum / 1000, test.frustum);
    row("ground", ground / 1000, test.ground);
    row("dbscan", segmentation / 1000, test.segmentation);
    row("features", features / 1000 + train_times.features_fit_s, test.features);
    row("svr", train_times.regression_fit_s, test.regression);
    row("total", (frustum + ground + segmentation + features) / 1000 + train_times.total_s,
        test.total);
    out += Format("per frame: ground plane fit %.3f ms", test.ground_fit_per_frame_ms) +
           Format(", camera projections %.3f ms\n", test.projection_per_frame_ms);
    return out;
}

}  // namespace frustum3d
