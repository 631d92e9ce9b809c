// Detection files (KITTI, COCO JSON), class maps, the file proposal source and the matching of
// detector proposals to the ground truth.

#include <gtest/gtest.h>

#include <fstream>

#include "frustum3d/core/detector/detector.hpp"
#include "frustum3d/io/errors.hpp"
#include "frustum3d/io/files.hpp"
#include "frustum3d/proposals/detection_files.hpp"
#include "frustum3d/proposals/proposal_source.hpp"
#include "io_support.hpp"
#include "testing_support.hpp"

namespace frustum3d {
namespace {

using testing::DatasetErrorOf;

bool Contains(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

PinholeCamera ForwardCamera() { return testing::ForwardCamera(500.0, 640, 480); }

Annotation Car(const std::string& token, double x, double y) {
    Annotation a;
    a.token = token;
    a.category = "vehicle.car";
    a.detection_class = "car";
    a.box.center = Eigen::Vector3d(x, y, 0.0);
    a.box.w = 1.8;
    a.box.l = 4.0;
    a.box.h = 1.5;
    a.num_lidar_pts = 100;
    return a;
}

// One camera, two cars ahead (one left, one right) and a few points on each.
Frame TwoCarFrame() {
    Frame frame;
    frame.dataset = "nuscenes";
    frame.token = "sample-1";
    CameraView view;
    view.name = "CAM_FRONT";
    view.camera = ForwardCamera();
    view.image_path = "/data/samples/CAM_FRONT/frame_0001.jpg";
    view.token = "sd-front-1";
    frame.cameras.push_back(view);
    frame.annotations.push_back(Car("left", 12.0, 3.0));
    frame.annotations.push_back(Car("right", 15.0, -3.0));
    frame.points.resize(3, 6);
    frame.points << 12.0f, 12.2f, 11.8f, 15.0f, 15.2f, 40.0f,  //
        3.0f, 3.1f, 2.9f, -3.0f, -3.1f, 20.0f,                 //
        0.0f, 0.2f, -0.2f, 0.0f, 0.3f, 0.0f;
    return frame;
}

Box2D GtBox(const Frame& frame, size_t annotation) {
    return *ProjectBoxToImage(frame.annotations[annotation].box, frame.cameras[0].camera);
}

Box2D Shifted(const Box2D& b, double dx) { return {b.x1 + dx, b.y1, b.x2 + dx, b.y2}; }

// ---------------------------------------------------------------------------------- class map

TEST(ClassMap, DefaultsCoverCocoAndKitti) {
    const ClassMap map = ClassMap::Defaults();
    EXPECT_EQ(map.Map("car"), "car");
    EXPECT_EQ(map.Map("truck"), "truck");
    EXPECT_EQ(map.Map("bus"), "bus");
    EXPECT_EQ(map.Map("motorcycle"), "motorcycle");
    EXPECT_EQ(map.Map("motorbike"), "motorcycle");
    EXPECT_EQ(map.Map("bicycle"), "bicycle");
    EXPECT_EQ(map.Map("person"), "pedestrian");
    EXPECT_EQ(map.Map("Car"), "car");
    EXPECT_EQ(map.Map("Pedestrian"), "pedestrian");
    EXPECT_EQ(map.Map("Cyclist"), "bicycle");
    EXPECT_EQ(map.Map("Truck"), "truck");
    EXPECT_EQ(map.Map("traffic_cone"), "traffic_cone");
    EXPECT_EQ(map.Map("Van"), "");
    EXPECT_EQ(map.Map("dog"), "");
    EXPECT_EQ(map.Map("CAR"), "");  // case-sensitive
}

TEST(ClassMap, SpecOverridesAddsAndDrops) {
    const ClassMap map = ClassMap::FromSpec(" Van = car, person=, train=bus ,,");
    EXPECT_EQ(map.Map("Van"), "car");
    EXPECT_EQ(map.Map("person"), "");
    EXPECT_EQ(map.Map("train"), "bus");
    EXPECT_EQ(map.Map("car"), "car");
    EXPECT_EQ(ClassMap::FromSpec("").Entries().size(), ClassMap::Defaults().Entries().size());
    EXPECT_THROW(ClassMap::FromSpec("Van"), std::invalid_argument);
    EXPECT_THROW(ClassMap::FromSpec("=car"), std::invalid_argument);
    try {
        ClassMap::FromSpec("Van=lorry");
        FAIL();
    } catch (const std::invalid_argument& error) {
        EXPECT_TRUE(Contains(error.what(), "Van=lorry"));
        EXPECT_TRUE(Contains(error.what(), "lorry"));
    }
}

TEST(ClassMap, CocoCategories) {
    ASSERT_EQ(CocoClassNames().size(), 80u);
    EXPECT_EQ(CocoClassNames()[2], "car");
    EXPECT_EQ(CocoClassNames()[7], "truck");
    EXPECT_EQ(CocoClassNames()[79], "toothbrush");
    EXPECT_EQ(CocoCategoryId("person"), 1);
    EXPECT_EQ(CocoCategoryId("car"), 3);
    EXPECT_EQ(CocoCategoryId("bus"), 6);
    EXPECT_EQ(CocoCategoryId("truck"), 8);
    EXPECT_EQ(CocoCategoryId("toothbrush"), 90);
    EXPECT_EQ(CocoCategoryId("lorry"), -1);
    EXPECT_EQ(CocoCategoryName(4), "motorcycle");
    EXPECT_EQ(CocoCategoryName(12), "");
    for (size_t i = 0; i < 80; ++i) {
        EXPECT_EQ(CocoCategoryName(CocoCategoryId(CocoClassNames()[i])), CocoClassNames()[i]);
    }
}

// ------------------------------------------------------------------------------- file formats

std::vector<Detection2D> SomeDetections() {
    return {{{10.25, 20.5, 110.0, 80.125}, 0.9, "Car"},
            {{300.0, 100.0, 340.0, 200.0}, 0.4567, "Pedestrian"},
            {{0.0, 0.0, 5.0, 5.0}, 0.01, "Misc"}};
}

void ExpectSame(const std::vector<Detection2D>& a, const std::vector<Detection2D>& b) {
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].label, b[i].label);
        EXPECT_NEAR(a[i].score, b[i].score, 1e-4);
        EXPECT_NEAR(a[i].box.x1, b[i].box.x1, 1e-4);
        EXPECT_NEAR(a[i].box.y1, b[i].box.y1, 1e-4);
        EXPECT_NEAR(a[i].box.x2, b[i].box.x2, 1e-4);
        EXPECT_NEAR(a[i].box.y2, b[i].box.y2, 1e-4);
    }
}

