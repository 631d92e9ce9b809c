// Pictures and the report: the camera and bird's-eye views put boxes and points where the
// geometry says, plots have their bars where the data says, the HTML report holds its tables and
// embedded images, and a real browser (headless Chromium, when installed) renders it.
//
// Labels beside unit (tests/CMakeLists.txt; gtest patterns, ':' between):
// ctest-label browser: Report.RendersInHeadlessChromium

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "frustum3d/io/errors.hpp"
#include "frustum3d/io/files.hpp"
#include "frustum3d/viz/plots.hpp"
#include "frustum3d/viz/report.hpp"
#include "frustum3d/viz/views.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

namespace fs = std::filesystem;

// 1000 x 600 camera at the LiDAR origin looking along LiDAR +x.
PinholeCamera ForwardCamera() { return testing::ForwardCamera(500.0, 1000, 600); }

Box3D CarAt(double x, double y) {
    Box3D box;
    box.center = {x, y, 0.0};
    box.w = 2.0;
    box.l = 4.0;
    box.h = 1.5;
    return box;
}

bool IsColour(const cv::Vec3b& p, int b, int g, int r, int tolerance = 40) {
    return std::abs(p[0] - b) <= tolerance && std::abs(p[1] - g) <= tolerance &&
           std::abs(p[2] - r) <= tolerance;
}

int CountColour(const cv::Mat& image, int b, int g, int r) {
    int n = 0;
    for (int y = 0; y < image.rows; ++y)
        for (int x = 0; x < image.cols; ++x) n += IsColour(image.at<cv::Vec3b>(y, x), b, g, r);
    return n;
}

TEST(CameraView, DrawsTheBoxWhereItProjectsAndThePointsOfTheCluster) {
    const std::vector<PinholeCamera> cameras = {ForwardCamera()};
    // One point at 10 m, 0.5 m left and 0.3 m up projects to (475, 285).
    Points points(3, 1);
    points.col(0) = Eigen::Vector3f(10.f, 0.5f, 0.3f);
    ObjectTrace trace;
    trace.frustum = trace.object = trace.chosen = {0};
    trace.labels = {0};
    trace.chosen_label = 0;
    ViewObject object;
    object.box2d = {400, 250, 600, 350};
    object.truth = CarAt(10.0, 0.0);
    object.trace = &trace;
    const cv::Mat view = DrawCameraView(cv::Mat(), cameras, 0, points, {object});
    ASSERT_EQ(view.cols, 1000);
    ASSERT_EQ(view.rows, 600);
    // The chosen point is white where it projects.
    EXPECT_TRUE(IsColour(view.at<cv::Vec3b>(285, 475), 255, 255, 255, 10));
    // The near face of the truth box (x = 8, |y| <= 1, |z| <= 0.75) projects to u in
    // [437.5, 562.5], v in [253, 347]: its left edge is green on the row through the centre.
    EXPECT_TRUE(IsColour(view.at<cv::Vec3b>(300, 438), 60, 200, 60));
    // The proposal's amber rectangle.
    EXPECT_TRUE(IsColour(view.at<cv::Vec3b>(250, 500), 0, 210, 255));
    // Nothing predicted: no red anywhere.
    EXPECT_EQ(CountColour(view, 40, 40, 230), 0);
    EXPECT_THROW(DrawCameraView(cv::Mat(), cameras, 1, points, {object}), std::invalid_argument);
}

TEST(BevView, PutsBoxesAtTheirMetricPlace) {
    const std::vector<PinholeCamera> cameras = {ForwardCamera()};
    ViewObject object;
    object.box2d = {400, 250, 600, 350};
    object.predicted = CarAt(20.0, 10.0);
    BevStyle style;  // 800 px over +-40 m: 10 px per m, LiDAR origin at (400, 400)
    const cv::Mat bev = DrawBev(Points(3, 0), cameras, {object}, style);
    ASSERT_EQ(bev.rows, 800);
    // The box spans x 18..22 (rows 180..220) and y 9..11 (columns 290..310): its outline is red.
    EXPECT_TRUE(IsColour(bev.at<cv::Vec3b>(200, 290), 40, 40, 230));
    EXPECT_TRUE(IsColour(bev.at<cv::Vec3b>(180, 300), 40, 40, 230));
    EXPECT_FALSE(IsColour(bev.at<cv::Vec3b>(200, 500), 40, 40, 230));
    BevStyle bad;
    bad.half_extent_m = 0.0;
    EXPECT_THROW(DrawBev(Points(3, 0), cameras, {}, bad), std::invalid_argument);
}

