#include "frustum3d/eval/paper_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "frustum3d/core/base/median.hpp"

namespace frustum3d {
namespace {

double TargetValue(const Box3D& box, int target) {
    switch (target) {
        case 0:
            return box.center.x();
        case 1:
            return box.center.y();
        case 2:
            return box.center.z();
        case 3:
            return box.w;
        case 4:
            return box.l;
        case 5:
            return box.h;
        default:
            return box.yaw;
    }
}

}  // namespace

HeadingAxisMetrics ComputeHeadingAxisMetrics(const std::vector<Box3D>& truth,
                                             const std::vector<Box3D>& predicted,
                                             double tolerance) {
    if (truth.size() != predicted.size()) {
        throw std::invalid_argument("heading axis metrics: size mismatch");
    }
    if (!(tolerance >= 0.0)) throw std::invalid_argument("heading axis metrics: tolerance < 0");
    HeadingAxisMetrics m;
    const size_t n = truth.size();
    m.objects = int(n);
    if (n == 0) {
        m.share_right = m.constant_share = m.constant_axis =
            std::numeric_limits<double>::quiet_NaN();
        return m;
    }
    std::vector<double> axes(n);
    size_t right = 0;
    for (size_t i = 0; i < n; ++i) {
        right += HeadingDifferenceModPi(truth[i].yaw, predicted[i].yaw) <= tolerance;
        axes[i] = AxisAngle(truth[i].yaw);
    }
    m.share_right = double(right) / double(n);
    // An arc [a, a + 2 tolerance] holding the most axes can start at an axis: a sweep over the
    // sorted axes, doubled by pi to cross the wrap.
    std::sort(axes.begin(), axes.end());
    std::vector<double> doubled = axes;
    for (const double a : axes) doubled.push_back(a + std::numbers::pi);
    size_t best = 0, end = 0;
    for (size_t i = 0; i < n; ++i) {
        end = std::max(end, i);
        while (end < i + n && doubled[end] - axes[i] <= 2.0 * tolerance) ++end;
        if (end - i > best) {
            best = end - i;
            m.constant_axis = AxisAngle(axes[i] + tolerance);
        }
    }
    m.constant_share = double(best) / double(n);
    return m;
}

double RSquared(const std::vector<double>& truth, const std::vector<double>& predicted) {
    if (truth.size() != predicted.size()) throw std::invalid_argument("R^2: size mismatch");
    if (truth.empty()) return std::numeric_limits<double>::quiet_NaN();
    double mean = 0.0;
    for (double t : truth) mean += t;
    mean /= double(truth.size());
    double ss_res = 0.0, ss_tot = 0.0;
    for (size_t i = 0; i < truth.size(); ++i) {
        ss_res += (truth[i] - predicted[i]) * (truth[i] - predicted[i]);
        ss_tot += (truth[i] - mean) * (truth[i] - mean);
    }
    if (ss_tot == 0.0) return ss_res == 0.0 ? 1.0 : 0.0;
    return 1.0 - ss_res / ss_tot;
}

double MeanAbsoluteError(const std::vector<double>& truth, const std::vector<double>& predicted) {
    if (truth.size() != predicted.size()) throw std::invalid_argument("MAE: size mismatch");
    if (truth.empty()) return std::numeric_limits<double>::quiet_NaN();
    double sum = 0.0;
    for (size_t i = 0; i < truth.size(); ++i) sum += std::abs(truth[i] - predicted[i]);
    return sum / double(truth.size());
}

BoxMetrics ComputeBoxMetrics(const std::vector<Box3D>& truth, const std::vector<Box3D>& predicted) {
    if (truth.size() != predicted.size()) {
        throw std::invalid_argument("box metrics: " + std::to_string(truth.size()) +
                                    " truths but " + std::to_string(predicted.size()) +
                                    " predictions");
    }
    BoxMetrics m;
    const size_t n = truth.size();
    m.instances = int(n);
    if (n == 0) {
        const double nan = std::numeric_limits<double>::quiet_NaN();
        m.r2.fill(nan);
        m.mae.fill(nan);
        m.r2_mean = m.iou3d_mean = m.iou_bev_mean = m.iou3d_ge_05 = m.iou3d_ge_07 = nan;
        m.ate = m.ate_median = m.ase = m.aoe = m.aoe_mod_pi = nan;
        m.heading = ComputeHeadingAxisMetrics(truth, predicted);
        return m;
    }
    std::vector<double> t(n), p(n);
    for (int target = 0; target < 7; ++target) {
        for (size_t i = 0; i < n; ++i) {
            t[i] = TargetValue(truth[i], target);
            p[i] = TargetValue(predicted[i], target);
        }
        m.r2[target] = RSquared(t, p);
        m.mae[target] = MeanAbsoluteError(t, p);
        m.r2_mean += m.r2[target] / 7.0;
    }
    double yaw_error = 0.0;
    std::vector<double> centre_errors(n);
    m.iou3d.resize(n);
    for (size_t i = 0; i < n; ++i) {
        const Box3D& g = truth[i];
        const Box3D& q = predicted[i];
        m.iou3d[i] = Iou3D(g, q);
        m.iou3d_mean += m.iou3d[i];
        m.iou_bev_mean += BevIou(g, q);
        m.iou3d_ge_05 += m.iou3d[i] >= 0.5;
        m.iou3d_ge_07 += m.iou3d[i] >= 0.7;
        centre_errors[i] = (g.center.head<2>() - q.center.head<2>()).norm();
        m.ate += centre_errors[i];
        m.ase += 1.0 - AlignedSizeIou(g, q);
        const double d = HeadingDifference(g.yaw, q.yaw);
        yaw_error += d;
        m.aoe_mod_pi += HeadingDifferenceModPi(g.yaw, q.yaw);
    }
    const double inv = 1.0 / double(n);
    m.iou3d_mean *= inv;
    m.iou_bev_mean *= inv;
    m.iou3d_ge_05 *= inv;
    m.iou3d_ge_07 *= inv;
    m.ate *= inv;
    m.ate_median = MedianInPlace(centre_errors);
    m.ase *= inv;
    m.aoe = yaw_error * inv;
    m.aoe_mod_pi *= inv;
    m.mae[6] = m.aoe;  // wrapped, not the raw-angle difference
    m.heading = ComputeHeadingAxisMetrics(truth, predicted);
    return m;
}

}  // namespace frustum3d
