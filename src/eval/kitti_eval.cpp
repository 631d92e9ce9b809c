#include "frustum3d/eval/kitti_eval.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "frustum3d/core/geometry/transform.hpp"
#include "frustum3d/io/json_values.hpp"

namespace frustum3d {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool EqualsNoCase(std::string_view a, std::string_view b) {
    return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
               const auto lower = [](char c) { return c >= 'A' && c <= 'Z' ? char(c + 32) : c; };
               return lower(x) == lower(y);
           });
}

bool IsDontCare(const KittiLabel& label) { return EqualsNoCase(label.type, "DontCare"); }

// ---------------------------------------------------------------------------- config checks

void CheckConfig(const KittiEvalConfig& config) {
    if (config.classes.empty()) throw std::invalid_argument("EvaluateKitti: no class to evaluate");
    for (size_t c = 0; c < config.classes.size(); ++c) {
        const KittiEvalClass& cls = config.classes[c];
        if (cls.name.empty() || EqualsNoCase(cls.name, "DontCare")) {
            throw std::invalid_argument("EvaluateKitti: class name '" + cls.name +
                                        "' is empty or DontCare");
        }
        for (size_t d = 0; d < c; ++d) {
            if (EqualsNoCase(config.classes[d].name, cls.name)) {
                throw std::invalid_argument("EvaluateKitti: class '" + cls.name +
                                            "' is given twice");
            }
        }
        for (double overlap : cls.min_overlap) {
            if (!(overlap >= 0.0 && overlap <= 1.0)) {
                throw std::invalid_argument("EvaluateKitti: class '" + cls.name +
                                            "' has a minimum overlap outside [0, 1]");
            }
        }
    }
    for (int d = 0; d < 3; ++d) {
        if (!std::isfinite(config.min_height[size_t(d)]) ||
            !std::isfinite(config.max_truncation[size_t(d)])) {
            throw std::invalid_argument("EvaluateKitti: difficulty limits must be finite");
        }
    }
}

void CheckLabel(const KittiLabel& label, size_t frame, size_t index, bool detection) {
    const std::string where = std::string("EvaluateKitti: frame ") + std::to_string(frame) +
                              (detection ? " detection " : " ground truth ") +
                              std::to_string(index);
    if (detection && !label.score) throw std::invalid_argument(where + " has no score");
    if (!KittiLabelIsFinite(label)) throw std::invalid_argument(where + " has a non-finite value");
}

// -------------------------------------------------------------------------------- overlaps

// Overlaps of one frame for one metric: value(det, gt), row-major by detection.
struct OverlapMatrix {
    size_t num_gt = 0;
    std::vector<double> values;
    double operator()(size_t det, size_t gt) const { return values[det * num_gt + gt]; }
};

OverlapMatrix ComputeOverlaps(const std::vector<KittiLabel>& gt, const std::vector<KittiLabel>& det,
                              int metric) {
    OverlapMatrix m;
    m.num_gt = gt.size();
    m.values.assign(det.size() * gt.size(), 0.0);
    // Converted once: the box overlaps below are the expensive part of the evaluation.
    std::vector<Box3D> gt_boxes, det_boxes;
    if (metric != 0) {
        for (const auto& g : gt) gt_boxes.push_back(KittiLabelToCameraBox(g));
        for (const auto& d : det) det_boxes.push_back(KittiLabelToCameraBox(d));
    }
    for (size_t j = 0; j < det.size(); ++j) {
        for (size_t i = 0; i < gt.size(); ++i) {
            if (IsDontCare(gt[i])) continue;  // a region, never matched as an object
            double& value = m.values[j * gt.size() + i];
            if (metric == 0) {
                value = KittiImageOverlap(det[j].bbox, gt[i].bbox);
            } else {
                const Box3D& a = det_boxes[j];
                const Box3D& b = gt_boxes[i];
                if (!(a.w > 0.0 && a.l > 0.0 && b.w > 0.0 && b.l > 0.0)) continue;
                if (metric == 1) {
                    value = BevIou(a, b);
                } else if (a.h > 0.0 && b.h > 0.0) {
                    value = Iou3D(a, b);
                }
            }
        }
    }
    return m;
}

// ------------------------------------------------------------------------------ clean data