TEST(Plots, HistogramBarsFollowTheCounts) {
    PlotConfig config;
    config.title = "t";
    // Three values in the first of two bins, one in the second: the first bar is three times
    // as tall.
    const cv::Mat plot = PlotHistogram({0.1, 0.2, 0.3, 0.9}, 2, 0.0, 1.0, config);
    ASSERT_EQ(plot.cols, config.width_px);
    auto bar_height = [&](int column) {
        int n = 0;
        for (int y = 0; y < plot.rows; ++y)
            n += IsColour(plot.at<cv::Vec3b>(y, column), 180, 110, 30);
        return n;
    };
    const int first = bar_height(62 + (config.width_px - 80) / 4);
    const int second = bar_height(62 + 3 * (config.width_px - 80) / 4);
    ASSERT_GT(second, 0);
    EXPECT_NEAR(double(first) / second, 3.0, 0.1);
    EXPECT_THROW(PlotHistogram({}, 0, 0, 1, config), std::invalid_argument);
    EXPECT_THROW(PlotScatter({1}, {}, true, config), std::invalid_argument);
    EXPECT_THROW(PlotBars({"a"}, {1, 2}, {}, config), std::invalid_argument);
    EXPECT_NO_THROW(PlotCurves({{"c", {0, 1}, {0, 1}}}, config));
    EXPECT_NO_THROW(PlotScatter({}, {}, true, config));  // empty data: just axes
}

// A metrics JSON and its objects JSON as eval writes them, for two objects.
fs::path WriteTinyEvaluation(const fs::path& dir) {
    const std::string metrics = R"({"dataset": "nuscenes", "split": "val", "instances": 2,
        "fallbacks": {"no_cluster": 1, "no_points": 0},
        "r2": {"x": 0.9, "y": 0.8, "z": 0.7, "w": 0.6, "l": 0.5, "h": 0.4, "yaw": 0.3, "mean": 0.6},
        "mae": {"x": 0.1, "y": 0.1, "z": 0.1, "w": 0.1, "l": 0.1, "h": 0.1, "yaw": 0.1},
        "iou3d_mean": 0.5, "iou_bev_mean": 0.6, "iou3d_ge_0.5": 0.5, "iou3d_ge_0.7": 0.0,
        "ate": 0.4, "ase": 0.1, "aoe": 0.2, "aoe_mod_pi": 0.1,
        "timing_ms": {"frustum": 0.1, "ground": 0.01, "segmentation": 0.05, "features": 0.3,
                      "regression": 0.2, "total_per_object": 0.66},
        "cluster_choice": {"right_possible": 2, "right_chosen": 1, "right_share": 0.5},
        "by_distance_m": {"0-10": {"instances": 1, "iou3d_mean": 1.0, "iou_bev_mean": 1.0,
                                   "ate": 0.0, "ate_median": 0.0, "aoe": 0.0, "fallbacks": 0},
                          "30-50": {"instances": 1, "iou3d_mean": 0.0, "iou_bev_mean": 0.0,
                                    "ate": 0.8, "ate_median": 0.8, "aoe": 0.4, "fallbacks": 1}},
        "within_50m": {"instances": 2, "iou3d_mean": 0.5, "iou_bev_mean": 0.5, "ate": 0.4,
                       "ate_median": 0.4, "aoe": 0.2, "fallbacks": 1},
        "by_camera": {"CAM_FRONT": {"instances": 2, "iou3d_mean": 0.5, "iou_bev_mean": 0.5,
                                    "ate": 0.4, "ate_median": 0.4, "aoe": 0.2, "fallbacks": 1}}})";
    const std::string box = R"({"x": 10, "y": 1, "z": 0, "w": 2, "l": 4, "h": 1.5, "yaw": 0})";
    std::string objects = R"({"objects": [)";
    for (int i = 0; i < 2; ++i) {
        objects += std::string(i ? "," : "") + R"({"truth": )" + box + R"(, "predicted": )" + box +
                   R"(, "iou3d": )" + (i ? "0.0" : "1.0") + R"(, "distance": )" +
                   (i ? "35" : "10") + "}";
    }
    objects += "]}";
    WriteFileAtomic((dir / "metrics.json").string(), metrics);
    WriteFileAtomic((dir / "metrics.objects.json").string(), objects);
    return dir / "metrics.json";
}

