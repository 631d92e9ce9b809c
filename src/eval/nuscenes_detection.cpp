// The nuScenes detection evaluation (nuscenes-devkit eval/detection), re-implemented. Where the
// devkit leaves the arithmetic to numpy, the helpers below repeat numpy's order of operations
// (pairwise sums, np.interp, np.linspace), so that results agree to the last bit or nearly.

#include "frustum3d/eval/nuscenes_detection.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

#include "frustum3d/core/base/timer.hpp"
#include "frustum3d/core/detector/detection_classes.hpp"
#include "frustum3d/io/json_values.hpp"

namespace frustum3d {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---------------------------------------------------------------------------------------------
// numpy arithmetic.

/// numpy's pairwise summation of a contiguous float64 array (add.reduce): 8 accumulators up to
/// 128 values, halves above.
double PairwiseSum(const double* a, size_t n) {
    if (n < 8) {
        double sum = 0.0;
        for (size_t i = 0; i < n; ++i) sum += a[i];
        return sum;
    }
    if (n <= 128) {
        double r[8];
        for (size_t j = 0; j < 8; ++j) r[j] = a[j];
        size_t i = 8;
        for (; i < n - n % 8; i += 8) {
            for (size_t j = 0; j < 8; ++j) r[j] += a[i + j];
        }
        double sum = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        for (; i < n; ++i) sum += a[i];
        return sum;
    }
    size_t half = n / 2;
    half -= half % 8;
    return PairwiseSum(a, half) + PairwiseSum(a + half, n - half);
}

/// np.sum: the identity 0 plus the pairwise sum.
double NpSum(const double* a, size_t n) { return 0.0 + PairwiseSum(a, n); }

/// np.mean (NaN for an empty range, as numpy).
double NpMean(const double* a, size_t n) { return NpSum(a, n) / double(n); }

double NpMean(const std::vector<double>& values) { return NpMean(values.data(), values.size()); }

/// np.nanmean: NaN read as 0 in the sum and not counted.
double NpNanMean(const std::vector<double>& values) {
    std::vector<double> zeroed(values);
    size_t count = 0;
    for (double& v : zeroed) {
        if (std::isnan(v)) {
            v = 0.0;
        } else {
            ++count;
        }
    }
    return NpSum(zeroed.data(), zeroed.size()) / double(count);
}

/// np.interp(x, xp, fp, left, right) for non-decreasing xp: for x in [xp[j], xp[j+1]) with j the
/// last such index, the line through (xp[j], fp[j]) and (xp[j+1], fp[j+1]); fp[j] where x equals
/// xp[j] or j is the last point; `left` below xp[0], `right` above the last.
std::vector<double> NpInterp(const std::vector<double>& x, const std::vector<double>& xp,
                             const std::vector<double>& fp, double left, double right) {
    std::vector<double> out(x.size());
    const size_t n = xp.size();
    for (size_t i = 0; i < x.size(); ++i) {
        const double v = x[i];
        if (std::isnan(v)) {
            out[i] = v;
        } else if (v > xp[n - 1]) {
            out[i] = right;
        } else if (v < xp[0]) {
            out[i] = left;
        } else {
            const size_t j = size_t(std::upper_bound(xp.begin(), xp.end(), v) - xp.begin()) - 1;
            if (j == n - 1 || xp[j] == v) {
                out[i] = fp[j];
            } else {
                const double slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j]);
                double y = slope * (v - xp[j]) + fp[j];
                if (std::isnan(y)) {
                    y = slope * (v - xp[j + 1]) + fp[j + 1];
                    if (std::isnan(y) && fp[j] == fp[j + 1]) y = fp[j];
                }
                out[i] = y;
            }
        }
    }
    return out;
}

/// np.linspace(0, 1, 101): i * 0.01 with the end point exactly 1.
std::vector<double> RecallPoints() {
    std::vector<double> points(kNuScenesCurvePoints);
    const double step = 1.0 / double(kNuScenesCurvePoints - 1);
    for (int i = 0; i < kNuScenesCurvePoints; ++i) points[size_t(i)] = double(i) * step + 0.0;
    points.back() = 1.0;
    return points;
}

