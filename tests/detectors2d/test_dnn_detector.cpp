// The YOLO detector: letterbox, decoding of hand-built outputs in the three layouts, NMS against a
// brute-force reference and OpenCV's, and the real yolo-fastest-1.1 model on KITTI and nuScenes.
//
// Labels beside unit (tests/CMakeLists.txt; gtest patterns, ':' between):
// ctest-label real-data: YoloDetector.*:DnnProposalSource.*

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <opencv2/dnn.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <set>

#include "frustum3d/datasets/dataset.hpp"
#include "frustum3d/datasets/kitti.hpp"
#include "frustum3d/detectors2d/proposal_sources.hpp"
#include "frustum3d/detectors2d/yolo.hpp"
#include "frustum3d/io/errors.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

constexpr double kEps = 1e-4;

void ExpectBox(const Box2D& box, double x1, double y1, double x2, double y2) {
    EXPECT_NEAR(box.x1, x1, kEps);
    EXPECT_NEAR(box.y1, y1, kEps);
    EXPECT_NEAR(box.x2, x2, kEps);
    EXPECT_NEAR(box.y2, y2, kEps);
}

// One candidate of a Darknet / v5 row: [cx, cy, w, h, objectness, 80 class scores].
void SetRow(cv::Mat* m, int row, std::array<float, 4> box, float objectness, int cls, float score) {
    m->row(row).setTo(0.0f);
    for (int i = 0; i < 4; ++i) m->at<float>(row, i) = box[size_t(i)];
    m->at<float>(row, 4) = objectness;
    m->at<float>(row, 5 + cls) = score;
}

std::filesystem::path ModelDir() { return testing::SharedDir() / "models" / "yolo-fastest-1.1"; }

Detector2DConfig YoloFastest() {
    Detector2DConfig config;
    config.darknet_cfg = (ModelDir() / "yolo-fastest-1.1.cfg").string();
    config.darknet_weights = (ModelDir() / "yolo-fastest-1.1.weights").string();
    return config;
}

TEST(Letterbox, TransformOfAWideImage) {
    // KITTI's 1242 x 375 into 320 x 320: scale 320 / 1242, 97 rows of image, 111 rows of padding
    // above (and 112 below).
    const InputTransform t = ComputeInputTransform({1242, 375}, {320, 320}, YoloResize::kLetterbox);
    EXPECT_NEAR(t.scale_x, 320.0 / 1242.0, 1e-12);
    EXPECT_NEAR(t.scale_y, 97.0 / 375.0, 1e-12);
    EXPECT_EQ(t.pad_x, 0.0);
    EXPECT_EQ(t.pad_y, 111.0);
    const Box2D box{100.0, 50.0, 700.0, 300.0};
    const Box2D back = t.ToImage(t.ToInput(box));
    ExpectBox(back, box.x1, box.y1, box.x2, box.y2);

    const InputTransform s = ComputeInputTransform({1242, 375}, {320, 320}, YoloResize::kStretch);
    EXPECT_NEAR(s.scale_x, 320.0 / 1242.0, 1e-12);
    EXPECT_NEAR(s.scale_y, 320.0 / 375.0, 1e-12);
    EXPECT_EQ(s.pad_y, 0.0);
    EXPECT_THROW(ComputeInputTransform({0, 375}, {320, 320}, YoloResize::kLetterbox),
                 std::invalid_argument);
}

TEST(Letterbox, PadsWithGray114AndKeepsTheImage) {
    cv::Mat image(100, 200, CV_8UC3, cv::Scalar(10, 20, 30));
    InputTransform t;
    const cv::Mat input = FitImageToInput(image, {64, 64}, YoloResize::kLetterbox, &t);
    ASSERT_EQ(input.size(), cv::Size(64, 64));
    EXPECT_EQ(t.pad_y, 16.0);  // 200 x 100 -> 64 x 32, 16 rows above and below
    EXPECT_EQ(input.at<cv::Vec3b>(0, 0), cv::Vec3b(114, 114, 114));
    EXPECT_EQ(input.at<cv::Vec3b>(63, 63), cv::Vec3b(114, 114, 114));
    EXPECT_EQ(input.at<cv::Vec3b>(32, 32), cv::Vec3b(10, 20, 30));
    EXPECT_EQ(input.at<cv::Vec3b>(16, 0), cv::Vec3b(10, 20, 30));
    EXPECT_EQ(input.at<cv::Vec3b>(47, 0), cv::Vec3b(10, 20, 30));
    EXPECT_EQ(input.at<cv::Vec3b>(48, 0), cv::Vec3b(114, 114, 114));
}