// The devkit's cleanData for one frame, class and difficulty: 0 valid, 1 ignored, -1 not
// evaluated.
struct FrameStates {
    std::vector<int> gt;
    std::vector<int> det;
    int num_valid_gt = 0;
};

FrameStates CleanFrame(const std::vector<KittiLabel>& gt, const std::vector<KittiLabel>& det,
                       const KittiEvalClass& cls, int difficulty, const KittiEvalConfig& config) {
    const size_t d = size_t(difficulty);
    FrameStates s;
    s.gt.reserve(gt.size());
    for (const KittiLabel& g : gt) {
        int valid_class = -1;
        if (EqualsNoCase(g.type, cls.name)) {
            valid_class = 1;
        } else if (std::any_of(cls.neighbours.begin(), cls.neighbours.end(),
                               [&](const std::string& n) { return EqualsNoCase(g.type, n); })) {
            valid_class = 0;
        }
        const double height = g.bbox.y2 - g.bbox.y1;
        const bool ignore = g.occlusion > config.max_occlusion[d] ||
                            g.truncation > config.max_truncation[d] ||
                            height <= config.min_height[d];
        if (valid_class == 1 && !ignore) {
            s.gt.push_back(0);
            ++s.num_valid_gt;
        } else if (valid_class == 0 || valid_class == 1) {
            s.gt.push_back(1);
        } else {
            s.gt.push_back(-1);
        }
    }
    s.det.reserve(det.size());
    for (const KittiLabel& x : det) {
        // The height test comes first, for every class: a low detection of another class is
        // "ignored" (1), not "other class" (-1), so it can still absorb a ground-truth box in
        // computeStatistics. The devkit truncates the height to an integer; for a non-negative
        // height, int(h) < m and h < m agree for an integer m, and the minimum heights are
        // integers by default.
        const double height = std::abs(x.bbox.y1 - x.bbox.y2);
        if (height < config.min_height[d]) {
            s.det.push_back(1);
        } else if (EqualsNoCase(x.type, cls.name)) {
            s.det.push_back(0);
        } else {
            s.det.push_back(-1);
        }
    }
    return s;
}

// ------------------------------------------------------------------------ compute statistics

// What one frame is reduced to for one class, difficulty and metric.
struct FrameTask {
    const std::vector<KittiLabel>* gt = nullptr;
    const std::vector<KittiLabel>* det = nullptr;
    FrameStates states;
    // For every gt, the detections it may match (not of another class, overlap > min_overlap),
    // in detection order: every branch of the devkit's candidate search needs both.
    std::vector<std::vector<std::pair<int, double>>> candidates;
    // Whether a detection covers a DontCare region (bbox metric only).
    std::vector<char> in_dontcare;
};

struct FrameStats {
    int tp = 0, fp = 0, fn = 0;
    double similarity = -1.0;       // -1: neither TP nor FP (left out of the sum)
    std::vector<double> tp_scores;  // first pass: the scores of true positives
};

// The devkit's NO_DETECTION: a score that no real detection reaches.
constexpr double kNoDetection = -10000000.0;