/// The devkit's cummean: the running mean ignoring NaN (0 before the first number), or all ones
/// when every value is NaN.
std::vector<double> CumMean(const std::vector<double>& x) {
    if (std::all_of(x.begin(), x.end(), [](double v) { return std::isnan(v); })) {
        return std::vector<double>(x.size(), 1.0);
    }
    std::vector<double> out(x.size());
    double sum = 0.0;
    int64_t count = 0;
    for (size_t i = 0; i < x.size(); ++i) {
        if (!std::isnan(x[i])) {
            sum += x[i];
            ++count;
        }
        out[i] = count != 0 ? sum / double(count) : 0.0;
    }
    return out;
}

/// Python's float modulo: the result has the sign of the divisor.
double PyMod(double a, double b) {
    double mod = std::fmod(a, b);
    if (mod != 0.0) {
        if ((b < 0.0) != (mod < 0.0)) mod += b;
    } else {
        mod = std::copysign(0.0, b);
    }
    return mod;
}

/// Python's str() of a float threshold: "0.5", "1.0", "2.0".
std::string PyFloatString(double value) {
    char buffer[64];
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
    std::string text(buffer, result.ptr);
    if (text.find_first_of(".eEn") == std::string::npos) text += ".0";
    return text;
}

// ---------------------------------------------------------------------------------------------
// Box measures (nuscenes/eval/common/utils.py).

/// quaternion_yaw: heading of the rotated +x axis. The matrix entries scale with |q|^2, so
/// atan2 needs no normalisation.
double QuaternionYaw(const std::array<double, 4>& q) {
    const double w = q[0], x = q[1], y = q[2], z = q[3];
    return std::atan2(2.0 * (x * y + w * z), w * w + x * x - y * y - z * z);
}

double Norm2(double dx, double dy) { return std::sqrt(dx * dx + dy * dy); }

double CenterDistance(const NuScenesBox& gt, const NuScenesBox& pred) {
    return Norm2(pred.translation.x() - gt.translation.x(),
                 pred.translation.y() - gt.translation.y());
}

double ScaleIou(const NuScenesBox& gt, const NuScenesBox& pred) {
    const Eigen::Vector3d m = gt.size.cwiseMin(pred.size);
    const double intersection = m[0] * m[1] * m[2];
    const double volume_gt = gt.size[0] * gt.size[1] * gt.size[2];
    const double volume_pred = pred.size[0] * pred.size[1] * pred.size[2];
    return intersection / (volume_gt + volume_pred - intersection);
}

/// yaw_diff with angle_diff: |x - y| modulo `period`, shifted into (-pi, pi].
double YawDiff(const NuScenesBox& gt, const NuScenesBox& pred, double period) {
    const double x = QuaternionYaw(gt.rotation);
    const double y = QuaternionYaw(pred.rotation);
    double diff = PyMod(x - y + period / 2.0, period) - period / 2.0;
    if (diff > std::numbers::pi) diff -= 2.0 * std::numbers::pi;
    return std::abs(diff);
}

double AttrAcc(const NuScenesBox& gt, const NuScenesBox& pred) {
    if (gt.attribute_name.empty()) return kNaN;  // class or annotation without attribute
    return gt.attribute_name == pred.attribute_name ? 1.0 : 0.0;
}

// ---------------------------------------------------------------------------------------------

const NuScenesEvalSample* FindSample(
    const std::unordered_map<std::string_view, const NuScenesEvalSample*>& index,
    const std::string& token) {
    const auto it = index.find(token);
    return it == index.end() ? nullptr : it->second;
}

double ClassRange(const NuScenesDetectionConfig& config, const std::string& name, bool* found) {
    for (const auto& [class_name, range] : config.class_range) {
        if (class_name == name) {
            *found = true;
            return range;
        }
    }
    *found = false;
    return 0.0;
}

size_t CountBoxes(const std::vector<NuScenesSampleBoxes>& boxes, const std::string& name) {
    size_t count = 0;
    for (const auto& sample : boxes) {
        for (const auto& box : sample.boxes) count += box.detection_name == name ? 1 : 0;
    }
    return count;
}