TEST(DecodeYolo, DarknetRowsAreNormalisedAndMapBackThroughTheLetterbox) {
    const auto& names = CocoClassNames();
    cv::Mat out(4, 85, CV_32F, cv::Scalar(0));
    // A car at input (120, 140)-(200, 180) of a 320 x 320 input.
    SetRow(&out, 0, {0.5f, 0.5f, 0.25f, 0.125f}, 0.9f, 2, 0.8f);
    // Below the threshold.
    SetRow(&out, 1, {0.2f, 0.2f, 0.1f, 0.1f}, 0.9f, 2, 0.2f);
    // The same car again, lower: suppressed by NMS.
    SetRow(&out, 2, {0.505f, 0.5f, 0.25f, 0.125f}, 0.9f, 2, 0.6f);
    // A person on the same spot: another class, kept.
    SetRow(&out, 3, {0.5f, 0.5f, 0.25f, 0.125f}, 0.9f, 0, 0.5f);

    const auto decoded = DecodeYolo(out, YoloLayout::kDarknet, names, 0.25, {320, 320});
    ASSERT_EQ(decoded.size(), 3u);
    ExpectBox(decoded[0].box, 120, 140, 200, 180);
    EXPECT_EQ(decoded[0].label, "car");
    EXPECT_NEAR(decoded[0].score, 0.8, 1e-6);  // the class column already holds obj x class

    // A 640 x 320 image letterboxed into 320 x 320: scale 0.5, 80 rows of padding above.
    const InputTransform t = ComputeInputTransform({640, 320}, {320, 320}, YoloResize::kLetterbox);
    const auto final_boxes = PostprocessYolo({out}, YoloLayout::kDarknet, names, 0.25, 0.45,
                                             {320, 320}, t, {640, 320}, 300);
    ASSERT_EQ(final_boxes.size(), 2u);
    EXPECT_EQ(final_boxes[0].label, "car");
    ExpectBox(final_boxes[0].box, 240, 120, 400, 200);
    EXPECT_EQ(final_boxes[1].label, "person");
    ExpectBox(final_boxes[1].box, 240, 120, 400, 200);

    // Stretched instead: x / 0.5, y / 1.
    const InputTransform s = ComputeInputTransform({640, 320}, {320, 320}, YoloResize::kStretch);
    const auto stretched = PostprocessYolo({out}, YoloLayout::kDarknet, names, 0.25, 0.45,
                                           {320, 320}, s, {640, 320}, 1);
    ASSERT_EQ(stretched.size(), 1u);  // max_detections
    ExpectBox(stretched[0].box, 240, 140, 400, 180);
}

TEST(DecodeYolo, YoloV5RowsMultiplyObjectnessAndAreInPixels) {
    const auto& names = CocoClassNames();
    cv::Mat out(3, 85, CV_32F, cv::Scalar(0));
    SetRow(&out, 0, {320.f, 200.f, 64.f, 32.f}, 0.5f, 7, 0.8f);  // truck, 0.4
    SetRow(&out, 1, {100.f, 100.f, 20.f, 20.f}, 0.4f, 2, 0.5f);  // 0.2 < 0.25: dropped
    SetRow(&out, 2, {500.f, 300.f, 40.f, 80.f}, 1.0f, 5, 0.3f);  // bus 0.3
    // As the [1, N, 85] blob of an ONNX model, layout from the shape.
    const int sizes[] = {1, 3, 85};
    const cv::Mat blob(3, sizes, CV_32F, out.data);
    const auto decoded = DecodeYolo(blob, YoloLayout::kAuto, names, 0.25, {640, 640});
    ASSERT_EQ(decoded.size(), 2u);
    EXPECT_EQ(decoded[0].label, "truck");
    EXPECT_NEAR(decoded[0].score, 0.4, 1e-6);
    ExpectBox(decoded[0].box, 288, 184, 352, 216);
    EXPECT_EQ(decoded[1].label, "bus");
    ExpectBox(decoded[1].box, 480, 260, 520, 340);

    // 1280 x 720 letterboxed into 640 x 640: scale 0.5, 140 rows above.
    const InputTransform t = ComputeInputTransform({1280, 720}, {640, 640}, YoloResize::kLetterbox);
    EXPECT_EQ(t.pad_y, 140.0);
    const auto mapped = PostprocessYolo({blob}, YoloLayout::kYoloV5, names, 0.25, 0.45, {640, 640},
                                        t, {1280, 720}, 300);
    ASSERT_EQ(mapped.size(), 2u);
    ExpectBox(mapped[0].box, 576, 88, 704, 152);
    ExpectBox(mapped[1].box, 960, 240, 1040, 400);
}