TEST(DetectionFiles, KittiRoundTrip) {
    const auto dir = testing::ScratchDir("kitti_detections");
    const std::string path = (dir / "000008.txt").string();
    WriteKittiDetections(path, SomeDetections());
    ExpectSame(ReadKittiDetections(path), SomeDetections());
    // A line without a score (a label file) scores 1; DontCare is no detection.
    WriteFileAtomic(path,
                    "Car 0.00 0 -1.58 587.01 173.33 614.12 200.12 1.65 1.67 3.64 -0.65 1.71 46.70 "
                    "-1.59\nDontCare -1 -1 -10 0 0 10 10 -1 -1 -1 -1000 -1000 -1000 -10\n");
    const auto labels = ReadKittiDetections(path);
    ASSERT_EQ(labels.size(), 1u);
    EXPECT_EQ(labels[0].score, 1.0);
    EXPECT_THROW(WriteKittiDetections(path, {{{0, 0, 1, 1}, 0.5, "traffic light"}}),
                 std::invalid_argument);
}

TEST(DetectionFiles, KittiMalformedLineNamesFileAndLine) {
    const auto dir = testing::ScratchDir("kitti_detections_bad");
    const std::string path = (dir / "000001.txt").string();
    WriteFileAtomic(path,
                    "Car -1 -1 -10 1 2 3 4 -1 -1 -1 -1000 -1000 -1000 -10 0.5\n"
                    "Car -1 -1 -10 1 2 x 4 -1 -1 -1 -1000 -1000 -1000 -10 0.5\n");
    const std::string message = DatasetErrorOf([&] { ReadKittiDetections(path); });
    EXPECT_TRUE(Contains(message, path)) << message;
    EXPECT_TRUE(Contains(message, "line 2")) << message;
    WriteFileAtomic(path, "Car 1 2 3\n");
    EXPECT_TRUE(Contains(DatasetErrorOf([&] { ReadKittiDetections(path); }), "line 1"));
    EXPECT_TRUE(Contains(DatasetErrorOf([&] { ReadKittiDetections((dir / "nope.txt").string()); }),
                         "missing"));
}

