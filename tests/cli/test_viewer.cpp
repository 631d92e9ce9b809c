// The 3D viewer: the page's data decodes to the frame's points and the detector's boxes, the
// decimation keeps at most its limit (and every frustum point), the page fetches nothing, the
// `view` command refuses bad frames without leaving output, and a real browser (headless
// Chromium with software WebGL) draws the boxes where they project and answers a click.
//
// Labels beside unit (tests/CMakeLists.txt; gtest patterns, ':' between):
// ctest-label real-data: Viewer.ViewOnReal*
// ctest-label slow: Viewer.ViewCommandOnASyntheticFrame
// ctest-label browser: Viewer.*InHeadlessChromium

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <string>

#include "cli_support.hpp"
#include "frustum3d/core/base/text.hpp"
#include "frustum3d/datasets/dataset.hpp"
#include "frustum3d/io/files.hpp"
#include "frustum3d/io/model_file.hpp"
#include "frustum3d/proposals/proposal.hpp"
#include "frustum3d/viz/report.hpp"
#include "frustum3d/viz/viewer.hpp"
#include "frustum3d/workflows/detect.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

using testing::RunCli;
using Result = testing::CliRun;

std::string DecodeBase64(const std::string& text) {
    std::string out;
    int value = 0, bits = -8;
    for (const char c : text) {
        const char* at =
            std::strchr("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/", c);
        if (c == '=' || at == nullptr) break;
        value = (value << 6) |
                int(at - "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/");
        bits += 6;
        if (bits >= 0) {
            out += char((value >> bits) & 0xff);
            bits -= 8;
        }
    }
    return out;
}

template <typename T>
std::vector<T> DecodeArray(const std::string& base64) {
    const std::string bytes = DecodeBase64(base64);
    std::vector<T> values(bytes.size() / sizeof(T));
    std::memcpy(values.data(), bytes.data(), values.size() * sizeof(T));
    return values;
}

// The scene JSON inside a page (between the data script's tags).
Json SceneOfPage(const std::string& page) {
    const std::string open = "<script type=\"application/json\" id=\"frustum3d-scene\">";
    const size_t begin = page.find(open);
    if (begin == std::string::npos) return Json();
    const size_t end = page.find("</script>", begin);
    return Json::parse(page.substr(begin + open.size(), end - begin - open.size()));
}

Box3D MakeBox(double x, double y, double yaw) {
    Box3D box;
    box.center = {x, y, 0.0};
    box.w = 1.9;
    box.l = 4.5;
    box.h = 1.6;
    box.yaw = yaw;
    return box;
}

// A frame of a ground grid (z = -1.7 m, every 0.5 m within 30 m) and a car of points at
// (10, 5); one forward camera; two annotated cars, one of them proposed and predicted.
struct TinyScene {
    Frame frame;
    std::vector<ViewerObject> objects;
};

TinyScene MakeTinyScene() {
    TinyScene s;
    s.frame.dataset = "nuscenes";
    s.frame.token = "tiny";
    std::vector<Eigen::Vector3f> points;
    for (float x = -30.f; x <= 30.f; x += 0.5f)
        for (float y = -30.f; y <= 30.f; y += 0.5f) points.push_back({x, y, -1.7f});
    const size_t car_begin = points.size();
    for (float x = 8.f; x <= 12.f; x += 0.25f)
        for (float z = -0.6f; z <= 0.6f; z += 0.2f) points.push_back({x, 4.2f, z});
    s.frame.points.resize(3, Eigen::Index(points.size()));
    for (size_t i = 0; i < points.size(); ++i) s.frame.points.col(Eigen::Index(i)) = points[i];
    s.frame.cameras.push_back({"CAM_FRONT", testing::ForwardCamera(800.0, 1600, 900), "", "", 0});
    Annotation truth_a, truth_b;
    truth_a.detection_class = truth_b.detection_class = "car";
    truth_a.category = truth_b.category = "vehicle.car";
    truth_a.box = MakeBox(10.4, 5.2, 0.35);
    truth_b.box = MakeBox(-12.0, -8.0, 1.2);
    s.frame.annotations = {truth_a, truth_b};
    ViewerObject o;
    o.detection_class = "car";
    o.box2d = {1000, 300, 1300, 500};
    o.annotation_index = 0;
    o.truth = truth_a.box;
    o.predicted = MakeBox(10.0, 5.0, 0.3);
    o.score = 0.8;
    for (size_t i = car_begin; i < points.size(); ++i) {
        o.trace.frustum.push_back(int(i));
        o.trace.object.push_back(int(i));
        o.trace.labels.push_back(0);
        o.trace.chosen.push_back(int(i));
    }
    o.trace.frustum.push_back(0);  // a ground point of the frustum
    o.trace.chosen_label = 0;
    s.objects.push_back(o);
    return s;
}