TEST(DecodeYolo, YoloV8ColumnsHaveNoObjectness) {
    const auto& names = CocoClassNames();
    const int candidates = 100;
    cv::Mat out(84, candidates, CV_32F, cv::Scalar(0));
    auto set = [&](int i, float cx, float cy, float w, float h, int cls, float score) {
        out.at<float>(0, i) = cx;
        out.at<float>(1, i) = cy;
        out.at<float>(2, i) = w;
        out.at<float>(3, i) = h;
        out.at<float>(4 + cls, i) = score;
    };
    set(10, 320.f, 320.f, 100.f, 50.f, 3, 0.9f);  // motorcycle
    set(11, 322.f, 320.f, 100.f, 50.f, 3, 0.7f);  // the same, suppressed
    set(50, 100.f, 400.f, 30.f, 60.f, 1, 0.3f);   // bicycle
    set(60, 100.f, 400.f, 30.f, 60.f, 1, 0.2f);   // below the threshold
    const int sizes[] = {1, 84, candidates};
    const cv::Mat blob(3, sizes, CV_32F, out.data);
    const auto decoded = DecodeYolo(blob, YoloLayout::kAuto, names, 0.25, {640, 640});
    ASSERT_EQ(decoded.size(), 3u);
    EXPECT_NEAR(decoded[0].score, 0.9, 1e-6);
    ExpectBox(decoded[0].box, 270, 295, 370, 345);

    const InputTransform identity;
    const auto kept = PostprocessYolo({blob}, YoloLayout::kYoloV8, names, 0.25, 0.45, {640, 640},
                                      identity, {640, 640}, 300);
    ASSERT_EQ(kept.size(), 2u);
    EXPECT_EQ(kept[0].label, "motorcycle");
    EXPECT_EQ(kept[1].label, "bicycle");
    ExpectBox(kept[1].box, 85, 370, 115, 430);
    // The transposed [N, 84] form decodes the same.
    const auto rows = DecodeYolo(out.t(), YoloLayout::kYoloV8, names, 0.25, {640, 640});
    ASSERT_EQ(rows.size(), 3u);
    ExpectBox(rows[0].box, 270, 295, 370, 345);
}

TEST(DecodeYolo, ShapesThatDoNotFitAreErrors) {
    const auto& names = CocoClassNames();
    EXPECT_THROW(DecodeYolo(cv::Mat(3, 80, CV_32F, cv::Scalar(0)), YoloLayout::kAuto, names, 0.25,
                            {320, 320}),
                 std::invalid_argument);
    EXPECT_THROW(DecodeYolo(cv::Mat(3, 84, CV_32F, cv::Scalar(0)), YoloLayout::kYoloV5, names, 0.25,
                            {320, 320}),
                 std::invalid_argument);
    EXPECT_THROW(DecodeYolo(cv::Mat(3, 85, CV_8U, cv::Scalar(0)), YoloLayout::kDarknet, names, 0.25,
                            {320, 320}),
                 std::invalid_argument);
}