std::string ListSome(const std::vector<std::string>& items) {
    std::string out;
    for (size_t i = 0; i < items.size() && i < 5; ++i) out += (i ? ", '" : "'") + items[i] + "'";
    if (items.size() > 5) out += ", ... (" + std::to_string(items.size()) + " in all)";
    return out;
}

void CheckSubmission(const std::vector<NuScenesEvalSample>& samples,
                     const NuScenesSubmission& submission, const NuScenesDetectionConfig& config) {
    std::unordered_set<std::string_view> expected, present;
    for (const auto& s : samples) expected.insert(s.sample_token);
    std::vector<std::string> missing, extra;
    for (const auto& s : submission.results) {
        if (!present.insert(s.sample_token).second) {
            throw std::invalid_argument("the submission lists sample '" + s.sample_token +
                                        "' twice");
        }
        if (!expected.contains(s.sample_token)) extra.push_back(s.sample_token);
        if (int(s.boxes.size()) > config.max_boxes_per_sample) {
            throw std::invalid_argument(
                "sample '" + s.sample_token + "' has " + std::to_string(s.boxes.size()) +
                " boxes; at most " + std::to_string(config.max_boxes_per_sample) + " are allowed");
        }
    }
    for (const auto& s : samples) {
        if (!present.contains(s.sample_token)) missing.push_back(s.sample_token);
    }
    if (!missing.empty() || !extra.empty()) {
        throw std::invalid_argument(
            "the samples of the submission do not match the evaluated split: " +
            std::to_string(missing.size()) + " missing (" + ListSome(missing) + "), " +
            std::to_string(extra.size()) + " not in the split (" + ListSome(extra) + ")");
    }
}

}  // namespace

void NuScenesDetectionConfig::Validate() const {
    if (class_range.empty()) throw std::invalid_argument("nuScenes config: no classes");
    std::unordered_set<std::string> seen;
    for (const auto& [name, range] : class_range) {
        if (!IsDetectionClass(name)) {
            throw std::invalid_argument("nuScenes config: unknown class '" + name + "'");
        }
        if (!seen.insert(name).second) {
            throw std::invalid_argument("nuScenes config: class '" + name + "' appears twice");
        }
        if (!(range > 0.0)) {
            throw std::invalid_argument("nuScenes config: range of '" + name +
                                        "' must be positive");
        }
    }
    if (dist_ths.empty()) throw std::invalid_argument("nuScenes config: no distance thresholds");
    if (std::find(dist_ths.begin(), dist_ths.end(), dist_th_tp) == dist_ths.end()) {
        throw std::invalid_argument("nuScenes config: dist_th_tp must be one of dist_ths");
    }
    if (!(min_recall >= 0.0 && min_recall <= 1.0)) {
        throw std::invalid_argument("nuScenes config: min_recall must be in [0, 1]");
    }
    if (!(min_precision >= 0.0 && min_precision < 1.0)) {
        throw std::invalid_argument("nuScenes config: min_precision must be in [0, 1)");
    }
    if (max_boxes_per_sample < 0) {
        throw std::invalid_argument("nuScenes config: max_boxes_per_sample must be >= 0");
    }
}

int NuScenesMetricData::MaxRecallIndex() const {
    for (int i = int(confidence.size()) - 1; i >= 0; --i) {
        if (confidence[size_t(i)] != 0.0) return i;
    }
    return 0;
}

NuScenesMetricData NuScenesMetricData::NoPredictions() {
    NuScenesMetricData md;
    md.recall = RecallPoints();
    md.precision.assign(kNuScenesCurvePoints, 0.0);
    md.confidence.assign(kNuScenesCurvePoints, 0.0);
    for (auto& errors : md.errors) errors.assign(kNuScenesCurvePoints, 1.0);
    return md;
}