TEST(Viewer, SceneJsonHoldsThePointsAndTheBoxes) {
    const TinyScene s = MakeTinyScene();
    const Json scene = Json::parse(ViewerSceneJson(s.frame, s.objects, "tiny"));
    const Json& points = scene["points"];
    ASSERT_EQ(points["count"].get<size_t>(), size_t(s.frame.points.cols()));  // under the limit
    EXPECT_EQ(points["total"].get<size_t>(), size_t(s.frame.points.cols()));
    const std::vector<float> xyz = DecodeArray<float>(points["positions"].get<std::string>());
    const std::vector<int16_t> codes = DecodeArray<int16_t>(points["clusters"].get<std::string>());
    ASSERT_EQ(xyz.size(), 3 * size_t(s.frame.points.cols()));
    ASSERT_EQ(codes.size(), size_t(s.frame.points.cols()));
    for (Eigen::Index i = 0; i < s.frame.points.cols(); i += 97) {
        for (int a = 0; a < 3; ++a) EXPECT_EQ(xyz[3 * i + a], s.frame.points(a, i));
    }
    EXPECT_EQ(codes[0], -2);  // frustum ground
    EXPECT_EQ(codes[1], -1);  // outside every frustum
    EXPECT_EQ(codes.back(), scene["objects"][0]["cluster"].get<int>());
    ASSERT_EQ(scene["objects"].size(), 1u);
    const Json& o = scene["objects"][0];
    EXPECT_EQ(o["class"], "car");
    EXPECT_EQ(o["camera"], "CAM_FRONT");
    EXPECT_DOUBLE_EQ(o["predicted"]["x"].get<double>(), 10.0);
    EXPECT_DOUBLE_EQ(o["predicted"]["yaw"].get<double>(), 0.3);
    EXPECT_DOUBLE_EQ(o["truth"]["x"].get<double>(), 10.4);
    EXPECT_NEAR(o["iou3d"].get<double>(), Iou3D(*s.objects[0].truth, *s.objects[0].predicted),
                1e-12);
    EXPECT_NEAR(o["centre_error"].get<double>(), std::hypot(0.4, 0.2), 1e-12);
    EXPECT_EQ(o["cluster_points"].get<size_t>(), s.objects[0].trace.chosen.size());
    EXPECT_EQ(o["frustum_points"].get<size_t>(), s.objects[0].trace.frustum.size());
    // The wedge starts at the camera (the LiDAR origin) and reaches 60 m depth along +x.
    ASSERT_EQ(o["wedge"].size(), 5u);
    EXPECT_NEAR(o["wedge"][0][0].get<double>(), 0.0, 1e-9);
    EXPECT_NEAR(o["wedge"][1][0].get<double>(), 60.0, 1e-9);
    // The vehicle drives along LiDAR +x here (identity poses): the page starts behind it.
    EXPECT_NEAR(scene["forward"][0].get<double>(), 1.0, 1e-12);
    EXPECT_NEAR(scene["forward"][1].get<double>(), 0.0, 1e-12);
    // The unproposed annotation is ground truth on its own.
    ASSERT_EQ(scene["ground_truth"].size(), 1u);
    EXPECT_DOUBLE_EQ(scene["ground_truth"][0]["box"]["x"].get<double>(), -12.0);
}

TEST(Viewer, DecimationKeepsTheLimitAndEveryFrustumPoint) {
    const TinyScene s = MakeTinyScene();
    ViewerConfig config;
    config.max_points = 5000;
    const Json scene = Json::parse(ViewerSceneJson(s.frame, s.objects, "tiny", config));
    const size_t count = scene["points"]["count"].get<size_t>();
    EXPECT_EQ(count, 5000u);  // the thinning fills the room
    EXPECT_EQ(scene["points"]["total"].get<size_t>(), size_t(s.frame.points.cols()));
    const std::vector<int16_t> codes =
        DecodeArray<int16_t>(scene["points"]["clusters"].get<std::string>());
    ASSERT_EQ(codes.size(), count);
    size_t in_frustum = 0;
    for (const int16_t c : codes) in_frustum += c != -1;
    EXPECT_EQ(in_frustum, s.objects[0].trace.frustum.size());
    config.max_points = 100;  // fewer than the frustum points: those are thinned too
    const Json small = Json::parse(ViewerSceneJson(s.frame, s.objects, "tiny", config));
    EXPECT_LE(small["points"]["count"].get<size_t>(), 100u);
}