TEST(DecodeYolo, BatchOutputsSplitByImage) {
    const int sizes[] = {2, 3, 85};
    cv::Mat blob(3, sizes, CV_32F, cv::Scalar(0));
    blob.ptr<float>()[3 * 85 + 0] = 7.0f;  // image 1, row 0, cx
    const cv::Mat second = OutputOfImage(blob, 1, 2);
    ASSERT_EQ(second.rows, 3);
    ASSERT_EQ(second.cols, 85);
    EXPECT_EQ(second.at<float>(0, 0), 7.0f);
    EXPECT_EQ(OutputOfImage(cv::Mat(6, 85, CV_32F), 1, 2).rows, 3);
    EXPECT_THROW(OutputOfImage(blob, 0, 3), std::invalid_argument);
    EXPECT_THROW(OutputOfImage(blob, 2, 2), std::invalid_argument);
}

// Brute force: repeatedly take the best remaining detection and drop every remaining one of its
// label that overlaps it by more than the threshold.
std::set<int> BruteForceNms(const std::vector<Detection2D>& d, double threshold) {
    std::vector<int> remaining(d.size());
    for (size_t i = 0; i < d.size(); ++i) remaining[i] = int(i);
    std::set<int> kept;
    while (!remaining.empty()) {
        const auto best = std::max_element(remaining.begin(), remaining.end(), [&](int a, int b) {
            return d[size_t(a)].score < d[size_t(b)].score;
        });
        const int chosen = *best;
        kept.insert(chosen);
        std::vector<int> next;
        for (int i : remaining) {
            if (i == chosen) continue;
            if (d[size_t(i)].label == d[size_t(chosen)].label &&
                Iou2D(d[size_t(i)].box, d[size_t(chosen)].box) > threshold) {
                continue;
            }
            next.push_back(i);
        }
        remaining = std::move(next);
    }
    return kept;
}

TEST(ClassWiseNms, MatchesBruteForceAndOpenCv) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> position(0.0, 200.0), size(10.0, 60.0), score(0.0, 1.0);
    const char* labels[] = {"car", "person", "truck"};
    for (int trial = 0; trial < 20; ++trial) {
        std::vector<Detection2D> detections(150);
        for (Detection2D& d : detections) {
            const double x = position(rng), y = position(rng);
            d.box = Box2D{x, y, x + size(rng), y + size(rng)};
            d.score = score(rng);
            d.label = labels[rng() % 3];
        }
        const std::vector<int> kept = ClassWiseNms(detections, 0.45);
        const std::set<int> kept_set(kept.begin(), kept.end());
        EXPECT_EQ(kept_set, BruteForceNms(detections, 0.45)) << "trial " << trial;
        for (size_t i = 1; i < kept.size(); ++i) {
            EXPECT_GE(detections[size_t(kept[i - 1])].score, detections[size_t(kept[i])].score);
        }
        // OpenCV's NMSBoxes class by class gives the same set.
        std::set<int> opencv;
        for (const char* label : labels) {
            std::vector<cv::Rect2d> boxes;
            std::vector<float> scores;
            std::vector<int> index;
            for (size_t i = 0; i < detections.size(); ++i) {
                if (detections[i].label != label) continue;
                const Box2D& b = detections[i].box;
                boxes.emplace_back(b.x1, b.y1, b.Width(), b.Height());
                scores.push_back(float(detections[i].score));
                index.push_back(int(i));
            }
            std::vector<int> keep;
            cv::dnn::NMSBoxes(boxes, scores, 0.0f, 0.45f, keep);
            for (int k : keep) opencv.insert(index[size_t(k)]);
        }
        EXPECT_EQ(kept_set, opencv) << "trial " << trial;
    }
}

TEST(YoloDetector, BadConfigurationsAreErrors) {
    Detector2DConfig none;
    EXPECT_THROW(YoloDetector{none}, std::invalid_argument);
    Detector2DConfig missing;
    missing.darknet_cfg = "/nonexistent/model.cfg";
    missing.darknet_weights = "/nonexistent/model.weights";
    try {
        YoloDetector detector(missing);
        FAIL() << "no error for a missing model";
    } catch (const DatasetError& error) {
        EXPECT_NE(std::string(error.what()).find("/nonexistent/model.cfg"), std::string::npos);
    }
    Detector2DConfig onnx;
    onnx.onnx = "/nonexistent/model.onnx";
    EXPECT_THROW(YoloDetector{onnx}, DatasetError);
}