TEST(DetectionFiles, CocoRoundTrip) {
    const auto dir = testing::ScratchDir("coco_detections");
    const std::string path = (dir / "results.json").string();
    std::vector<Detection2D> coco = {{{10.25, 20.5, 110.0, 80.125}, 0.9, "car"},
                                     {{300.0, 100.0, 340.0, 200.0}, 0.5, "person"},
                                     {{1.0, 2.0, 3.0, 4.0}, 0.3, "traffic_cone"}};
    WriteCocoDetections(path, {{"000008.png", coco}, {"a.jpg", {coco[1]}}});
    const CocoDetections read = ReadCocoDetections(path);
    ASSERT_EQ(read.by_image.size(), 2u);
    ExpectSame(read.by_image.at("000008.png"), coco);
    ExpectSame(read.by_image.at("a.jpg"), {coco[1]});
    // Written with COCO category ids where the name has one.
    const std::string text = ReadFile(path);
    EXPECT_TRUE(Contains(text, "\"category_id\": 3"));
    WriteCocoDetections(path, {{"sd-token", coco}}, true);
    EXPECT_TRUE(Contains(ReadFile(path), "sample_data_token"));
    ExpectSame(ReadCocoDetections(path).by_image.at("sd-token"), coco);
}

TEST(DetectionFiles, CocoIdsAndNumericImages) {
    const auto dir = testing::ScratchDir("coco_ids");
    const std::string path = (dir / "results.json").string();
    WriteFileAtomic(path,
                    R"([{"image_id": 8, "category_id": 3, "bbox": [1, 2, 10, 20], "score": 0.75},
                        {"image_id": "000021", "category_id": 8, "bbox": [0, 0, 1, 1], "score": 1}])");
    const CocoDetections read = ReadCocoDetections(path);
    ASSERT_EQ(read.by_image.count("8"), 1u);
    ASSERT_EQ(read.by_image.count("21"), 1u);
    const Detection2D& d = read.by_image.at("8").front();
    EXPECT_EQ(d.label, "car");
    EXPECT_EQ(d.box.x2, 11.0);
    EXPECT_EQ(d.box.y2, 22.0);
    EXPECT_EQ(read.by_image.at("21").front().label, "truck");
    EXPECT_EQ(NormalizeImageKey("000008"), "8");
    EXPECT_EQ(NormalizeImageKey("000"), "0");
    EXPECT_EQ(NormalizeImageKey("000008.png"), "000008.png");
}