TEST(Viewer, PageIsSelfContained) {
    const TinyScene s = MakeTinyScene();
    const std::string json = ViewerSceneJson(s.frame, s.objects, "<tiny & title>");
    EXPECT_EQ(json.find('<'), std::string::npos);  // cannot close the data script
    if (!ViewerAvailable()) {
        EXPECT_THROW(ViewerPage(json, "tiny"), std::runtime_error);
        GTEST_SKIP() << "the viewer is not in this build: " << ViewerUnavailableMessage();
    }
    const std::string page = ViewerPage(json, "<tiny & title>");
    EXPECT_EQ(SceneOfPage(page)["title"], "<tiny & title>");
    EXPECT_NE(page.find("<title>&lt;tiny &amp; title&gt;</title>"), std::string::npos);
    EXPECT_NE(page.find("Content-Security-Policy"), std::string::npos);
    // No URL but XML namespace names (three.js creates its canvas in the XHTML namespace).
    const std::regex url(R"((https?:)?//[A-Za-z0-9.-]+\.[a-z]{2,}[^"'\s)]*)");
    for (auto it = std::sregex_iterator(page.begin(), page.end(), url);
         it != std::sregex_iterator(); ++it) {
        const std::string found = it->str();
        EXPECT_EQ(found.rfind("http://www.w3.org/", 0), 0u) << "a URL in the page: " << found;
    }
    for (const char* fetch :
         {"<link", "src=\"http", "@import", "url(", "fetch(", "XMLHttpRequest"}) {
        EXPECT_EQ(page.find(fetch), std::string::npos) << fetch;
    }
}

// `view` on a synthetic dataset (two scenes with images; a car model trained on the first):
// the page holds the detector's boxes of the frame; a frame out of range or an unknown sample is
// refused without output; a sample token and no model work.
TEST(Viewer, ViewCommandOnASyntheticFrame) {
    if (!ViewerAvailable()) GTEST_SKIP() << ViewerUnavailableMessage();
    const fs::path dir = testing::ScratchDir("viewer_cli");
    const fs::path root = dir / "data", model = dir / "model.json";
    ASSERT_EQ(RunCli("synth --out " + root.string() + " --scenes 2 --samples-per-scene 4 --seed 3")
                  .exit_code,
              0);
    const std::string data = "--dataset nuscenes --dataroot " + root.string() +
                             " --version v1.0-synth --scenes synth-0001 ";
    const Result train = RunCli("train --dataset nuscenes --dataroot " + root.string() +
                                " --version v1.0-synth --scenes synth-0000 --classes car "
                                "--esf-samples 300 --out " +
                                model.string());
    ASSERT_EQ(train.exit_code, 0) << train.output;
    const fs::path page = dir / "pages" / "frame.html";
    fs::create_directories(page.parent_path());
    const Result result =
        RunCli("view " + data + "--model " + model.string() + " --frame 2 --out " + page.string());
    ASSERT_EQ(result.exit_code, 0) << result.output;
    Json scene = SceneOfPage(ReadFile(page.string()));
    ASSERT_TRUE(scene.is_object());
    EXPECT_EQ(scene["cameras"].size(), 6u);  // the synthetic cameras' images

    // The same frame through the library: the page holds the detector's boxes.
    DatasetOptions options;
    options.version = "v1.0-synth";
    options.scenes = {"synth-0001"};
    options.filter.classes = {"car"};
    const auto dataset = OpenDataset("nuscenes", root.string(), options);
    const Detector detector = LoadModel(model.string());
    const Frame frame = dataset->LoadFrame(2, true);
    EXPECT_EQ(scene["token"], frame.token);
    const auto propose = [](const Frame& f) {
        GtProposalConfig config;
        config.crop_frustums = false;
        return GenerateGtProposals(f, config);
    };
    const FrameDetections detections = DetectFrame(frame, 2, detector, propose, DuplicateConfig{});
    ASSERT_GT(detections.objects.size(), 0u);
    ASSERT_EQ(scene["objects"].size(), detections.objects.size());
    for (size_t i = 0; i < detections.objects.size(); ++i) {
        const Box3D& box = detections.objects[i].detection.box;
        const Json& p = scene["objects"][i]["predicted"];
        EXPECT_NEAR(p["x"].get<double>(), box.center.x(), 1e-9);
        EXPECT_NEAR(p["y"].get<double>(), box.center.y(), 1e-9);
        EXPECT_NEAR(p["l"].get<double>(), box.l, 1e-9);
        EXPECT_NEAR(p["yaw"].get<double>(), box.yaw, 1e-9);
        EXPECT_NEAR(scene["objects"][i]["score"].get<double>(),
                    detections.objects[i].detection.score, 1e-9);
        EXPECT_TRUE(scene["objects"][i]["iou3d"].is_number());
    }
    EXPECT_EQ(scene["points"]["count"].get<size_t>(),
              std::min<size_t>(size_t(frame.points.cols()), 100000));

    // The reports of eval and detect hold one frame in 3D, with the predicted boxes.
    for (const std::string& command :
         {"eval " + data + "--classes car --model " + model.string() + " --out " +
              (dir / "m.json").string() + " --report " + (dir / "eval_report").string(),
          "detect " + data + "--model " + model.string() + " --out " + (dir / "sub.json").string() +
              " --report " + (dir / "detect_report").string()}) {
        const Result report = RunCli(command);
        ASSERT_EQ(report.exit_code, 0) << command << report.output;
    }
    for (const char* report : {"eval_report", "detect_report"}) {
        const Json in_report = SceneOfPage(ReadFile((dir / report / "index.html").string()));
        ASSERT_TRUE(in_report.is_object()) << report;
        ASSERT_GT(in_report["objects"].size(), 0u) << report;
        EXPECT_TRUE(in_report["objects"][0]["predicted"].is_object()) << report;
    }

    // Refusals: nothing written, not even a temporary file.
    const fs::path refused = dir / "refused";
    fs::create_directories(refused);
    Result r = RunCli("view " + data + "--frame 999 --out " + (refused / "p.html").string());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.output.find("--frame 999 is out of range"), std::string::npos) << r.output;
    r = RunCli("view " + data + "--sample no-such-token --out " + (refused / "p.html").string());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.output.find("--sample no-such-token"), std::string::npos) << r.output;
    EXPECT_TRUE(fs::is_empty(refused));

    // By sample token, without a model: ground truth, frustums and clusters.
    r = RunCli("view " + data + "--sample " + frame.token + " --no-images --out " + page.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    scene = SceneOfPage(ReadFile(page.string()));
    EXPECT_EQ(scene["token"], frame.token);
    EXPECT_EQ(scene["cameras"].size(), 0u);
    ASSERT_GT(scene["objects"].size(), 0u);
    EXPECT_TRUE(scene["objects"][0]["predicted"].is_null());
    EXPECT_TRUE(scene["objects"][0]["truth"].is_object());
    EXPECT_GT(scene["objects"][0]["frustum_points"].get<int>(), 0);
}