// ---------------------------------------------------------------------------- the real model

// The cars of a KITTI frame that a 2D detector should find: 2D height >= 40 px, occlusion <= 1.
std::vector<KittiLabel> LargeCars(const std::string& frame_id) {
    const auto path = testing::SharedDir() / "data/kitti/training/label_2" / (frame_id + ".txt");
    std::vector<KittiLabel> cars;
    for (const KittiLabel& label : ReadKittiLabels(path.string())) {
        if (label.type == "Car" && label.bbox.Height() >= 40.0 && label.occlusion <= 1) {
            cars.push_back(label);
        }
    }
    return cars;
}

// The best 2D IoU of a car or truck detection with `box`, and that detection.
double BestCarIou(const std::vector<Detection2D>& detections, const Box2D& box,
                  const Detection2D** match) {
    double best = 0.0;
    *match = nullptr;
    for (const Detection2D& d : detections) {
        const std::string cls = ClassMap::Defaults().Map(d.label);
        if (cls != "car" && cls != "truck") continue;
        if (Iou2D(d.box, box) > best) {
            best = Iou2D(d.box, box);
            *match = &d;
        }
    }
    return best;
}

TEST(YoloDetector, ModelSettingsComeFromTheDarknetCfg) {
    FRUSTUM3D_REQUIRE_SHARED("models/yolo-fastest-1.1");
    const YoloDetector detector(YoloFastest());
    EXPECT_EQ(detector.config().input_width, 320);
    EXPECT_EQ(detector.config().input_height, 320);
    // The cfg's [net] has no letterbox=1: Darknet trained and runs it stretched.
    EXPECT_EQ(detector.config().resize, YoloResize::kStretch);
    EXPECT_EQ(detector.config().layout, YoloLayout::kDarknet);
    EXPECT_EQ(detector.ClassNames().size(), 80u);
}

// The large cars (2D height >= 40 px, occlusion <= 1) of the real KITTI frames (000008 is not in
// ../shared; 000003 and 000021 hold five such cars). yolo-fastest-1.1 (COCO mAP 24 %) at a 640 x
// 192 letterboxed input (KITTI's aspect ratio) finds each car of those two frames, and 13 of the 17
// large cars of all ten frames with labelled cars.
TEST(YoloDetector, FindsTheLargeCarsOfRealKittiFrames) {
    FRUSTUM3D_REQUIRE_SHARED("models/yolo-fastest-1.1");
    FRUSTUM3D_REQUIRE_SHARED("data/kitti/training/image_2");
    Detector2DConfig config = YoloFastest();
    config.input_width = 640;
    config.fit_aspect = true;
    config.resize = YoloResize::kLetterbox;
    YoloDetector detector(config);
    int cars = 0, found = 0;
    for (const std::string id : {"000001", "000002", "000003", "000004", "000021", "000114",
                                 "000134", "000142", "000217", "007347"}) {
        const auto image_path =
            testing::SharedDir() / "data/kitti/training/image_2" / (id + ".png");
        const cv::Mat image = cv::imread(image_path.string());
        ASSERT_FALSE(image.empty()) << image_path;
        const auto detections = detector.Detect({image}).front();
        for (const KittiLabel& car : LargeCars(id)) {
            const Detection2D* match = nullptr;
            const double iou = BestCarIou(detections, car.bbox, &match);
            ++cars;
            found += iou >= 0.5;
            std::cout << id << " car [" << car.bbox.x1 << ", " << car.bbox.y1 << ", " << car.bbox.x2
                      << ", " << car.bbox.y2 << "] occ " << car.occlusion;
            if (match != nullptr) {
                std::cout << " -> [" << match->box.x1 << ", " << match->box.y1 << ", "
                          << match->box.x2 << ", " << match->box.y2 << "] " << match->label << " "
                          << match->score << " IoU " << iou;
            }
            std::cout << "\n";
            if (id == "000003" || id == "000021") {
                EXPECT_GE(iou, 0.5)
                    << "frame " << id << ": car at [" << car.bbox.x1 << ", " << car.bbox.y1 << ", "
                    << car.bbox.x2 << ", " << car.bbox.y2 << "] not found";
            }
        }
    }
    EXPECT_EQ(cars, 17);
    EXPECT_GE(found, 13);
    std::cout << found << " of " << cars << " large cars found\n";
}