std::vector<NuScenesSampleBoxes> FilterNuScenesBoxes(const std::vector<NuScenesSampleBoxes>& boxes,
                                                     const std::vector<NuScenesEvalSample>& samples,
                                                     const NuScenesDetectionConfig& config,
                                                     NuScenesFilterCounts* counts) {
    std::unordered_map<std::string_view, const NuScenesEvalSample*> index;
    for (const auto& s : samples) index.emplace(s.sample_token, &s);
    NuScenesFilterCounts local;
    std::vector<NuScenesSampleBoxes> out;
    out.reserve(boxes.size());
    for (const auto& sample : boxes) {
        const NuScenesEvalSample* info = FindSample(index, sample.sample_token);
        const Eigen::Vector3d ego = info ? info->ego_translation : Eigen::Vector3d::Zero();
        NuScenesSampleBoxes kept;
        kept.sample_token = sample.sample_token;
        for (const auto& box : sample.boxes) {
            ++local.total;
            bool known = false;
            const double range = ClassRange(config, box.detection_name, &known);
            const double ego_dist =
                Norm2(box.translation.x() - ego.x(), box.translation.y() - ego.y());
            if (!known || !(ego_dist < range)) continue;
            ++local.after_range;
            if (box.num_pts == 0) continue;  // GT without points; predictions carry -1
            ++local.after_points;
            if (info && (box.detection_name == "bicycle" || box.detection_name == "motorcycle")) {
                const bool in_rack = std::any_of(
                    info->bike_racks.begin(), info->bike_racks.end(),
                    [&](const Box3D& rack) { return BoxContains(rack, box.translation); });
                if (in_rack) continue;
            }
            ++local.after_bike_racks;
            kept.boxes.push_back(box);
        }
        out.push_back(std::move(kept));
    }
    if (counts) *counts = local;
    return out;
}

NuScenesMetricData NuScenesAccumulate(const std::vector<NuScenesSampleBoxes>& gt,
                                      const std::vector<NuScenesSampleBoxes>& predictions,
                                      const std::string& class_name, double dist_th) {
    const size_t npos = CountBoxes(gt, class_name);
    if (npos == 0) return NuScenesMetricData::NoPredictions();

    std::unordered_map<std::string_view, const std::vector<NuScenesBox>*> gt_of_sample;
    for (const auto& sample : gt) gt_of_sample.emplace(sample.sample_token, &sample.boxes);

    std::vector<const NuScenesBox*> preds;
    for (const auto& sample : predictions) {
        for (const auto& box : sample.boxes) {
            if (box.detection_name == class_name) preds.push_back(&box);
        }
    }
    // sorted((score, index))[::-1]: by descending score, ties by descending position.
    std::vector<size_t> order(preds.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
        const double sa = preds[a]->detection_score, sb = preds[b]->detection_score;
        return sa != sb ? sa > sb : a > b;
    });

    const double period = class_name == "barrier" ? std::numbers::pi : 2.0 * std::numbers::pi;
    std::vector<double> tp, fp, conf;
    std::array<std::vector<double>, 5> match;
    std::vector<double> match_conf;
    std::unordered_map<const std::vector<NuScenesBox>*, std::vector<char>> taken;
    double tp_sum = 0.0, fp_sum = 0.0;
    for (const size_t index : order) {
        const NuScenesBox& pred = *preds[index];
        const auto it = gt_of_sample.find(pred.sample_token);
        double min_dist = std::numeric_limits<double>::infinity();
        size_t match_gt = 0;
        if (it != gt_of_sample.end()) {
            const auto& boxes = *it->second;
            auto& used = taken[it->second];
            used.resize(boxes.size(), 0);
            for (size_t g = 0; g < boxes.size(); ++g) {
                if (boxes[g].detection_name != class_name || used[g]) continue;
                const double distance = CenterDistance(boxes[g], pred);
                if (distance < min_dist) {
                    min_dist = distance;
                    match_gt = g;
                }
            }
            if (min_dist < dist_th) {
                used[match_gt] = 1;
                const NuScenesBox& g = boxes[match_gt];
                match[kTransErr].push_back(CenterDistance(g, pred));
                match[kVelErr].push_back(
                    Norm2(pred.velocity.x() - g.velocity.x(), pred.velocity.y() - g.velocity.y()));
                match[kScaleErr].push_back(1.0 - ScaleIou(g, pred));
                match[kOrientErr].push_back(YawDiff(g, pred, period));
                match[kAttrErr].push_back(1.0 - AttrAcc(g, pred));
                match_conf.push_back(pred.detection_score);
            }
        }
        const bool is_match = min_dist < dist_th;
        tp_sum += is_match ? 1.0 : 0.0;
        fp_sum += is_match ? 0.0 : 1.0;
        tp.push_back(tp_sum);
        fp.push_back(fp_sum);
        conf.push_back(pred.detection_score);
    }
    if (match_conf.empty()) return NuScenesMetricData::NoPredictions();

    std::vector<double> precision(tp.size()), recall(tp.size());
    for (size_t i = 0; i < tp.size(); ++i) {
        precision[i] = tp[i] / (fp[i] + tp[i]);
        recall[i] = tp[i] / double(npos);
    }
    NuScenesMetricData md;
    md.recall = RecallPoints();
    md.precision = NpInterp(md.recall, recall, precision, precision.front(), 0.0);
    md.confidence = NpInterp(md.recall, recall, conf, conf.front(), 0.0);

    // Errors by confidence: np.interp needs increasing abscissae, hence the reversals.
    std::vector<double> conf_reversed(md.confidence.rbegin(), md.confidence.rend());
    std::vector<double> match_conf_reversed(match_conf.rbegin(), match_conf.rend());
    for (size_t m = 0; m < match.size(); ++m) {
        const std::vector<double> mean = CumMean(match[m]);
        const std::vector<double> mean_reversed(mean.rbegin(), mean.rend());
        const std::vector<double> curve =
            NpInterp(conf_reversed, match_conf_reversed, mean_reversed, mean.back(), mean.front());
        md.errors[m].assign(curve.rbegin(), curve.rend());
    }
    return md;
}