// The report shows a gallery's scene3d.json (what eval / detect --report write) in 3D.
TEST(Viewer, ReportShowsTheGallerySceneIn3D) {
    if (!ViewerAvailable()) GTEST_SKIP() << ViewerUnavailableMessage();
    const fs::path dir = testing::ScratchDir("viewer_report");
    const TinyScene s = MakeTinyScene();
    fs::create_directories(dir / "gallery");
    WriteFileAtomic((dir / "gallery/gallery.json").string(), "[]");
    WriteFileAtomic((dir / "gallery/scene3d.json").string(),
                    ViewerSceneJson(s.frame, s.objects, "tiny"));
    ReportInputs inputs;
    inputs.gallery_dir = (dir / "gallery").string();
    WriteReport(inputs, (dir / "report").string());
    const std::string report = ReadFile((dir / "report/index.html").string());
    EXPECT_NE(report.find("<h2>3D view</h2>"), std::string::npos);
    const Json scene = SceneOfPage(report);
    ASSERT_TRUE(scene.is_object());
    EXPECT_EQ(scene["objects"].size(), 1u);
    EXPECT_NE(report.find(std::string(ViewerSection("{}")).substr(200, 400)), std::string::npos);
}

// A build without the viewer (FRUSTUM3D_BUILD_VIEWER=OFF): `view` says how to enable it and
// writes nothing; the report's 3D section is a note.
TEST(Viewer, WithoutTheViewerViewSaysHowToEnableIt) {
    if (ViewerAvailable()) GTEST_SKIP() << "the viewer is in this build";
    const fs::path dir = testing::ScratchDir("viewer_absent");
    ASSERT_EQ(RunCli("fixture --out " + (dir / "data").string()).exit_code, 0);
    const fs::path page = dir / "frame.html";
    const Result r = RunCli("view --dataset nuscenes --dataroot " + (dir / "data").string() +
                            " --version v1.0-tiny --out " + page.string());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.output.find("-DFRUSTUM3D_BUILD_VIEWER=ON"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(page));
    fs::create_directories(dir / "gallery");
    WriteFileAtomic((dir / "gallery/gallery.json").string(), "[]");
    ReportInputs inputs;
    inputs.gallery_dir = (dir / "gallery").string();
    WriteReport(inputs, (dir / "report").string());
    const std::string report = ReadFile((dir / "report/index.html").string());
    EXPECT_NE(report.find("3D view</h2>\n<p>Not in this build"), std::string::npos);
    EXPECT_EQ(report.find("frustum3d-scene"), std::string::npos);
}