// The model's own setting (320 x 320 stretched) finds the cars of 000003 and 000021 too.
TEST(YoloDetector, FindsTheLargeCarsAtTheModelsOwnInput) {
    FRUSTUM3D_REQUIRE_SHARED("models/yolo-fastest-1.1");
    FRUSTUM3D_REQUIRE_SHARED("data/kitti/training/image_2");
    YoloDetector detector(YoloFastest());
    for (const std::string id : {"000003", "000021"}) {
        const auto image_path =
            testing::SharedDir() / "data/kitti/training/image_2" / (id + ".png");
        const auto detections = detector.Detect({cv::imread(image_path.string())}).front();
        for (const KittiLabel& car : LargeCars(id)) {
            const Detection2D* match = nullptr;
            EXPECT_GE(BestCarIou(detections, car.bbox, &match), 0.5)
                << "frame " << id << ": car at x " << car.bbox.x1 << " not found";
        }
    }
}

// The real nuScenes keyframe of ../shared (six 1600 x 900 cameras), points loaded.
Frame NuScenesKeyframe() {
    DatasetOptions options;
    options.version = "v1.0-sample";
    const auto dataset =
        OpenDataset("nuscenes", (testing::SharedDir() / "data/nuscenes-sample").string(), options);
    return dataset->LoadFrame(0, true);
}

TEST(DnnProposalSource, RealKittiFrameGivesMatchedCroppedProposals) {
    FRUSTUM3D_REQUIRE_SHARED("models/yolo-fastest-1.1");
    FRUSTUM3D_REQUIRE_SHARED("data/kitti/training");
    const auto dataset =
        OpenDataset("kitti", (testing::SharedDir() / "data/kitti").string(), DatasetOptions{});
    const auto& ids = dynamic_cast<const KittiDataset&>(*dataset).FrameIds();
    const size_t index = size_t(std::find(ids.begin(), ids.end(), "000021") - ids.begin());
    ASSERT_LT(index, ids.size());
    const Frame frame = dataset->LoadFrame(index, true);

    ProposalSourceOptions options;
    options.kind = ParseProposalKind("dnn");
    options.dnn = YoloFastest();
    options.dnn.input_width = 640;
    options.dnn.fit_aspect = true;
    const auto source = MakeProposalSource(options);
    EXPECT_EQ(source->Name(), "dnn");
    const std::vector<Proposal> proposals = source->Propose(frame);
    ASSERT_FALSE(proposals.empty());
    std::set<int> matched;
    for (const Proposal& p : proposals) {
        EXPECT_EQ(p.camera_index, 0);
        EXPECT_FALSE(p.detection_class.empty());
        EXPECT_GE(p.score, 0.25);
        if (p.annotation_index < 0) continue;
        matched.insert(p.annotation_index);
        ASSERT_TRUE(p.gt_box.has_value());
        EXPECT_FALSE(p.frustum_indices.empty());
    }
    // Every large car (2D height >= 40 px, occlusion <= 1) has a matched proposal.
    for (size_t a = 0; a < frame.annotations.size(); ++a) {
        const Annotation& annotation = frame.annotations[a];
        if (annotation.category != "Car" || annotation.bbox2d.Height() < 40.0 ||
            annotation.occlusion > 1) {
            continue;
        }
        EXPECT_TRUE(matched.count(int(a))) << "annotation " << annotation.token;
    }
}

