#include "frustum3d/viz/plots.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "frustum3d/viz/views.hpp"

namespace frustum3d {
namespace {

const cv::Scalar kInk(40, 40, 40);
const cv::Scalar kGrid(225, 225, 225);
const cv::Scalar kBlue(180, 110, 30);

// The plotting area of a canvas and the data ranges it shows.
struct Axes {
    cv::Mat canvas;
    cv::Rect area;
    double x0 = 0, x1 = 1, y0 = 0, y1 = 1;

    cv::Point2d Map(double x, double y) const {
        return {area.x + (x - x0) / (x1 - x0) * area.width,
                area.y + area.height - (y - y0) / (y1 - y0) * area.height};
    }
};

std::string FormatTick(double value) {
    char text[32];
    const double magnitude = std::abs(value);
    if (magnitude != 0.0 && (magnitude >= 1e4 || magnitude < 1e-2)) {
        std::snprintf(text, sizeof text, "%.1e", value);
    } else if (magnitude >= 100 || std::abs(value - std::round(value)) < 1e-9) {
        std::snprintf(text, sizeof text, "%.0f", value);
    } else {
        std::snprintf(text, sizeof text, "%.2f", value);
    }
    return text;
}

// A "nice" tick step giving about `count` ticks over the range.
double TickStep(double span, int count) {
    const double raw = span / std::max(1, count);
    const double power = std::pow(10.0, std::floor(std::log10(raw)));
    for (const double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
        if (m * power >= raw) return m * power;
    }
    return 10.0 * power;
}

void Text(cv::Mat* canvas, const std::string& text, cv::Point origin, double scale,
          bool centred = false) {
    int baseline = 0;
    const cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline);
    if (centred) origin.x -= size.width / 2;
    cv::putText(*canvas, text, origin, cv::FONT_HERSHEY_SIMPLEX, scale, kInk, 1, cv::LINE_AA);
}

std::pair<double, double> Range(const std::vector<double>& values, bool from_zero) {
    double lo = from_zero ? 0.0 : std::numeric_limits<double>::infinity();
    double hi = from_zero ? 0.0 : -std::numeric_limits<double>::infinity();
    for (const double v : values) {
        if (!std::isfinite(v)) continue;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
    if (!std::isfinite(lo) || !std::isfinite(hi)) return {0.0, 1.0};
    if (hi - lo < 1e-12) {
        const double pad = std::max(1e-3, std::abs(hi) * 0.1);
        return {lo - pad, hi + pad};
    }
    const double pad = from_zero ? 0.05 * (hi - lo) : 0.04 * (hi - lo);
    return {from_zero ? lo : lo - pad, hi + pad};
}

Axes MakeAxes(const PlotConfig& config, std::pair<double, double> xr, std::pair<double, double> yr,
              bool x_ticks = true) {
    if (config.width_px < 160 || config.height_px < 120) {
        throw std::invalid_argument("plot: the canvas must be at least 160 x 120 px");
    }
    Axes axes;
    axes.canvas = cv::Mat(config.height_px, config.width_px, CV_8UC3, cv::Scalar(255, 255, 255));
    axes.area = cv::Rect(62, 34, config.width_px - 62 - 18, config.height_px - 34 - 52);
    axes.x0 = xr.first;
    axes.x1 = xr.second;
    axes.y0 = yr.first;
    axes.y1 = yr.second;
    cv::Mat* c = &axes.canvas;
    const double ystep = TickStep(axes.y1 - axes.y0, 6);
    for (double y = std::ceil(axes.y0 / ystep) * ystep; y <= axes.y1 + 1e-12; y += ystep) {
        const cv::Point2d p = axes.Map(axes.x0, y);
        cv::line(*c, p, axes.Map(axes.x1, y), kGrid, 1);
        Text(c, FormatTick(y), cv::Point(4, int(p.y) + 4), 0.4);
    }
    if (x_ticks) {
        const double xstep = TickStep(axes.x1 - axes.x0, 7);
        for (double x = std::ceil(axes.x0 / xstep) * xstep; x <= axes.x1 + 1e-12; x += xstep) {
            const cv::Point2d p = axes.Map(x, axes.y0);
            cv::line(*c, p, axes.Map(x, axes.y1), kGrid, 1);
            Text(c, FormatTick(x), cv::Point(int(p.x), int(p.y) + 16), 0.4, true);
        }
    }
    cv::rectangle(*c, axes.area, kInk, 1);
    Text(c, config.title, cv::Point(config.width_px / 2, 22), 0.6, true);
    Text(c, config.x_label, cv::Point(axes.area.x + axes.area.width / 2, config.height_px - 12),
         0.5, true);
    // The y label goes along the top-left, above the tick labels (no rotated text in Hershey).
    Text(c, config.y_label, cv::Point(4, 28), 0.45);
    return axes;
}

}  // namespace

cv::Mat PlotHistogram(const std::vector<double>& values, int bins, double lo, double hi,
                      const PlotConfig& config) {
    if (bins < 1 || !(hi > lo)) throw std::invalid_argument("PlotHistogram: bad bins or range");
    std::vector<double> counts(size_t(bins), 0.0);
    for (const double v : values) {
        if (!std::isfinite(v)) continue;
        const int b = std::clamp(int((v - lo) / (hi - lo) * bins), 0, bins - 1);
        counts[size_t(b)] += 1.0;
    }
    const double top = *std::max_element(counts.begin(), counts.end());
    Axes axes = MakeAxes(config, {lo, hi}, {0.0, std::max(1.0, top * 1.08)});
    const double width = (hi - lo) / bins;
    for (int b = 0; b < bins; ++b) {
        const cv::Point2d a = axes.Map(lo + b * width, 0.0);
        const cv::Point2d c = axes.Map(lo + (b + 1) * width, counts[size_t(b)]);
        cv::rectangle(axes.canvas, cv::Point(int(a.x) + 1, int(a.y)),
                      cv::Point(int(c.x) - 1, int(c.y)), kBlue, cv::FILLED);
    }
    return axes.canvas;
}

cv::Mat PlotScatter(const std::vector<double>& x, const std::vector<double>& y, bool diagonal,
                    const PlotConfig& config) {
    if (x.size() != y.size()) throw std::invalid_argument("PlotScatter: x and y differ in size");
    auto xr = Range(x, false), yr = Range(y, false);
    if (diagonal) {  // the same range on both axes so the diagonal is at 45 degrees
        xr = yr = {std::min(xr.first, yr.first), std::max(xr.second, yr.second)};
    }
    Axes axes = MakeAxes(config, xr, yr);
    if (diagonal) {
        cv::line(axes.canvas, axes.Map(xr.first, xr.first), axes.Map(xr.second, xr.second),
                 cv::Scalar(60, 160, 60), 1, cv::LINE_AA);
    }
    for (size_t i = 0; i < x.size(); ++i) {
        if (!std::isfinite(x[i]) || !std::isfinite(y[i])) continue;
        cv::circle(axes.canvas, axes.Map(x[i], y[i]), 2, kBlue, cv::FILLED, cv::LINE_AA);
    }
    return axes.canvas;
}

cv::Mat PlotBars(const std::vector<std::string>& labels, const std::vector<double>& values,
                 const std::vector<double>& errors, const PlotConfig& config) {
    if (labels.size() != values.size() || (!errors.empty() && errors.size() != values.size())) {
        throw std::invalid_argument("PlotBars: labels, values and errors differ in size");
    }
    std::vector<double> tops = values;
    for (size_t i = 0; i < errors.size(); ++i) tops[i] += errors[i];
    const auto yr = Range(tops, true);
    Axes axes = MakeAxes(config, {0.0, double(std::max<size_t>(1, values.size()))}, yr, false);
    for (size_t i = 0; i < values.size(); ++i) {
        const cv::Point2d a = axes.Map(double(i) + 0.15, 0.0);
        const cv::Point2d b = axes.Map(double(i) + 0.85, values[i]);
        cv::rectangle(axes.canvas, a, b, ClusterColor(int(i)) * 0.8, cv::FILLED);
        if (!errors.empty()) {
            const cv::Point2d lo = axes.Map(double(i) + 0.5, std::max(0.0, values[i] - errors[i]));
            const cv::Point2d hi = axes.Map(double(i) + 0.5, values[i] + errors[i]);
            cv::line(axes.canvas, lo, hi, kInk, 1);
        }
        const cv::Point2d label_at = axes.Map(double(i) + 0.5, yr.first);
        Text(&axes.canvas, labels[i], cv::Point(int(label_at.x), int(label_at.y) + 16), 0.4, true);
        char text[32];
        std::snprintf(text, sizeof text, "%.3g", values[i]);
        Text(&axes.canvas, text, cv::Point(int(b.x + a.x) / 2, int(b.y) - 4), 0.4, true);
    }
    return axes.canvas;
}

cv::Mat PlotCurves(const std::vector<Curve>& curves, const PlotConfig& config,
                   std::pair<double, double> x_range, std::pair<double, double> y_range) {
    std::vector<double> xs, ys;
    for (const Curve& c : curves) {
        if (c.x.size() != c.y.size()) throw std::invalid_argument("PlotCurves: x, y differ");
        xs.insert(xs.end(), c.x.begin(), c.x.end());
        ys.insert(ys.end(), c.y.begin(), c.y.end());
    }
    if (!(x_range.second > x_range.first)) x_range = Range(xs, false);
    if (!(y_range.second > y_range.first)) y_range = Range(ys, false);
    Axes axes = MakeAxes(config, x_range, y_range);
    for (size_t k = 0; k < curves.size(); ++k) {
        const Curve& c = curves[k];
        const cv::Scalar color = ClusterColor(int(k)) * 0.8;
        std::vector<cv::Point> line;
        for (size_t i = 0; i < c.x.size(); ++i) {
            if (std::isfinite(c.x[i]) && std::isfinite(c.y[i]))
                line.push_back(axes.Map(c.x[i], c.y[i]));
        }
        if (line.size() == 1) cv::circle(axes.canvas, line[0], 3, color, cv::FILLED);
        if (line.size() > 1) cv::polylines(axes.canvas, line, false, color, 2, cv::LINE_AA);
        const cv::Point legend(axes.area.x + axes.area.width - 150, axes.area.y + 18 + 18 * int(k));
        cv::line(axes.canvas, legend, legend + cv::Point(20, 0), color, 2);
        Text(&axes.canvas, c.name, legend + cv::Point(26, 5), 0.45);
    }
    return axes.canvas;
}

}  // namespace frustum3d