TEST(Viewer, ViewOnRealPandaSet) {
    FRUSTUM3D_REQUIRE_SHARED("data/nuscenes-pandaset");
    if (!ViewerAvailable()) GTEST_SKIP() << ViewerUnavailableMessage();
    const fs::path dir = testing::ScratchDir("viewer_pandaset");
    const fs::path page = dir / "frame.html";
    const std::string root = (testing::SharedDir() / "data/nuscenes-pandaset").string();
    const Result result =
        RunCli("view --dataset nuscenes --dataroot " + root +
               " --version v1.0-pandaset --classes car --frame 10 --out " + page.string());
    ASSERT_EQ(result.exit_code, 0) << result.output;
    const Json scene = SceneOfPage(ReadFile(page.string()));
    EXPECT_EQ(scene["cameras"].size(), 6u);
    EXPECT_LE(scene["points"]["count"].get<size_t>(), 100000u);
    EXPECT_GT(scene["points"]["total"].get<size_t>(), 100000u);  // Pandar64: decimated
    EXPECT_GT(scene["objects"].size(), 5u);
    EXPECT_LT(fs::file_size(page), 8u << 20);
}

TEST(Viewer, ViewOnRealKitti) {
    FRUSTUM3D_REQUIRE_SHARED("data/kitti");
    if (!ViewerAvailable()) GTEST_SKIP() << ViewerUnavailableMessage();
    const fs::path dir = testing::ScratchDir("viewer_kitti");
    const fs::path page = dir / "frame.html";
    const std::string root = (testing::SharedDir() / "data/kitti").string();
    const Result result = RunCli("view --dataset kitti --dataroot " + root + " --sample 000134 " +
                                 "--max-points 10000 --out " + page.string());
    ASSERT_EQ(result.exit_code, 0) << result.output;
    const Json scene = SceneOfPage(ReadFile(page.string()));
    EXPECT_EQ(scene["token"], "000134");
    ASSERT_EQ(scene["cameras"].size(), 1u);
    EXPECT_EQ(scene["cameras"][0]["name"], "image_2");
    EXPECT_EQ(scene["points"]["count"].get<size_t>(), 10000u);  // a cropped cloud of 19 097
    EXPECT_GT(scene["objects"].size(), 3u);
}

std::string FindChromium() {
    for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
        const std::string command = std::string("command -v ") + name + " >/dev/null 2>&1";
        if (std::system(command.c_str()) == 0) return name;
    }
    return "";
}

// Where a LiDAR-frame point lands on the test pose's canvas (main.js fixedPose): straight down
// from `height` m above the origin, LiDAR +x up the screen and +y to the left, 60 deg vertical
// field of view, 800 x 600 px.
cv::Point2d TestPosePixel(const Eigen::Vector3d& p, double height = 60.0) {
    const double f = 300.0 / std::tan(M_PI / 6.0), depth = height - p.z();
    return {400.0 - f * p.y() / depth, 300.0 - f * p.x() / depth};
}