TEST(DnnProposalSource, SixCameraBatchEqualsOneByOne) {
    FRUSTUM3D_REQUIRE_SHARED("models/yolo-fastest-1.1");
    FRUSTUM3D_REQUIRE_SHARED("data/nuscenes-sample");
    const Frame frame = NuScenesKeyframe();
    ASSERT_EQ(frame.cameras.size(), 6u);

    Detector2DConfig batched = YoloFastest();
    Detector2DConfig single = YoloFastest();
    single.batch = false;
    const DnnProposalSource a(batched, ClassMap::Defaults());
    const DnnProposalSource b(single, ClassMap::Defaults());
    const auto da = a.DetectFrame(frame);
    const auto db = b.DetectFrame(frame);
    ASSERT_EQ(da.size(), 6u);
    size_t total = 0;
    for (size_t c = 0; c < 6; ++c) {
        ASSERT_EQ(da[c].size(), db[c].size()) << frame.cameras[c].name;
        for (size_t i = 0; i < da[c].size(); ++i) {
            EXPECT_EQ(da[c][i].label, db[c][i].label);
            EXPECT_NEAR(da[c][i].score, db[c][i].score, 1e-4);
            EXPECT_LT(std::abs(da[c][i].box.x1 - db[c][i].box.x1), 0.05);
        }
        total += da[c].size();
    }
    EXPECT_GT(total, 0u);
    const auto proposals = a.Propose(frame);
    const int matched =
        int(std::count_if(proposals.begin(), proposals.end(),
                          [](const Proposal& p) { return p.annotation_index >= 0; }));
    std::cout << "nuScenes keyframe: " << total << " detections, " << proposals.size()
              << " proposals, " << matched << " matched to ground truth\n";
    EXPECT_GT(matched, 0);
}

TEST(DecodeReduction, LargestFactorThatKeepsTheNetworkInput) {
    Detector2DConfig config;
    config.input_width = 320;
    config.input_height = 320;
    EXPECT_EQ(DecodeReduction({1600, 900}, config), 2);  // nuScenes: 800 x 450 >= 320
    EXPECT_EQ(DecodeReduction({960, 540}, config), 1);   // 270 rows would be < 320
    EXPECT_EQ(DecodeReduction({1242, 375}, config), 1);  // KITTI
    EXPECT_EQ(DecodeReduction({5120, 2880}, config), 8);
    EXPECT_EQ(DecodeReduction({10240, 5760}, config), 8);  // libjpeg scales by 1/8 at most
    config.input_width = 640;
    config.fit_aspect = true;  // the height follows the image: 360 rows for 16:9
    EXPECT_EQ(DecodeReduction({1600, 900}, config), 2);
    EXPECT_EQ(DecodeReduction({1280, 720}, config), 2);
    EXPECT_EQ(DecodeReduction({1279, 720}, config), 1);
    config.reduced_decode = false;
    EXPECT_EQ(DecodeReduction({5120, 2880}, config), 1);
}

TEST(DnnProposalSource, ReducedDecodeFindsTheFullDecodesBoxesInFullResolutionPixels) {
    FRUSTUM3D_REQUIRE_SHARED("models/yolo-fastest-1.1");
    FRUSTUM3D_REQUIRE_SHARED("data/nuscenes-sample");
    const Frame frame = NuScenesKeyframe();
    Detector2DConfig full = YoloFastest();
    full.reduced_decode = false;
    const DnnProposalSource reduced_source(YoloFastest(), ClassMap::Defaults());
    const DnnProposalSource full_source(full, ClassMap::Defaults());
    const auto reduced = reduced_source.DetectFrame(frame);  // 1600 x 900 read at 800 x 450
    const auto reference = full_source.DetectFrame(frame);
    ASSERT_EQ(reduced.size(), 6u);
    int total = 0, found = 0;
    for (size_t c = 0; c < reduced.size(); ++c) {
        for (const Detection2D& d : reduced[c]) {
            ++total;
            EXPECT_GE(d.box.x1, 0.0);
            EXPECT_LE(d.box.x2, frame.cameras[c].camera.width);
            EXPECT_LE(d.box.y2, frame.cameras[c].camera.height);
            double best = 0.0;
            for (const Detection2D& r : reference[c]) {
                if (r.label == d.label) best = std::max(best, Iou2D(d.box, r.box));
            }
            found += best >= 0.8;
        }
    }
    // The network sees nearly the same 320 x 320 input either way: the boxes are the same up to
    // the resampling, and scaled back to full-resolution pixels (a missing scale would give IoU
    // ~0.25).
    ASSERT_GT(total, 0);
    EXPECT_GE(found, 0.8 * total) << found << " of " << total;
    const Detector2DTimes times = reduced_source.Times();
    EXPECT_EQ(times.frames, 1);
    EXPECT_EQ(times.images, 6);
    EXPECT_GT(times.network, 0.0);
    EXPECT_GT(times.decode, 0.0);
    EXPECT_NE(reduced_source.TimesSummary().find("network"), std::string::npos);
    std::cout << "reduced: " << reduced_source.TimesSummary()
              << "\nfull:    " << full_source.TimesSummary() << "\n";
}