TEST(DetectionFiles, CocoErrorsNameFileAndEntry) {
    const auto dir = testing::ScratchDir("coco_bad");
    const std::string path = (dir / "results.json").string();
    auto error_of = [&](const std::string& text) {
        WriteFileAtomic(path, text);
        return DatasetErrorOf([&] { ReadCocoDetections(path); });
    };
    std::string message = error_of("[{\"image_id\": 1, ");
    EXPECT_TRUE(Contains(message, path)) << message;
    EXPECT_TRUE(Contains(message, "malformed JSON")) << message;
    EXPECT_TRUE(Contains(error_of("{\"image_id\": 1}"), "not a JSON array"));
    const std::string ok =
        R"({"image_id": 1, "category_id": 3, "bbox": [1, 2, 3, 4], "score": 0.5})";
    message = error_of("[" + ok + R"(, {"image_id": 1, "category_id": 3, "score": 0.5}])");
    EXPECT_TRUE(Contains(message, "entry 1")) << message;
    EXPECT_TRUE(Contains(message, "bbox")) << message;
    EXPECT_TRUE(Contains(error_of(R"([{"category_id": 3, "bbox": [1, 2, 3, 4], "score": 0.5}])"),
                         "no image_id"));
    EXPECT_TRUE(Contains(
        error_of(R"([{"image_id": 1, "category_id": 12, "bbox": [1, 2, 3, 4], "score": 0.5}])"),
        "not a COCO category"));
    EXPECT_TRUE(Contains(
        error_of(R"([{"image_id": 1, "category_id": 3, "bbox": [1, 2, -3, 4], "score": 0.5}])"),
        "negative"));
    EXPECT_TRUE(Contains(
        error_of(R"([{"image_id": 1, "category_id": 3, "bbox": [1, 2, 3, 4], "score": 1.5}])"),
        "not in [0, 1]"));
    EXPECT_TRUE(Contains(error_of(R"([{"image_id": 1, "bbox": [1, 2, 3, 4], "score": 0.5}])"),
                         "no category"));
    EXPECT_TRUE(Contains(DatasetErrorOf([&] { ReadCocoDetections((dir / "nope.json").string()); }),
                         "nope.json"));
}

// ------------------------------------------------------------------ matching to ground truth

TEST(MatchProposals, GreedyByScoreWithIouThreshold) {
    const Frame frame = TwoCarFrame();
    const Box2D left = GtBox(frame, 0), right = GtBox(frame, 1);
    auto proposal = [&](const Box2D& box, double score) {
        Proposal p;
        p.camera_index = 0;
        p.box2d = box;
        p.score = score;
        p.detection_class = "car";
        return p;
    };
    std::vector<Proposal> proposals = {
        proposal(Shifted(left, 2.0), 0.6),    // a duplicate of the left car, lower score
        proposal(left, 0.9),                  // the left car
        proposal(right, 0.3),                 // the right car
        proposal(Shifted(right, 400.0), 0.8)  // nothing there
    };
    ASSERT_GE(Iou2D(Shifted(left, 2.0), left), 0.5);
    EXPECT_EQ(MatchProposalsToGroundTruth(frame, &proposals), 2);
    EXPECT_EQ(proposals[1].annotation_index, 0);  // the higher score took the left car
    EXPECT_EQ(proposals[1].annotation_token, "left");
    ASSERT_TRUE(proposals[1].gt_box.has_value());
    EXPECT_NEAR(proposals[1].gt_box->center.x(), 12.0, 1e-12);
    EXPECT_EQ(proposals[1].num_lidar_pts, 100);
    EXPECT_EQ(proposals[0].annotation_index, -1);  // the duplicate is a false positive
    EXPECT_FALSE(proposals[0].gt_box.has_value());
    EXPECT_EQ(proposals[2].annotation_index, 1);
    EXPECT_EQ(proposals[3].annotation_index, -1);

    // Below the IoU threshold: no match.
    const double width = left.Width();
    std::vector<Proposal> off = {proposal(Shifted(left, 0.5 * width), 0.9)};
    ASSERT_LT(Iou2D(off[0].box2d, left), 0.5);
    EXPECT_EQ(MatchProposalsToGroundTruth(frame, &off), 0);
    GtMatchConfig loose;
    loose.min_iou = 0.3;
    EXPECT_EQ(MatchProposalsToGroundTruth(frame, &off, loose), 1);
    // Class-aware matching.
    std::vector<Proposal> person = {proposal(left, 0.9)};
    person[0].detection_class = "pedestrian";
    GtMatchConfig same;
    same.same_class = true;
    EXPECT_EQ(MatchProposalsToGroundTruth(frame, &person, same), 0);
    EXPECT_EQ(MatchProposalsToGroundTruth(frame, &person), 1);
}