// Whether a pixel of colour (r, g, b) is within `radius` px of `at`.
bool ColourNear(const cv::Mat& image, cv::Point2d at, int r, int g, int b, int radius = 2) {
    for (int dy = -radius; dy <= radius; ++dy) {
        for (int dx = -radius; dx <= radius; ++dx) {
            const int x = int(std::lround(at.x)) + dx, y = int(std::lround(at.y)) + dy;
            if (x < 0 || y < 0 || x >= image.cols || y >= image.rows) continue;
            const cv::Vec3b p = image.at<cv::Vec3b>(y, x);
            if (std::abs(p[2] - r) < 40 && std::abs(p[1] - g) < 40 && std::abs(p[0] - b) < 40)
                return true;
        }
    }
    return false;
}

// The midpoints of a box's top edges.
std::vector<Eigen::Vector3d> TopEdgeMidpoints(const Box3D& box) {
    const auto corners = BoxCorners(box);
    std::vector<Eigen::Vector3d> mids;
    for (int k = 0; k < 4; ++k) mids.push_back(0.5 * (corners[4 + k] + corners[4 + (k + 1) % 4]));
    return mids;
}

// The panel's text after a click on the tiny scene's object: its class, IoU, centre error and
// cluster points.
void ExpectTheNumbersOf(const ViewerObject& o, const std::string& info) {
    char iou[32];
    std::snprintf(iou, sizeof iou, "3D IoU: %.3f", Iou3D(*o.truth, *o.predicted));
    EXPECT_NE(info.find(iou), std::string::npos) << info;
    EXPECT_NE(info.find("class: car"), std::string::npos) << info;
    EXPECT_NE(info.find("centre error: 0.45 m"), std::string::npos) << info;
    const std::string points =
        "points: " + std::to_string(o.trace.chosen.size()) + " in the cluster";
    EXPECT_NE(info.find(points), std::string::npos) << info;
}