// computeStatistics. First pass (!compute_fp): each gt takes its highest-scoring candidate and the
// scores of true positives are collected. Second pass (compute_fp) at a score threshold: each gt
// takes its most-overlapping valid candidate, falling back on an ignored (low) one.
FrameStats ComputeStatistics(const FrameTask& task, bool compute_fp, double threshold,
                             bool compute_aos) {
    const std::vector<KittiLabel>& gt = *task.gt;
    const std::vector<KittiLabel>& det = *task.det;
    const std::vector<int>& gt_state = task.states.gt;
    const std::vector<int>& det_state = task.states.det;
    FrameStats stats;
    std::vector<char> assigned(det.size(), 0);
    std::vector<char> below(det.size(), 0);
    if (compute_fp) {
        for (size_t j = 0; j < det.size(); ++j) below[j] = *det[j].score < threshold;
    }
    double similarity_sum = 0.0;
    for (size_t i = 0; i < gt.size(); ++i) {
        if (gt_state[i] == -1) continue;
        int det_idx = -1;
        double valid_detection = kNoDetection;
        double max_overlap = 0.0;
        bool assigned_ignored_det = false;
        for (const auto& [j, overlap] : task.candidates[i]) {
            if (assigned[size_t(j)] || below[size_t(j)]) continue;
            const double score = *det[size_t(j)].score;
            if (!compute_fp) {
                if (score > valid_detection) {
                    det_idx = j;
                    valid_detection = score;
                }
            } else if ((overlap > max_overlap || assigned_ignored_det) &&
                       det_state[size_t(j)] == 0) {
                max_overlap = overlap;
                det_idx = j;
                valid_detection = 1.0;
                assigned_ignored_det = false;
            } else if (valid_detection == kNoDetection && det_state[size_t(j)] == 1) {
                det_idx = j;
                valid_detection = 1.0;
                assigned_ignored_det = true;
            }
        }
        if (valid_detection == kNoDetection) {
            if (gt_state[i] == 0) ++stats.fn;
        } else if (gt_state[i] == 1 || det_state[size_t(det_idx)] == 1) {
            // An ignored gt or an ignored detection: the pair is neither TP nor FP.
            assigned[size_t(det_idx)] = 1;
        } else {
            ++stats.tp;
            stats.tp_scores.push_back(*det[size_t(det_idx)].score);
            if (compute_aos) {
                similarity_sum += (1.0 + std::cos(gt[i].alpha - det[size_t(det_idx)].alpha)) / 2.0;
            }
            assigned[size_t(det_idx)] = 1;
        }
    }
    if (compute_fp) {
        // Unassigned valid detections above the threshold are false positives, except those on
        // a DontCare region (the devkit's "stuff area": FP minus nstuff).
        for (size_t j = 0; j < det.size(); ++j) {
            if (assigned[j] || det_state[j] != 0 || below[j]) continue;
            if (!task.in_dontcare.empty() && task.in_dontcare[j]) continue;
            ++stats.fp;
        }
        // False positives have similarity 0; a frame with neither TP nor FP is left out.
        if (compute_aos && (stats.tp > 0 || stats.fp > 0)) stats.similarity = similarity_sum;
    }
    return stats;
}

// getThresholds: from the true positives' scores (descending), the scores nearest to recall
// 0, 1/40, ..., 1 (counting the n-th score as recall n / num_gt). A score is skipped when the next
// one's recall is nearer the current sample than its own; the last score is always kept.
std::vector<double> GetThresholds(std::vector<double> scores, int num_gt) {
    std::sort(scores.begin(), scores.end(), std::greater<double>());
    std::vector<double> thresholds;
    double current_recall = 0.0;
    const double n = double(num_gt);
    for (size_t i = 0; i < scores.size(); ++i) {
        const bool last = i + 1 == scores.size();
        const double l_recall = double(i + 1) / n;
        const double r_recall = last ? l_recall : double(i + 2) / n;
        if (!last && (r_recall - current_recall) < (current_recall - l_recall)) continue;
        thresholds.push_back(scores[i]);
        current_recall += 1.0 / (kKittiSamplePoints - 1.0);
    }
    // At most one threshold per true positive and per recall sample (TP <= num_gt).
    if (thresholds.size() > size_t(kKittiSamplePoints)) {
        throw std::logic_error("KITTI evaluation: more than 41 score thresholds");
    }
    return thresholds;
}

// max over i .. end, the devkit's interpolation of precision and AOS.
void MaxOverLater(std::vector<double>* values) {
    for (size_t i = values->size(); i-- > 1;) {
        (*values)[i - 1] = std::max((*values)[i - 1], (*values)[i]);
    }
}

double ApR11(const std::vector<double>& precision) {
    double sum = 0.0;
    for (size_t i = 0; i < precision.size(); i += 4) sum += precision[i];
    return sum / 11.0 * 100.0;
}

double ApR40(const std::vector<double>& precision) {
    double sum = 0.0;
    for (size_t i = 1; i < precision.size(); ++i) sum += precision[i];
    return sum / 40.0 * 100.0;
}