double NuScenesCalcAp(const NuScenesMetricData& md, double min_recall, double min_precision) {
    if (!(min_precision >= 0.0 && min_precision < 1.0) ||
        !(min_recall >= 0.0 && min_recall <= 1.0)) {
        throw std::invalid_argument(
            "NuScenesCalcAp: need 0 <= min_precision < 1 and "
            "0 <= min_recall <= 1");
    }
    // +1 excludes the bin at min_recall itself.
    const size_t first = size_t(std::nearbyint(100.0 * min_recall)) + 1;
    std::vector<double> clipped;
    for (size_t i = first; i < md.precision.size(); ++i) {
        clipped.push_back(std::max(md.precision[i] - min_precision, 0.0));
    }
    return NpMean(clipped) / (1.0 - min_precision);
}

double NuScenesCalcTp(const NuScenesMetricData& md, double min_recall, NuScenesTpMetric metric) {
    const int first = int(std::nearbyint(100.0 * min_recall)) + 1;  // excludes min_recall
    const int last = md.MaxRecallIndex();                           // included
    if (last < first) return 1.0;                                   // min_recall never reached
    const auto& errors = md.errors[size_t(metric)];
    return NpMean(errors.data() + first, size_t(last - first + 1));
}

NuScenesDetectionResult EvaluateNuScenesDetection(const std::vector<NuScenesEvalSample>& samples,
                                                  const NuScenesSubmission& submission,
                                                  const NuScenesDetectionConfig& config) {
    config.Validate();
    CheckSubmission(samples, submission, config);
    NuScenesDetectionResult result;
    result.config = config;
    result.meta = submission.meta;

    std::vector<NuScenesSampleBoxes> gt_all;
    gt_all.reserve(samples.size());
    for (const auto& s : samples) gt_all.push_back({s.sample_token, s.gt});
    const auto gt = FilterNuScenesBoxes(gt_all, samples, config, &result.gt_filter);
    const auto pred = FilterNuScenesBoxes(submission.results, samples, config, &result.pred_filter);

    const Stopwatch watch;
    std::vector<double> class_mean_aps;
    for (const auto& [name, range] : config.class_range) {
        NuScenesClassMetrics metrics;
        metrics.name = name;
        metrics.num_gt = CountBoxes(gt, name);
        metrics.num_pred = CountBoxes(pred, name);
        size_t tp_curve = 0;
        for (size_t d = 0; d < config.dist_ths.size(); ++d) {
            metrics.curves.push_back(NuScenesAccumulate(gt, pred, name, config.dist_ths[d]));
            metrics.ap.push_back(
                NuScenesCalcAp(metrics.curves.back(), config.min_recall, config.min_precision));
            if (config.dist_ths[d] == config.dist_th_tp) tp_curve = d;
        }
        metrics.mean_ap = NpMean(metrics.ap);
        for (size_t m = 0; m < kNuScenesTpMetrics.size(); ++m) {
            // Cones have no heading, velocity or attribute; barriers no velocity or attribute.
            const bool ignored =
                (name == "traffic_cone" && (m == kAttrErr || m == kVelErr || m == kOrientErr)) ||
                (name == "barrier" && (m == kAttrErr || m == kVelErr));
            metrics.tp_errors[m] = ignored ? kNaN
                                           : NuScenesCalcTp(metrics.curves[tp_curve],
                                                            config.min_recall, NuScenesTpMetric(m));
        }
        class_mean_aps.push_back(metrics.mean_ap);
        result.classes.push_back(std::move(metrics));
    }
    result.mean_ap = NpMean(class_mean_aps);
    std::array<double, 5> scores{};
    for (size_t m = 0; m < kNuScenesTpMetrics.size(); ++m) {
        std::vector<double> errors;
        for (const auto& c : result.classes) errors.push_back(c.tp_errors[m]);
        result.tp_errors[m] = NpNanMean(errors);
        const double score = 1.0 - result.tp_errors[m];
        result.tp_scores[m] = score > 0.0 ? score : 0.0;  // Python's max(0.0, score)
        scores[m] = result.tp_scores[m];
    }
    result.nd_score = (config.mean_ap_weight * result.mean_ap + NpSum(scores.data(), 5)) /
                      (config.mean_ap_weight + double(kNuScenesTpMetrics.size()));
    result.eval_time = watch.Seconds();
    return result;
}