TEST(Viewer, RendersInHeadlessChromium) {
    const std::string chromium = FindChromium();
    if (chromium.empty()) GTEST_SKIP() << "Chromium is not installed: the browser test is skipped";
    if (!ViewerAvailable()) GTEST_SKIP() << ViewerUnavailableMessage();
    const fs::path dir = testing::ScratchDir("viewer_browser");
    const TinyScene s = MakeTinyScene();
    const fs::path page = dir / "page.html";
    WriteFileAtomic(page.string(), ViewerPage(ViewerSceneJson(s.frame, s.objects, "tiny"), "tiny"));
    // Software WebGL; every host name fails to resolve, so a fetch could not succeed anyway.
    const std::string flags =
        " --headless --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader "
        "--hide-scrollbars --host-resolver-rules=\"MAP * ~NOTFOUND\" --user-data-dir=" +
        (dir / "profile").string();
    const std::string url = "file://" + fs::absolute(page).string();
    const fs::path shot = dir / "screenshot.png", dom = dir / "dom.html";
    ASSERT_EQ(
        std::system((chromium + flags + " --window-size=1200,700 --screenshot=" + shot.string() +
                     " \"" + url + "#frustum3d-pose=0,0,60,800,600\"" + " >/dev/null 2>&1")
                        .c_str()),
        0);
    ASSERT_EQ(
        std::system((chromium + flags + " --window-size=1200,700 --dump-dom \"" + url +
                     "#frustum3d-selftest=0,0,60,800,600\" > " + dom.string() + " 2>/dev/null")
                        .c_str()),
        0);

    // The page's own verdict: WebGL drew something, the click showed the box's numbers, and
    // nothing was fetched.
    const std::string rendered = ReadFile(dom.string());
    const size_t at = rendered.find("<pre id=\"frustum3d-test-result\">");
    ASSERT_NE(at, std::string::npos) << rendered.substr(0, 2000);
    const size_t begin = rendered.find('>', at) + 1;
    std::string text = rendered.substr(begin, rendered.find("</pre>", begin) - begin);
    for (const auto& [entity, c] : {std::pair{"&quot;", "\""}, std::pair{"&lt;", "<"},
                                    std::pair{"&gt;", ">"}, std::pair{"&amp;", "&"}}) {
        for (size_t k = text.find(entity); k != std::string::npos; k = text.find(entity, k))
            text.replace(k, std::strlen(entity), c);
    }
    const Json verdict = Json::parse(text);
    ASSERT_TRUE(verdict["webgl"].get<bool>()) << verdict.dump();
    EXPECT_EQ(verdict["pixels"]["width"], 800);
    EXPECT_EQ(verdict["pixels"]["height"], 600);
    EXPECT_GT(verdict["pixels"]["nonBackground"].get<int>(), 5000) << "a blank canvas";
    ExpectTheNumbersOf(s.objects[0], verdict["click"]["info"].get<std::string>());
    for (const Json& name : verdict["resources"]) {
        EXPECT_EQ(name.get<std::string>().rfind("data:", 0), 0u) << "fetched " << name;
    }
    EXPECT_TRUE(verdict["errors"].empty()) << verdict["errors"].dump();

    // The screenshot at the fixed pose: the predicted box's top edges red and the lone ground
    // truth's green, where this test projects them; none of it beside the boxes.
    const cv::Mat image = cv::imread(shot.string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(image.empty());
    for (const Eigen::Vector3d& m : TopEdgeMidpoints(*s.objects[0].predicted)) {
        EXPECT_TRUE(ColourNear(image, TestPosePixel(m), 255, 48, 48)) << m.transpose();
    }
    for (const Eigen::Vector3d& m : TopEdgeMidpoints(s.frame.annotations[1].box)) {
        EXPECT_TRUE(ColourNear(image, TestPosePixel(m), 48, 255, 48)) << m.transpose();
    }
    for (const Eigen::Vector3d& empty :
         {Eigen::Vector3d(0, -10, 0.8), Eigen::Vector3d(20, 15, 0.8)}) {
        EXPECT_FALSE(ColourNear(image, TestPosePixel(empty), 255, 48, 48, 4));
        EXPECT_FALSE(ColourNear(image, TestPosePixel(empty), 48, 255, 48, 4));
    }
}

// Node with a WebSocket client (20.10+ with the flag, 22+ without), or "" when there is none.
std::string NodeWithWebSocket() {
    const std::string node = FRUSTUM3D_NODE;
    if (node.empty() || node.find("NOTFOUND") != std::string::npos) return "";
    for (const std::string flags : {" --experimental-websocket", ""}) {
        const std::string probe = node + flags +
                                  " -e \"process.exit(typeof WebSocket === 'function' ? 0 : 1)\""
                                  " >/dev/null 2>&1";
        if (std::system(probe.c_str()) == 0) return node + flags;
    }
    return "";
}

// A real mouse click (DevTools Input.dispatchMouseEvent: press and release, through the orbit
// controls) where this test projects the predicted box's top centre shows the box's numbers.
TEST(Viewer, ClickInHeadlessChromium) {
    const std::string chromium = FindChromium();
    if (chromium.empty()) GTEST_SKIP() << "Chromium is not installed: the browser test is skipped";
    if (!ViewerAvailable()) GTEST_SKIP() << ViewerUnavailableMessage();
    const std::string node = NodeWithWebSocket();
    if (node.empty()) {
        GTEST_SKIP() << "no Node with a WebSocket client (20.10 or later): the DevTools click is "
                        "skipped (Viewer.RendersInHeadlessChromium still clicks through the page)";
    }
    const fs::path dir = testing::ScratchDir("viewer_click");
    const TinyScene s = MakeTinyScene();
    const fs::path page = dir / "page.html";
    WriteFileAtomic(page.string(), ViewerPage(ViewerSceneJson(s.frame, s.objects, "tiny"), "tiny"));
    Eigen::Vector3d top = s.objects[0].predicted->center;
    top.z() += 0.5 * s.objects[0].predicted->h;
    const cv::Point2d at = TestPosePixel(top);
    const std::string command = node + " " + FRUSTUM3D_CLICK_SCRIPT + " " + chromium + " " +
                                (dir / "profile").string() + " \"file://" +
                                fs::absolute(page).string() + "#frustum3d-pose=0,0,60,800,600\" " +
                                std::to_string(at.x) + " " + std::to_string(at.y) + " 2>&1";
    std::string output;
    FILE* pipe = popen(command.c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    char buffer[4096];
    for (size_t n; (n = fread(buffer, 1, sizeof buffer, pipe)) > 0;) output.append(buffer, n);
    ASSERT_EQ(pclose(pipe), 0) << output;
    const Json result = Json::parse(output.substr(output.rfind("{\"info\"")));
    ExpectTheNumbersOf(s.objects[0], result["info"].get<std::string>());
}

}  // namespace
}  // namespace frustum3d