// eval_class for one class, difficulty and metric (0 bbox, 1 BEV, 2 3D). With compute_aos (bbox
// only) the orientation curve comes with it.
void EvaluateClass(const std::vector<std::vector<KittiLabel>>& gt,
                   const std::vector<std::vector<KittiLabel>>& det,
                   const std::vector<OverlapMatrix>& overlaps, const KittiEvalClass& cls,
                   int difficulty, int metric, bool compute_aos, const KittiEvalConfig& config,
                   KittiPrCurve* curve, KittiPrCurve* aos_curve) {
    const double min_overlap = cls.min_overlap[size_t(metric)];
    std::vector<FrameTask> tasks(gt.size());
    int num_gt = 0;
    std::vector<double> tp_scores;
    for (size_t f = 0; f < gt.size(); ++f) {
        FrameTask& task = tasks[f];
        task.gt = &gt[f];
        task.det = &det[f];
        task.states = CleanFrame(gt[f], det[f], cls, difficulty, config);
        num_gt += task.states.num_valid_gt;
        task.candidates.resize(gt[f].size());
        for (size_t i = 0; i < gt[f].size(); ++i) {
            if (task.states.gt[i] == -1) continue;
            for (size_t j = 0; j < det[f].size(); ++j) {
                if (task.states.det[j] == -1) continue;
                const double overlap = overlaps[f](j, i);
                if (overlap > min_overlap) task.candidates[i].push_back({int(j), overlap});
            }
        }
        if (metric == 0) {
            // Only the bbox metric: the BEV / 3D overlap with a DontCare label (no 3D box: sizes
            // -1, location -1000) is 0 in the devkit, which its Python port makes explicit.
            task.in_dontcare.assign(det[f].size(), 0);
            for (const KittiLabel& region : gt[f]) {
                if (!IsDontCare(region)) continue;
                for (size_t j = 0; j < det[f].size(); ++j) {
                    if (KittiImageOverlap(det[f][j].bbox, region.bbox, true) > min_overlap) {
                        task.in_dontcare[j] = 1;
                    }
                }
            }
        }
        const FrameStats first = ComputeStatistics(task, false, 0.0, false);
        tp_scores.insert(tp_scores.end(), first.tp_scores.begin(), first.tp_scores.end());
    }

    curve->num_gt = num_gt;
    curve->thresholds = GetThresholds(std::move(tp_scores), num_gt);
    const size_t n = curve->thresholds.size();
    curve->tp.assign(n, 0);
    curve->fp.assign(n, 0);
    curve->fn.assign(n, 0);
    std::vector<double> similarity(n, 0.0);
    for (const FrameTask& task : tasks) {
        for (size_t t = 0; t < n; ++t) {
            const FrameStats s = ComputeStatistics(task, true, curve->thresholds[t], compute_aos);
            curve->tp[t] += s.tp;
            curve->fp[t] += s.fp;
            curve->fn[t] += s.fn;
            if (s.similarity != -1.0) similarity[t] += s.similarity;
        }
    }
    curve->recall.assign(n, 0.0);
    curve->precision.assign(kKittiSamplePoints, 0.0);
    std::vector<double> aos(kKittiSamplePoints, 0.0);
    for (size_t t = 0; t < n; ++t) {
        const int positives = curve->tp[t] + curve->fp[t];
        const int relevant = curve->tp[t] + curve->fn[t];
        curve->recall[t] = relevant > 0 ? double(curve->tp[t]) / relevant : 0.0;
        // The devkit divides 0 by 0 here when every detection above a threshold ends up on an
        // ignored box (NaN); no positive is no precision.
        curve->precision[t] = positives > 0 ? double(curve->tp[t]) / positives : 0.0;
        aos[t] = positives > 0 ? similarity[t] / positives : 0.0;
    }
    MaxOverLater(&curve->precision);
    if (compute_aos) {
        MaxOverLater(&aos);
        *aos_curve = *curve;
        aos_curve->precision = std::move(aos);
    }
}

std::string FormatAp(double value, int decimals) {
    if (!std::isfinite(value)) return "n/a";
    char buffer[64];
    std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
    return buffer;
}

}  // namespace

// ----------------------------------------------------------------------------------- config

KittiEvalConfig KittiEvalConfig::Loose() {
    KittiEvalConfig config;
    config.classes[0].min_overlap = {0.7, 0.5, 0.5};
    config.classes[1].min_overlap = {0.5, 0.25, 0.25};
    config.classes[2].min_overlap = {0.5, 0.25, 0.25};
    return config;
}