TEST(MakeProposalSource, EveryKind) {
    EXPECT_EQ(ParseProposalKind("gt"), ProposalKind::kGroundTruth);
    EXPECT_EQ(ParseProposalKind("file"), ProposalKind::kFile);
    EXPECT_EQ(ParseProposalKind("dnn"), ProposalKind::kDnn);
    EXPECT_THROW(ParseProposalKind("yolo"), std::invalid_argument);
    ProposalSourceOptions options;
    EXPECT_EQ(MakeProposalSource(options)->Name(), "gt");
    options.kind = ProposalKind::kFile;
    const auto dir = testing::ScratchDir("make_proposal_source");
    options.file.path = dir.string();
    EXPECT_EQ(MakeProposalSource(options)->Name(), "file");
    options.class_map = "Van";
    EXPECT_THROW(MakeProposalSource(options), std::invalid_argument);
    options.class_map.clear();
    options.file.path = (dir / "absent.json").string();
    EXPECT_THROW(MakeProposalSource(options), DatasetError);
    options.kind = ProposalKind::kDnn;
    options.dnn.onnx = (dir / "absent.onnx").string();
    EXPECT_THROW(MakeProposalSource(options), DatasetError);
}

TEST(DnnProposalSource, MissingImageIsAnError) {
    FRUSTUM3D_REQUIRE_SHARED("models/yolo-fastest-1.1");
    Frame frame;
    frame.token = "f";
    CameraView view;
    view.name = "image_2";
    view.image_path = "/nonexistent/000001.png";
    view.camera.width = 100;
    view.camera.height = 100;
    frame.cameras.push_back(view);
    const DnnProposalSource source(YoloFastest(), ClassMap::Defaults());
    try {
        source.Propose(frame);
        FAIL() << "no error for a missing image";
    } catch (const DatasetError& error) {
        EXPECT_NE(std::string(error.what()).find("/nonexistent/000001.png"), std::string::npos);
        EXPECT_NE(std::string(error.what()).find("missing"), std::string::npos);
    }
}

// An image of another size than its calibration, read in full and read reduced.
TEST(DnnProposalSource, ImageOfTheWrongSizeIsAnError) {
    FRUSTUM3D_REQUIRE_SHARED("models/yolo-fastest-1.1");
    const auto dir = testing::ScratchDir("dnn_wrong_size");
    const std::string path = (dir / "image.jpg").string();
    ASSERT_TRUE(cv::imwrite(path, cv::Mat(700, 1300, CV_8UC3, cv::Scalar(90, 90, 90))));
    for (const int width : {1300, 1400}) {  // 1300 x 600 read whole; 1400 x 800 read at 1/2
        Frame frame;
        frame.token = "f";
        CameraView view;
        view.name = "CAM_FRONT";
        view.image_path = path;
        view.camera.width = width;
        view.camera.height = width == 1300 ? 600 : 800;
        frame.cameras.push_back(view);
        const DnnProposalSource source(YoloFastest(), ClassMap::Defaults());
        try {
            source.Propose(frame);
            FAIL() << "no error for an image of the wrong size";
        } catch (const DatasetError& error) {
            const std::string what = error.what();
            EXPECT_NE(what.find(path), std::string::npos) << what;
            EXPECT_NE(what.find("calibration says " + std::to_string(width)), std::string::npos)
                << what;
            EXPECT_EQ(what.find("1/2") != std::string::npos, width == 1400) << what;
        }
    }
}

}  // namespace
}  // namespace frustum3d
