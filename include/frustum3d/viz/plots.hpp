#pragma once
// Small, dependency-free plots drawn with OpenCV: histograms, scatter plots, bar charts and line
// curves with axes, ticks and labels (Hershey fonts: no font files needed).

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace frustum3d {

struct PlotConfig {
    std::string title;
    std::string x_label;
    std::string y_label;
    int width_px = 640;
    int height_px = 420;
};

/// Counts of `values` in `bins` equal bins over [lo, hi] (values outside are clamped in).
cv::Mat PlotHistogram(const std::vector<double>& values, int bins, double lo, double hi,
                      const PlotConfig& config);

/// y against x, with the y = x diagonal when `diagonal`.
cv::Mat PlotScatter(const std::vector<double>& x, const std::vector<double>& y, bool diagonal,
                    const PlotConfig& config);

/// One bar per label; `errors` (same size or empty) draws +- whiskers.
cv::Mat PlotBars(const std::vector<std::string>& labels, const std::vector<double>& values,
                 const std::vector<double>& errors, const PlotConfig& config);

struct Curve {
    std::string name;
    std::vector<double> x, y;
};

/// Lines through each curve's points, with a legend; axis ranges from the data unless given
/// (x_range / y_range with lo < hi).
cv::Mat PlotCurves(const std::vector<Curve>& curves, const PlotConfig& config,
                   std::pair<double, double> x_range = {0, 0},
                   std::pair<double, double> y_range = {0, 0});

}  // namespace frustum3d