TEST(ProposalsFromDetections, MapsClipsCropsAndMatches) {
    const Frame frame = TwoCarFrame();
    const Box2D left = GtBox(frame, 0);
    std::vector<std::vector<Detection2D>> per_camera = {{
        {left, 0.9, "car"},
        {{600.0, 400.0, 700.0, 500.0}, 0.8, "truck"},  // clipped to the image
        {{10.0, 10.0, 50.0, 50.0}, 0.7, "dog"},        // unmapped: dropped
        {{700.0, 10.0, 750.0, 50.0}, 0.7, "car"},      // outside the image: dropped
        {{10.0, 10.0, 50.0, 50.0}, 0.05, "person"},    // below min_score
    }};
    DetectionProposalConfig config;
    config.min_score = 0.1;
    const auto proposals = ProposalsFromDetections(frame, per_camera, ClassMap::Defaults(), config);
    ASSERT_EQ(proposals.size(), 2u);
    EXPECT_EQ(proposals[0].detection_class, "car");
    EXPECT_EQ(proposals[0].camera_name, "CAM_FRONT");
    EXPECT_EQ(proposals[0].sample_token, "sample-1");
    EXPECT_EQ(proposals[0].score, 0.9);
    EXPECT_EQ(proposals[0].annotation_index, 0);
    EXPECT_EQ(proposals[0].frustum_indices, (std::vector<int>{0, 1, 2}));
    EXPECT_EQ(proposals[1].detection_class, "truck");
    EXPECT_EQ(proposals[1].box2d.x2, 640.0);
    EXPECT_EQ(proposals[1].box2d.y2, 480.0);
    EXPECT_EQ(proposals[1].annotation_index, -1);
    EXPECT_THROW(ProposalsFromDetections(frame, {}, ClassMap::Defaults()), std::invalid_argument);
}

// ------------------------------------------------------------------------- the file source

class OneFrameDataset : public Dataset {
  public:
    explicit OneFrameDataset(Frame frame) : frame_(std::move(frame)) {}
    std::string Name() const override { return "nuscenes"; }
    std::vector<std::string> SceneNames() const override { return {"scene"}; }
    size_t NumFrames() const override { return 1; }
    Frame LoadFrame(size_t, bool) const override { return frame_; }

  private:
    Frame frame_;
};

TEST(FileProposalSource, CocoByFileNameAndToken) {
    const Frame frame = TwoCarFrame();
    const auto dir = testing::ScratchDir("file_source_coco");
    const std::string path = (dir / "results.json").string();
    WriteCocoDetections(path, {{"frame_0001.jpg", {{GtBox(frame, 0), 0.9, "car"}}},
                               {"other.jpg", {{GtBox(frame, 1), 0.8, "car"}}}});
    DetectionFileOptions options;
    options.path = path;
    const FileProposalSource source(options, ClassMap::Defaults());
    EXPECT_EQ(source.Name(), "file");
    auto proposals = source.Propose(frame);
    ASSERT_EQ(proposals.size(), 1u);
    EXPECT_EQ(proposals[0].annotation_token, "left");
    // other.jpg is in no frame of the dataset.
    const std::string message =
        DatasetErrorOf([&] { source.CheckDataset(OneFrameDataset(frame)); });
    EXPECT_TRUE(Contains(message, path)) << message;
    EXPECT_TRUE(Contains(message, "other.jpg")) << message;

    WriteCocoDetections(path, {{"sd-front-1", {{GtBox(frame, 1), 0.8, "person"}}}}, true);
    const FileProposalSource by_token(options, ClassMap::FromSpec("person=car"));
    EXPECT_NO_THROW(by_token.CheckDataset(OneFrameDataset(frame)));
    proposals = by_token.Propose(frame);
    ASSERT_EQ(proposals.size(), 1u);
    EXPECT_EQ(proposals[0].detection_class, "car");
    EXPECT_EQ(proposals[0].annotation_token, "right");
}