// ---------------------------------------------------------------------------------------------
// Output.

namespace {

using Json = nlohmann::ordered_json;

Json Numbers(const std::vector<double>& values) {
    Json out = Json::array();
    for (double v : values) out.push_back(JsonNumber(v));
    return out;
}

Json FilterJson(const NuScenesFilterCounts& counts) {
    return {{"total", counts.total},
            {"after_range", counts.after_range},
            {"after_points", counts.after_points},
            {"after_bike_racks", counts.after_bike_racks}};
}

std::string Fixed(double value, int decimals, int width = 0) {
    char buffer[64];
    if (std::isnan(value)) {
        std::snprintf(buffer, sizeof buffer, "%-*s", width, "nan");
    } else {
        std::snprintf(buffer, sizeof buffer, "%-*.*f", width, decimals, value);
    }
    return buffer;
}

}  // namespace

std::string NuScenesSummaryJson(const NuScenesDetectionResult& result) {
    const auto& config = result.config;
    Json label_aps = Json::object(), mean_dist_aps = Json::object(),
         label_tp_errors = Json::object();
    for (const auto& c : result.classes) {
        Json aps = Json::object();
        for (size_t d = 0; d < config.dist_ths.size(); ++d) {
            aps[PyFloatString(config.dist_ths[d])] = JsonNumber(c.ap[d]);
        }
        label_aps[c.name] = std::move(aps);
        mean_dist_aps[c.name] = JsonNumber(c.mean_ap);
        Json errors = Json::object();
        for (size_t m = 0; m < kNuScenesTpMetrics.size(); ++m) {
            errors[std::string(kNuScenesTpMetrics[m])] = JsonNumber(c.tp_errors[m]);
        }
        label_tp_errors[c.name] = std::move(errors);
    }
    Json tp_errors = Json::object(), tp_scores = Json::object();
    for (size_t m = 0; m < kNuScenesTpMetrics.size(); ++m) {
        tp_errors[std::string(kNuScenesTpMetrics[m])] = JsonNumber(result.tp_errors[m]);
        tp_scores[std::string(kNuScenesTpMetrics[m])] = JsonNumber(result.tp_scores[m]);
    }
    Json class_range = Json::object();
    for (const auto& [name, range] : config.class_range) class_range[name] = range;
    Json json;
    json["label_aps"] = std::move(label_aps);
    json["mean_dist_aps"] = std::move(mean_dist_aps);
    json["mean_ap"] = JsonNumber(result.mean_ap);
    json["label_tp_errors"] = std::move(label_tp_errors);
    json["tp_errors"] = std::move(tp_errors);
    json["tp_scores"] = std::move(tp_scores);
    json["nd_score"] = JsonNumber(result.nd_score);
    json["eval_time"] = result.eval_time;
    json["cfg"] = {{"class_range", class_range},
                   {"dist_fcn", "center_distance"},
                   {"dist_ths", config.dist_ths},
                   {"dist_th_tp", config.dist_th_tp},
                   {"min_recall", config.min_recall},
                   {"min_precision", config.min_precision},
                   {"max_boxes_per_sample", config.max_boxes_per_sample},
                   {"mean_ap_weight", config.mean_ap_weight}};
    json["meta"] = {{"use_camera", result.meta.use_camera},
                    {"use_lidar", result.meta.use_lidar},
                    {"use_radar", result.meta.use_radar},
                    {"use_map", result.meta.use_map},
                    {"use_external", result.meta.use_external}};
    json["filtering"] = {{"gt", FilterJson(result.gt_filter)},
                         {"predictions", FilterJson(result.pred_filter)}};
    return json.dump(2) + "\n";
}