TEST(Report, HoldsTheTablesAndEmbeddedImages) {
    const fs::path dir = testing::ScratchDir("viz_report");
    ReportInputs inputs;
    inputs.metrics_json = WriteTinyEvaluation(dir).string();
    WriteReport(inputs, (dir / "report").string());
    const std::string html = ReadFile((dir / "report/index.html").string());
    EXPECT_NE(html.find("Table 1"), std::string::npos);
    EXPECT_NE(html.find("Table 2"), std::string::npos);
    EXPECT_NE(html.find("<td>0.900</td>"), std::string::npos);  // R^2 of x
    EXPECT_NE(html.find("By distance band"), std::string::npos);
    EXPECT_NE(html.find("<td>30-50</td><td>1</td><td>0.000</td>"), std::string::npos);
    EXPECT_NE(html.find("<td>within 50 m</td><td>2</td><td>0.500</td>"), std::string::npos);
    EXPECT_NE(html.find("<td>CAM_FRONT</td>"), std::string::npos);
    EXPECT_NE(html.find("right cluster (most of the true box's points) for 1 of the 2"),
              std::string::npos);
    size_t images = 0;
    for (size_t at = html.find("data:image/png;base64,"); at != std::string::npos;
         at = html.find("data:image/png;base64,", at + 1)) {
        ++images;
    }
    // IoU histogram, 7 scatter plots, error by distance, time bars.
    EXPECT_EQ(images, 10u);
    EXPECT_EQ(html.find("http"), std::string::npos);  // nothing to fetch from a network
    EXPECT_TRUE(fs::exists(dir / "report/iou_histogram.png"));

    // A missing objects file is an error naming it.
    fs::remove(dir / "metrics.objects.json");
    try {
        WriteReport(inputs, (dir / "report2").string());
        FAIL() << "expected an error";
    } catch (const DatasetError& e) {
        EXPECT_NE(std::string(e.what()).find("metrics.objects.json"), std::string::npos);
    }
}

std::string FindChromium() {
    for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
        const std::string command = std::string("command -v ") + name + " >/dev/null 2>&1";
        if (std::system(command.c_str()) == 0) return name;
    }
    return "";
}

TEST(Report, RendersInHeadlessChromium) {
    const std::string chromium = FindChromium();
    if (chromium.empty()) GTEST_SKIP() << "Chromium is not installed: the browser test is skipped";
    const fs::path dir = testing::ScratchDir("viz_browser");
    ReportInputs inputs;
    inputs.metrics_json = WriteTinyEvaluation(dir).string();
    WriteReport(inputs, (dir / "report").string());
    const fs::path shot = dir / "screenshot.png", dom = dir / "dom.html";
    const std::string flags =
        " --headless --no-sandbox --disable-gpu --hide-scrollbars "
        "--user-data-dir=" +
        (dir / "profile").string();
    const std::string page = "file://" + fs::absolute(dir / "report/index.html").string();
    ASSERT_EQ(std::system((chromium + flags + " --window-size=1200,1600 --screenshot=" +
                           shot.string() + " " + page + " >/dev/null 2>&1")
                              .c_str()),
              0);
    ASSERT_EQ(std::system(
                  (chromium + flags + " --dump-dom " + page + " > " + dom.string() + " 2>/dev/null")
                      .c_str()),
              0);
    // The browser built the tables and decoded the images.
    const std::string rendered = ReadFile(dom.string());
    EXPECT_NE(rendered.find("<table>"), std::string::npos);
    EXPECT_NE(rendered.find("<img"), std::string::npos);
    const cv::Mat screenshot = cv::imread(shot.string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(screenshot.empty());
    EXPECT_EQ(screenshot.cols, 1200);
    // The screenshot shows the table borders (grey) and the histogram bars (blue).
    EXPECT_GT(CountColour(screenshot, 187, 187, 187), 200);
    EXPECT_GT(CountColour(screenshot, 180, 110, 30), 200);
}

}  // namespace
}  // namespace frustum3d