double KittiEvalResult::Ap(std::string_view class_name, KittiMetric metric,
                           KittiDifficulty difficulty, KittiInterpolation interpolation) const {
    if (difficulty == KittiDifficulty::kNone) {
        throw std::invalid_argument("KittiEvalResult::Ap: difficulty kNone has no AP");
    }
    for (const KittiClassResult& cls : classes) {
        if (!EqualsNoCase(cls.spec.name, class_name)) continue;
        const auto& table = interpolation == KittiInterpolation::kR11 ? cls.ap_r11 : cls.ap_r40;
        return table[size_t(metric)][size_t(difficulty)];
    }
    throw std::invalid_argument("KittiEvalResult::Ap: class '" + std::string(class_name) +
                                "' was not evaluated");
}

// --------------------------------------------------------------------------------- geometry

Box3D KittiLabelToCameraBox(const KittiLabel& label) {
    // The heading (cos ry, 0, -sin ry)_cam maps to (-sin ry, -cos ry, 0), i.e. yaw -ry - pi/2.
    Box3D box;
    box.center = Eigen::Vector3d(label.location.z(), -label.location.x(),
                                 -label.location.y() + 0.5 * label.h);
    box.w = label.w;
    box.l = label.l;
    box.h = label.h;
    box.yaw = WrapAngle(-label.rotation_y - 0.5 * std::numbers::pi);
    return box;
}

double KittiBevIou(const KittiLabel& a, const KittiLabel& b) {
    if (!(a.w > 0.0 && a.l > 0.0 && b.w > 0.0 && b.l > 0.0)) return 0.0;
    return BevIou(KittiLabelToCameraBox(a), KittiLabelToCameraBox(b));
}

double Kitti3dIou(const KittiLabel& a, const KittiLabel& b) {
    if (!(a.w > 0.0 && a.l > 0.0 && a.h > 0.0 && b.w > 0.0 && b.l > 0.0 && b.h > 0.0)) return 0.0;
    return Iou3D(KittiLabelToCameraBox(a), KittiLabelToCameraBox(b));
}

double KittiImageOverlap(const Box2D& a, const Box2D& b, bool by_first_area) {
    const double w = std::min(a.x2, b.x2) - std::max(a.x1, b.x1);
    const double h = std::min(a.y2, b.y2) - std::max(a.y1, b.y1);
    if (!(w > 0.0 && h > 0.0)) return 0.0;
    const double inter = w * h;
    const double area_a = (a.x2 - a.x1) * (a.y2 - a.y1);
    const double area_b = (b.x2 - b.x1) * (b.y2 - b.y1);
    return by_first_area ? inter / area_a : inter / (area_a + area_b - inter);
}

// ------------------------------------------------------------------------------- evaluation

KittiEvalResult EvaluateKitti(const std::vector<std::vector<KittiLabel>>& gt,
                              const std::vector<std::vector<KittiLabel>>& detections,
                              const KittiEvalConfig& config) {
    CheckConfig(config);
    if (gt.size() != detections.size()) {
        throw std::invalid_argument(std::string("EvaluateKitti: ") + std::to_string(gt.size()) +
                                    " ground-truth frames but " +
                                    std::to_string(detections.size()) + " detection frames");
    }
    KittiEvalResult result;
    result.num_frames = int(gt.size());
    for (size_t f = 0; f < gt.size(); ++f) {
        for (size_t i = 0; i < gt[f].size(); ++i) CheckLabel(gt[f][i], f, i, false);
        for (size_t j = 0; j < detections[f].size(); ++j) {
            CheckLabel(detections[f][j], f, j, true);
            // The devkit's loadDetections: one alpha of -10 turns AOS off for the whole result.
            if (detections[f][j].alpha == -10.0) result.aos_computed = false;
        }
    }

    std::array<std::vector<OverlapMatrix>, 3> overlaps;
    for (int metric = 0; metric < 3; ++metric) {
        overlaps[size_t(metric)].reserve(gt.size());
        for (size_t f = 0; f < gt.size(); ++f) {
            overlaps[size_t(metric)].push_back(ComputeOverlaps(gt[f], detections[f], metric));
        }
    }

    for (const KittiEvalClass& cls : config.classes) {
        KittiClassResult out;
        out.spec = cls;
        for (int d = 0; d < 3; ++d) {
            const size_t di = size_t(d);
            for (int metric = 0; metric < 3; ++metric) {
                const bool with_aos = metric == 0 && result.aos_computed;
                EvaluateClass(gt, detections, overlaps[size_t(metric)], cls, d, metric, with_aos,
                              config, &out.curves[size_t(metric)][di], &out.curves[3][di]);
            }
            out.num_gt[di] = out.curves[0][di].num_gt;
            for (int metric = 0; metric < kKittiNumMetrics; ++metric) {
                const KittiPrCurve& curve = out.curves[size_t(metric)][di];
                const bool defined = out.num_gt[di] > 0 && (metric != 3 || result.aos_computed);
                out.ap_r11[size_t(metric)][di] = defined ? ApR11(curve.precision) : kNaN;
                out.ap_r40[size_t(metric)][di] = defined ? ApR40(curve.precision) : kNaN;
            }
        }
        result.classes.push_back(std::move(out));
    }
    return result;
}