TEST(FileProposalSource, KittiDirectory) {
    Frame frame = TwoCarFrame();
    frame.cameras[0].token = "000008";
    const auto dir = testing::ScratchDir("file_source_kitti");
    DetectionFileOptions options;
    options.path = dir.string();
    const FileProposalSource source(options, ClassMap::Defaults());
    // No file for the image: an error naming the file looked for, unless missing_is_empty.
    std::string message = DatasetErrorOf([&] { source.Propose(frame); });
    EXPECT_TRUE(Contains(message, (dir / "000008.txt").string())) << message;
    EXPECT_TRUE(Contains(DatasetErrorOf([&] { source.CheckDataset(OneFrameDataset(frame)); }),
                         "000008.txt"));
    options.missing_is_empty = true;
    EXPECT_TRUE(FileProposalSource(options, ClassMap::Defaults()).Propose(frame).empty());

    WriteKittiDetections((dir / "000008.txt").string(),
                         {{GtBox(frame, 1), 0.7, "Car"}, {GtBox(frame, 0), 0.6, "Van"}});
    const auto proposals = source.Propose(frame);
    ASSERT_EQ(proposals.size(), 1u);  // Van is not mapped
    EXPECT_EQ(proposals[0].annotation_token, "right");
    EXPECT_NEAR(proposals[0].score, 0.7, 1e-9);
    EXPECT_EQ(proposals[0].frustum_indices, (std::vector<int>{3, 4}));
}

TEST(FileProposalSource, MissingPathsAndWrongFormats) {
    const auto dir = testing::ScratchDir("file_source_paths");
    DetectionFileOptions options;
    options.path = (dir / "absent.json").string();
    EXPECT_TRUE(
        Contains(DatasetErrorOf([&] { FileProposalSource(options, ClassMap()); }), "absent.json"));
    options.path = dir.string();
    options.format = DetectionFileFormat::kCocoJson;
    EXPECT_THROW(FileProposalSource(options, ClassMap()), DatasetError);
    WriteFileAtomic((dir / "x.json").string(), "[]");
    options.path = (dir / "x.json").string();
    options.format = ParseDetectionFileFormat("kitti");
    EXPECT_THROW(FileProposalSource(options, ClassMap()), DatasetError);
    EXPECT_THROW(ParseDetectionFileFormat("yaml"), std::invalid_argument);
}

TEST(GtProposalSource, IsGenerateGtProposals) {
    const Frame frame = TwoCarFrame();
    const GtProposalSource source;
    const auto proposals = source.Propose(frame);
    const auto direct = GenerateGtProposals(frame);
    ASSERT_EQ(proposals.size(), direct.size());
    ASSERT_EQ(proposals.size(), 2u);
    EXPECT_EQ(proposals[0].annotation_token, "left");
    EXPECT_EQ(proposals[0].frustum_indices, direct[0].frustum_indices);
}

TEST(DetectionScore, TwoDScoreTimesClusterQuality) {
    ObjectObservation observation;
    observation.cluster_points = 90;
    EXPECT_NEAR(DetectionScore(0.8, observation), 0.8 * 0.9, 1e-12);
    observation.fallback = true;
    EXPECT_NEAR(DetectionScore(0.8, observation), 0.8 * 0.9 * 0.5, 1e-12);
    observation.empty = true;
    EXPECT_NEAR(DetectionScore(0.8, observation), 0.008, 1e-12);
    // Monotone in the cluster size and saturating below the 2D score.
    ObjectObservation small, large;
    small.cluster_points = 5;
    large.cluster_points = 5000;
    EXPECT_LT(DetectionScore(0.5, small), DetectionScore(0.5, large));
    EXPECT_LT(DetectionScore(0.5, large), 0.5);
}

}  // namespace
}  // namespace frustum3d