std::string NuScenesDetailsJson(const NuScenesDetectionResult& result) {
    Json json = Json::object();
    for (const auto& c : result.classes) {
        for (size_t d = 0; d < c.curves.size(); ++d) {
            const auto& md = c.curves[d];
            Json curve;
            curve["recall"] = Numbers(md.recall);
            curve["precision"] = Numbers(md.precision);
            curve["confidence"] = Numbers(md.confidence);
            for (size_t m = 0; m < kNuScenesTpMetrics.size(); ++m) {
                curve[std::string(kNuScenesTpMetrics[m])] = Numbers(md.errors[m]);
            }
            json[c.name + ":" + PyFloatString(result.config.dist_ths[d])] = std::move(curve);
        }
    }
    return json.dump() + "\n";
}

std::string NuScenesSummaryTable(const NuScenesDetectionResult& result) {
    static constexpr const char* kNames[] = {"mATE", "mASE", "mAOE", "mAVE", "mAAE"};
    std::string out = "mAP: ";
    out += Fixed(result.mean_ap, 4);
    for (size_t m = 0; m < kNuScenesTpMetrics.size(); ++m) {
        out += '\n';
        out += kNames[m];
        out += ": ";
        out += Fixed(result.tp_errors[m], 4);
    }
    out += "\nNDS: ";
    out += Fixed(result.nd_score, 4);
    out += "\nEval time: ";
    out += Fixed(result.eval_time, 1);
    out += "s\n\nPer-class results:\n";
    char line[256];
    std::snprintf(line, sizeof line, "%-20s\t%-6s\t%-6s\t%-6s\t%-6s\t%-6s\t%-6s\n", "Object Class",
                  "AP", "ATE", "ASE", "AOE", "AVE", "AAE");
    out += line;
    for (const auto& c : result.classes) {
        std::snprintf(line, sizeof line, "%-20s", c.name.c_str());
        out += line;
        out += '\t';
        out += Fixed(c.mean_ap, 3, 6);
        for (size_t m = 0; m < kNuScenesTpMetrics.size(); ++m) {
            out += '\t';
            out += Fixed(c.tp_errors[m], 3, 6);
        }
        out += '\n';
    }
    return out;
}

}  // namespace frustum3d