// ---------------------------------------------------------------------------------- reports

std::string KittiEvalJson(const KittiEvalResult& result) {
    using Json = nlohmann::ordered_json;
    Json classes = Json::object();
    for (const KittiClassResult& cls : result.classes) {
        Json overlap = Json::object(), num_gt = Json::object();
        for (size_t m = 0; m < 3; ++m) overlap[kKittiMetricNames[m]] = cls.spec.min_overlap[m];
        for (size_t d = 0; d < 3; ++d) num_gt[kKittiDifficultyNames[d]] = cls.num_gt[d];
        classes[cls.spec.name] = {{"min_overlap", overlap}, {"num_gt", num_gt}};
    }
    Json json = {
        {"frames", result.num_frames}, {"aos_computed", result.aos_computed}, {"classes", classes}};
    for (const auto interpolation : {KittiInterpolation::kR11, KittiInterpolation::kR40}) {
        const bool r11 = interpolation == KittiInterpolation::kR11;
        Json section = Json::object();
        for (const KittiClassResult& cls : result.classes) {
            const auto& table = r11 ? cls.ap_r11 : cls.ap_r40;
            Json metrics = Json::object();
            for (size_t m = 0; m < size_t(kKittiNumMetrics); ++m) {
                Json difficulties = Json::object();
                for (size_t d = 0; d < 3; ++d) {
                    difficulties[kKittiDifficultyNames[d]] = JsonNumber(table[m][d]);
                }
                metrics[kKittiMetricNames[m]] = difficulties;
            }
            section[cls.spec.name] = metrics;
        }
        json[r11 ? "R11" : "R40"] = section;
    }
    return json.dump();
}

std::string FormatKittiEvalTable(const KittiEvalResult& result) {
    static constexpr const char* kLabels[4] = {"bbox AP:", "bev  AP:", "3d   AP:", "aos  AP:"};
    std::string out;
    for (const KittiClassResult& cls : result.classes) {
        char overlaps[64];
        std::snprintf(overlaps, sizeof(overlaps), "%.2f, %.2f, %.2f:", cls.spec.min_overlap[0],
                      cls.spec.min_overlap[1], cls.spec.min_overlap[2]);
        for (const bool r11 : {true, false}) {
            out += cls.spec.name + (r11 ? " AP@" : " AP_R40@") + overlaps + "\n";
            const auto& table = r11 ? cls.ap_r11 : cls.ap_r40;
            for (size_t m = 0; m < size_t(kKittiNumMetrics); ++m) {
                if (m == 3 && !result.aos_computed) continue;
                const int decimals = m == 3 ? 2 : 4;  // as the devkit's summary prints them
                out += kLabels[m];
                for (size_t d = 0; d < 3; ++d) {
                    if (d > 0) out += ", ";
                    out += FormatAp(table[m][d], decimals);
                }
                out += "\n";
            }
        }
        out += cls.spec.name + " valid ground truth: ";
        for (size_t d = 0; d < 3; ++d) {
            if (d > 0) out += ", ";
            out += std::string(kKittiDifficultyNames[d]) + " " + std::to_string(cls.num_gt[d]);
        }
        if (std::any_of(cls.num_gt.begin(), cls.num_gt.end(),
                        [](int n) { return n > 0 && n < kKittiSamplePoints; })) {
            out +=
                " (fewer than 41 objects: the devkit's recall samples are not all reached, so "
                "AP stays below 100 even for perfect detections)";
        }
        out += "\n";
    }
    return out;
}

}  // namespace frustum3d
