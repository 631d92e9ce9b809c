// The simulator: known answers of the ray caster and the renderer on an isolated car, the detector
// on simulated returns, the written dataset through the project's loader (tokens, counts,
// visibility) and determinism (a detector trained and tested on simulated scenes, and the sweeps'
// motion through the workflow: tests/workflows/test_synth_workflows.cpp).
//
// Labels beside unit (tests/CMakeLists.txt; gtest patterns, ':' between):
// ctest-label slow: SynthWriter.EverySeedWritesADataset

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "frustum3d/core/detector/detector.hpp"
#include "frustum3d/core/geometry/transform.hpp"
#include "frustum3d/core/tracking/scan_motion.hpp"
#include "frustum3d/datasets/nuscenes.hpp"
#include "frustum3d/datasets/nuscenes_schema.hpp"
#include "frustum3d/io/errors.hpp"
#include "frustum3d/io/files.hpp"
#include "frustum3d/proposals/proposal.hpp"
#include "frustum3d/synth/lidar.hpp"
#include "frustum3d/synth/render.hpp"
#include "frustum3d/synth/writer.hpp"
#include "testing_support.hpp"

namespace frustum3d::synth {
namespace {

namespace fs = std::filesystem;

/// Flat ground, a wide road, nothing but one car 10 m ahead of the ego (yaw `car_yaw`).
Scene IsolatedCar(double car_yaw, uint64_t seed) {
    Scene scene;
    scene.road.lanes_each_way = 3;
    scene.road.parking_left = scene.road.parking_right = 2.4;
    SceneObject car = MakeObject("vehicle.car", seed);
    car.attribute = "vehicle.parked";
    car.start = {10.0 + 0.943713, -2.0};  // 10 m ahead of the LiDAR, one lane to the right
    car.yaw = car_yaw;
    scene.objects.push_back(car);
    return scene;
}

Transform EgoToLidar() {
    return MakeTransform(NuScenesLidarTranslation(), NuScenesLidarRotation());
}

/// Distance from a point to the surface of the nearest part (negative inside).
double DistanceToParts(const Snapshot& snapshot, const Eigen::Vector3d& p) {
    double best = 1e9;
    for (const Part& part : snapshot.parts) {
        const double c = std::cos(part.yaw), s = std::sin(part.yaw);
        const Eigen::Vector3d r = p - part.center;
        const Eigen::Vector3d local(c * r.x() + s * r.y(), -s * r.x() + c * r.y(), r.z());
        const Eigen::Vector3d q = local.cwiseAbs() - part.half;
        const double outside = q.cwiseMax(0.0).norm();
        const double inside = std::min(q.maxCoeff(), 0.0);
        best = std::min(best, std::abs(outside + inside));
    }
    return best;
}

TEST(SynthScene, EveryObjectModelLiesInsideItsBoxAndHasItsClassShape) {
    for (const char* category :
         {"vehicle.car", "vehicle.truck", "vehicle.bus.rigid", "human.pedestrian.adult",
          "vehicle.bicycle", "movable_object.trafficcone", "movable_object.barrier"}) {
        for (uint64_t seed = 1; seed <= 5; ++seed) {
            const SceneObject o = MakeObject(category, seed);
            ASSERT_FALSE(o.parts.empty()) << category;
            for (const Part& part : o.parts) {
                // Parts are upright boxes at yaw 0 in the object's frame: inside the annotation
                // box (bottom on the ground, the margin elsewhere).
                EXPECT_LE(std::abs(part.center.x()) + part.half.x(), o.l / 2 + 1e-9) << category;
                EXPECT_LE(std::abs(part.center.y()) + part.half.y(), o.w / 2 + 1e-9) << category;
                EXPECT_GE(part.center.z() - part.half.z(), -o.h / 2 - 1e-9) << category;
                EXPECT_LE(part.center.z() + part.half.z(), o.h / 2 + 1e-9) << category;
            }
        }
    }
    EXPECT_GT(MakeObject("movable_object.barrier", 1).w, MakeObject("movable_object.barrier", 1).l);
    EXPECT_GT(MakeObject("vehicle.bicycle", 1).h, 1.5);  // with its rider
    EXPECT_LT(MakeObject("movable_object.trafficcone", 1).l, 0.6);
    EXPECT_THROW(MakeObject("vehicle.tram", 1), std::invalid_argument);
}

TEST(SynthScene, CyclistsRideAndRoadWorksStandWithoutAttributes) {
    int riding = 0, parked = 0, cones = 0, barriers = 0;
    for (uint64_t seed = 1; seed <= 6; ++seed) {
        const Scene scene = GenerateScene(seed);
        for (const SceneObject& o : scene.objects) {
            const double speed = o.velocity.norm();
            if (o.category == "vehicle.bicycle") {
                const bool rider = o.attribute == "cycle.with_rider";
                EXPECT_TRUE(rider || o.attribute == "cycle.without_rider") << o.attribute;
                // A rider moves along the heading; a parked bicycle stands.
                if (rider) {
                    EXPECT_GT(speed, 2.0);
                    EXPECT_GT(o.velocity.dot(Eigen::Vector2d(std::cos(o.yaw), std::sin(o.yaw))),
                              0.99 * speed);
                } else {
                    EXPECT_EQ(speed, 0.0);
                }
                (rider ? riding : parked) += 1;
            } else if (o.category.rfind("movable_object.", 0) == 0) {
                EXPECT_TRUE(o.attribute.empty()) << o.attribute;  // nuScenes gives them none
                EXPECT_EQ(speed, 0.0);
                (o.category == "movable_object.barrier" ? barriers : cones) += 1;
            }
        }
    }
    EXPECT_GT(riding, 10);
    EXPECT_GT(parked, 10);
    EXPECT_GT(cones, 10);
    EXPECT_GT(barriers, 10);
}

// Cars parked along the kerb face the traffic of their side of the road (right-hand traffic:
// +x for y < 0), as lane traffic does, with about one in ten the other way.
TEST(SynthScene, KerbParkedCarsFaceTheirSidesTraffic) {
    int with_traffic = 0, against = 0;
    for (uint64_t seed = 1; seed <= 8; ++seed) {
        for (const SceneObject& o : GenerateScene(seed).objects) {
            if (o.attribute != "vehicle.parked" || std::abs(std::sin(o.yaw)) > 0.5) continue;
            const bool forward = std::cos(o.yaw) > 0.0;
            ((o.start.y() < 0.0) == forward ? with_traffic : against) += 1;
        }
    }
    ASSERT_GT(with_traffic + against, 50);
    EXPECT_GT(with_traffic, 5 * against);
    EXPECT_GT(against, 0);
}

// Bays: the car points into its bay (towards its kerb) mostly, and a diagonal bay opens towards
// its side's traffic (right-hand: +x on the right, y < 0), so a nose-in car there points with it.
TEST(SynthScene, BayParkedCarsMostlyPointIntoTheirBay) {
    // Diagonal bays (more than 0.45 rad off the road's normal: bay angles under 1.12 rad) and
    // near-perpendicular ones (within 0.2 rad of it) counted apart, nose in and tail in.
    int diagonal_in = 0, diagonal_out = 0, square_in = 0, square_out = 0, with_traffic = 0;
    for (uint64_t seed = 1; seed <= 16; ++seed) {
        for (const SceneObject& o : GenerateScene(seed).objects) {
            if (o.attribute != "vehicle.parked" || std::abs(std::sin(o.yaw)) < 0.7) continue;
            const bool into_bay = (std::sin(o.yaw) > 0.0) == (o.start.y() > 0.0);
            const double off_normal = std::asin(std::min(1.0, std::abs(std::cos(o.yaw))));
            if (off_normal > 0.45) {
                (into_bay ? diagonal_in : diagonal_out) += 1;
                // Nose in, it points along its side's traffic (or, tail in, against it).
                const bool along = (std::cos(o.yaw) > 0.0) == (o.start.y() < 0.0);
                with_traffic += along == into_bay;
            } else if (off_normal < 0.2) {
                (into_bay ? square_in : square_out) += 1;
            }
        }
    }
    ASSERT_GT(diagonal_in + diagonal_out, 30);
    ASSERT_GT(square_in + square_out, 30);
    EXPECT_GT(diagonal_in, 5 * diagonal_out);  // one in ten backs in
    EXPECT_GT(diagonal_out, 0);
    EXPECT_EQ(with_traffic, diagonal_in + diagonal_out);
    EXPECT_GT(square_in, square_out);      // two in three nose first
    EXPECT_LT(square_in, 4 * square_out);  // but many back in
}

TEST(SynthLidar, RaysHitTheCarWhereItsSurfacesAre) {
    const Scene scene = IsolatedCar(0.0, 3);
    const Snapshot snapshot = SceneAt(scene, 0.0);
    const Transform T_road_lidar = scene.EgoPose(0.0) * EgoToLidar();
    const Eigen::Vector3d origin = T_road_lidar.translation();
    const RayCaster caster(scene, snapshot, origin, 80.0);

    // Exact answers: the rear face of the body straight ahead, the ground below.
    const Part& body = snapshot.parts[0];
    const Eigen::Vector3d rear(body.center.x() - body.half.x(), body.center.y(), body.center.z());
    const RayHit hit = caster.Cast((rear - origin).normalized());
    ASSERT_TRUE(hit.hit);
    EXPECT_EQ(hit.owner, 0);
    EXPECT_NEAR(hit.t, (rear - origin).norm(), 1e-9);
    EXPECT_NEAR(hit.normal.x(), -1.0, 1e-12);
    const RayHit down = caster.Cast(Eigen::Vector3d(0.0, 0.6, -0.8));
    ASSERT_TRUE(down.hit);
    EXPECT_EQ(down.owner, kOwnerGround);
    EXPECT_NEAR(down.t, origin.z() / 0.8, 1e-9);
    EXPECT_FALSE(caster.Cast(Eigen::Vector3d(0.0, 0.0, 1.0)).hit);  // the sky

    // A whole sweep with noise: the car's returns lie on its parts (within 4 sigma of the range
    // noise) and on the side facing the sensor, inside the annotation box.
    LidarConfig config;
    const LidarSweep sweep = CastLidar(scene, snapshot, T_road_lidar, config, 11);
    const Box3D box = scene.ObjectBox(0, 0.0);
    int on_car = 0, on_surface = 0, in_box = 0, facing = 0;
    for (Eigen::Index i = 0; i < sweep.points.cols(); ++i) {
        if (sweep.owner[size_t(i)] != 0) continue;
        ++on_car;
        const Eigen::Vector3d p = T_road_lidar * sweep.points.col(i).cast<double>();
        on_surface += DistanceToParts(snapshot, p) < 4 * config.range_noise;
        in_box += BoxContains(box, p);
        facing += p.x() < box.center.x() + 0.5 * box.l - 0.5;  // the front is hidden
    }
    EXPECT_GT(on_car, 150);  // HDL-32E: ~23 cm rows, ~6 cm columns at 10 m
    EXPECT_EQ(on_surface, on_car);
    EXPECT_EQ(in_box, on_car);
    EXPECT_EQ(facing, on_car);
    // Every return is within range and carries its ring.
    for (size_t i = 0; i < sweep.ring.size(); ++i) ASSERT_LT(sweep.ring[i], config.beams);
    EXPECT_EQ(CountPointsInBox(sweep.points, Box3D{}), 0);
}

TEST(SynthRender, AnIsolatedCarIsFullyVisibleAndOccludedOnesAreNot) {
    Scene scene = IsolatedCar(0.3, 4);
    const Transform T_road_cam =
        scene.EgoPose(0.0) * MakeTransform(NuScenesCameraRigs()[0].translation,
                                           NuScenesCameraRotation(NuScenesCameraRigs()[0].yaw_deg));
    CameraModel camera;
    const NuScenesCameraRig& rig = NuScenesCameraRigs()[0];
    camera.K << rig.f, 0, rig.cx, 0, rig.f, rig.cy, 0, 0, 1;
    camera.T_road_cam = T_road_cam;
    Renderer renderer(camera.width, camera.height);
    std::vector<ObjectPixels> pixels(1);
    renderer.Render(scene, SceneAt(scene, 0.0), camera, &pixels);
    EXPECT_GT(pixels[0].total, 10000);
    EXPECT_EQ(pixels[0].visible, pixels[0].total);

    // A wall between the camera and the car hides its lower part.
    Part wall;
    wall.center = {6.0, -2.0, 0.6};
    wall.half = {0.1, 3.0, 0.6};
    wall.material = Material::kWall;
    scene.statics.push_back(wall);
    pixels.assign(1, {});
    renderer.Render(scene, SceneAt(scene, 0.0), camera, &pixels);
    EXPECT_GT(pixels[0].total, 10000);
    EXPECT_LT(pixels[0].visible, pixels[0].total * 7 / 10);
    EXPECT_GT(pixels[0].visible, 0);
}

// The root cause of a crash (issue 18): on nearly level ground the column where a row's rays
// meet the ground, -a / b, is far outside int's range; converted unclamped it became INT_MIN and
// reached memset. Every camera of the rig, on ground tilted by 1e-13..1e-6 either way.
TEST(SynthRender, NearlyLevelGroundStaysInsideTheImage) {
    for (const double slope : {1e-13, -1e-13, 1e-10, -1e-10, 1e-7, -1e-7, 1e-6}) {
        for (const bool along : {false, true}) {
            Scene scene = IsolatedCar(0.3, 4);
            (along ? scene.terrain.gx : scene.terrain.gy) = slope;
            const Snapshot snapshot = SceneAt(scene, 0.0);
            // A level ego: the ego pose tilts with the ground, which hides the slope.
            Transform T_road_ego = Transform::Identity();
            T_road_ego.translation() = scene.EgoPose(0.0).translation();
            for (const NuScenesCameraRig& rig : NuScenesCameraRigs()) {
                CameraModel camera;
                camera.K << rig.f, 0, rig.cx, 0, rig.f, rig.cy, 0, 0, 1;
                camera.T_road_cam = T_road_ego * MakeTransform(rig.translation,
                                                               NuScenesCameraRotation(rig.yaw_deg));
                Renderer renderer(camera.width, camera.height);
                std::vector<ObjectPixels> pixels(1);
                renderer.Render(scene, snapshot, camera, &pixels);
                ASSERT_LE(pixels[0].visible, pixels[0].total) << rig.channel << " " << slope;
                // The top row is sky and the bottom row ground, whatever the tiny slope.
                const std::vector<uint8_t>& image = renderer.image();
                EXPECT_LT(image.front(), 16) << rig.channel << " " << slope;
                EXPECT_GE(image.back(), 16) << rig.channel << " " << slope;
            }
        }
    }
}

// Property: the simulator writes a dataset for every seed (issue 18 crashed for many). The CI
// scale; the full one (50 seeds x 10 scenes x 10 samples) is in the closing note.
TEST(SynthWriter, EverySeedWritesADataset) {
    const fs::path dir = testing::ScratchDir("synth_every_seed");
    SynthOptions options;
    options.threads = 2;
    for (uint64_t seed = 1; seed <= 12; ++seed) {
        options.seed = seed;
        options.num_scenes = 10;
        options.samples_per_scene = 2;
        options.write_images = seed <= 3;
        const SynthSummary summary = WriteSyntheticNuScenes(dir.string(), options);
        EXPECT_EQ(summary.samples, 20) << "seed " << seed;
        EXPECT_GT(summary.annotations, 0) << "seed " << seed;
    }
}

TEST(SynthDetector, ObserveClustersTheCarsReturns) {
    for (const double yaw : {0.0, 0.8, -1.9}) {
        const Scene scene = IsolatedCar(yaw, 5);
        const Snapshot snapshot = SceneAt(scene, 0.0);
        const Transform T_road_lidar = scene.EgoPose(0.0) * EgoToLidar();
        const LidarSweep sweep = CastLidar(scene, snapshot, T_road_lidar, LidarConfig{}, 12);
        const int returns = int(std::count(sweep.owner.begin(), sweep.owner.end(), 0));
        // The car in the LiDAR frame and the front camera as the loader would build them.
        Box3D box = scene.ObjectBox(0, 0.0);
        const Transform T_lidar_road = T_road_lidar.inverse(Eigen::Isometry);
        box.center = T_lidar_road * box.center;
        box.yaw = TransformYaw(T_lidar_road.linear(), box.yaw);
        const NuScenesCameraRig& rig = NuScenesCameraRigs()[0];
        PinholeCamera camera;
        camera.K << rig.f, 0, rig.cx, 0, rig.f, rig.cy, 0, 0, 1;
        camera.width = kNuScenesImageWidth;
        camera.height = kNuScenesImageHeight;
        camera.T_cam_lidar =
            MakeTransform(rig.translation, NuScenesCameraRotation(rig.yaw_deg)).inverse() *
            EgoToLidar();
        const auto box2d = ProjectBoxToImage(box, camera);
        ASSERT_TRUE(box2d);
        DetectorConfig config;
        config.features.esf.samples = 500;
        const Detector detector(config);
        const auto observations = detector.Observe(sweep.points, {camera}, {{0, *box2d, 1.0}});
        ASSERT_EQ(observations.size(), 1u);
        EXPECT_FALSE(observations[0].fallback);
        EXPECT_GE(observations[0].cluster_points, int(0.9 * returns)) << "yaw " << yaw;
        EXPECT_LE(observations[0].cluster_points, int(1.1 * returns)) << "yaw " << yaw;
        EXPECT_LT((observations[0].centroid - box.center).head<2>().norm(), 0.5 * box.l);
    }
}

/// Every file of a folder tree, by relative path.
std::map<std::string, std::string> ReadTree(const fs::path& root) {
    std::map<std::string, std::string> files;
    for (const auto& entry : fs::recursive_directory_iterator(root)) {
        if (entry.is_regular_file()) {
            files[fs::relative(entry.path(), root).string()] = ReadFile(entry.path().string());
        }
    }
    return files;
}

nlohmann::json Table(const fs::path& dir, const std::string& name) {
    return nlohmann::json::parse(ReadFile((dir / "v1.0-synth" / (name + ".json")).string()));
}

class SynthDataset : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        // ctest runs each test in its own process, possibly at once: one folder per process.
        dir_ = new fs::path(testing::ScratchDir("synth_dataset_" + std::to_string(::getpid())));
        SynthOptions options;
        options.seed = 21;
        options.num_scenes = 2;
        options.samples_per_scene = 4;
        options.threads = 2;
        WriteSyntheticNuScenes(dir_->string(), options);
    }
    static void TearDownTestSuite() { delete dir_; }
    static fs::path* dir_;
};
fs::path* SynthDataset::dir_ = nullptr;

TEST_F(SynthDataset, TheLoaderReadsItAndEveryTokenResolves) {
    DatasetOptions options;
    options.version = "v1.0-synth";
    const NuScenesDataset dataset(dir_->string(), options);
    EXPECT_EQ(dataset.SceneNames(), (std::vector<std::string>{"synth-0000", "synth-0001"}));
    ASSERT_EQ(dataset.NumFrames(), 8u);
    const NuScenesTableCounts& counts = dataset.Counts();
    EXPECT_EQ(counts.sample_data, 8u * 7u);
    EXPECT_EQ(counts.keyframe_sample_data, 8u * 7u);
    EXPECT_EQ(counts.category, 32u);
    EXPECT_EQ(counts.log, 2u);
    std::set<std::string> categories;
    for (size_t i = 0; i < dataset.NumFrames(); ++i) {
        const Frame frame = dataset.LoadFrame(i);
        EXPECT_EQ(frame.cameras.size(), 6u);
        EXPECT_GT(frame.points.cols(), 15000);
        EXPECT_GT(frame.annotations.size(), 10u);
        for (const CameraView& camera : frame.cameras) EXPECT_TRUE(fs::exists(camera.image_path));
        for (const Annotation& a : frame.annotations) {
            categories.insert(a.category);
            EXPECT_GE(a.visibility, 1);
            // nuScenes gives cones and barriers no attribute, every other object one.
            const bool movable = a.category.rfind("movable_object.", 0) == 0;
            EXPECT_EQ(a.attributes.size(), movable ? 0u : 1u) << a.category;
        }
    }
    EXPECT_TRUE(categories.count("vehicle.car"));
    EXPECT_TRUE(categories.count("human.pedestrian.adult"));
    EXPECT_TRUE(categories.count("vehicle.bicycle"));
    // The train / val split of splits.json.
    DatasetOptions train = options;
    train.split = "train";
    EXPECT_EQ(NuScenesDataset(dir_->string(), train).SceneNames(),
              std::vector<std::string>{"synth-0000"});

    // The links the loader does not follow: prev / next chains and the instances' ends.
    std::map<std::string, nlohmann::json> annotations;
    for (const auto& a : Table(*dir_, "sample_annotation")) annotations[a["token"]] = a;
    for (const auto& [token, a] : annotations) {
        for (const char* link : {"prev", "next"}) {
            const std::string other = a[link];
            if (other.empty()) continue;
            ASSERT_TRUE(annotations.count(other)) << token << " " << link;
            EXPECT_EQ(annotations[other][std::string(link) == "prev" ? "next" : "prev"], token);
            EXPECT_EQ(annotations[other]["instance_token"], a["instance_token"]);
        }
    }
    size_t chained = 0;
    for (const auto& instance : Table(*dir_, "instance")) {
        std::string token = instance["first_annotation_token"];
        int n = 1;
        while (!annotations.at(token)["next"].get<std::string>().empty()) {
            token = annotations.at(token)["next"];
            ++n;
        }
        EXPECT_EQ(token, instance["last_annotation_token"]);
        EXPECT_EQ(n, instance["nbr_annotations"]);
        chained += size_t(n);
    }
    EXPECT_EQ(chained, annotations.size());
    std::set<std::string> samples, data;
    for (const auto& s : Table(*dir_, "sample")) samples.insert(s["token"].get<std::string>());
    for (const auto& d : Table(*dir_, "sample_data")) data.insert(d["token"].get<std::string>());
    for (const auto& s : Table(*dir_, "sample")) {
        for (const char* link : {"prev", "next"}) {
            const std::string other = s[link];
            EXPECT_TRUE(other.empty() || samples.count(other));
        }
    }
    for (const auto& d : Table(*dir_, "sample_data")) {
        for (const char* link : {"prev", "next"}) {
            const std::string other = d[link];
            EXPECT_TRUE(other.empty() || data.count(other));
        }
    }
}

TEST_F(SynthDataset, NumLidarPtsIsTheRecountUpToTheGround) {
    DatasetOptions options;
    options.version = "v1.0-synth";
    const NuScenesDataset dataset(dir_->string(), options);
    int boxes = 0, with_points = 0, total = 0, recount = 0;
    std::map<int, int> visibility;
    for (size_t i = 0; i < dataset.NumFrames(); ++i) {
        const Frame frame = dataset.LoadFrame(i);
        const Points global = (frame.T_global_lidar.cast<float>() * frame.points).eval();
        for (const Annotation& a : frame.annotations) {
            // Raising the bottom by 15 cm leaves out the ground under the box; widening the box
            // by 5 sigma of the range noise takes in every return of the object.
            Box3D raised = a.box_global;
            raised.h -= 0.15;
            raised.center.z() += 0.075;
            Box3D wide = a.box_global;
            wide.w += 0.2, wide.l += 0.2, wide.h += 0.2;
            EXPECT_LE(CountPointsInBox(global, raised), a.num_lidar_pts) << a.token;
            EXPECT_GE(CountPointsInBox(global, wide), a.num_lidar_pts) << a.token;
            ++boxes;
            with_points += a.num_lidar_pts > 0;
            total += a.num_lidar_pts;
            recount += CountPointsInBox(global, a.box_global);
            ++visibility[a.visibility];
        }
    }
    EXPECT_GT(with_points, boxes / 3);
    EXPECT_NEAR(double(recount), double(total), 0.1 * total);
    // Some objects are hidden, some in full view.
    EXPECT_GT(visibility[4], 0);
    EXPECT_GT(visibility[1], 0);
}

TEST(SynthWriter, TheSameSeedGivesTheSameBytes) {
    SynthOptions options;
    options.num_scenes = 1;
    options.samples_per_scene = 2;
    options.seed = 5;
    const fs::path a = testing::ScratchDir("synth_seed_a"), b = testing::ScratchDir("synth_seed_b"),
                   c = testing::ScratchDir("synth_seed_c");
    WriteSyntheticNuScenes(a.string(), options);
    options.threads = 2;  // parallel samples write the same bytes
    WriteSyntheticNuScenes(b.string(), options);
    options.seed = 6;
    WriteSyntheticNuScenes(c.string(), options);
    const auto files_a = ReadTree(a), files_b = ReadTree(b), files_c = ReadTree(c);
    // Sample files, 13 tables, splits.json and StagedFolder's marker.
    EXPECT_EQ(files_a.size(), 1u * 2u * 7u + 15u);
    EXPECT_TRUE(files_a == files_b);
    int differ = 0;
    for (const auto& [name, bytes] : files_a)
        differ += !files_c.count(name) || files_c.at(name) != bytes;
    EXPECT_GT(differ, 10);
    options.num_scenes = 0;
    EXPECT_THROW(WriteSyntheticNuScenes(a.string(), options), std::invalid_argument);
}

TEST(SynthWriter, SweepsChainBeforeEachKeyframeAndShowTheTrafficsMotion) {
    SynthOptions options;
    options.num_scenes = 1;
    options.samples_per_scene = 3;
    options.sweeps_per_sample = 4;
    options.write_images = false;
    options.threads = 2;
    const fs::path root = testing::ScratchDir("synth_sweeps");
    WriteSyntheticNuScenes(root.string(), options);
    DatasetOptions open;
    open.version = options.version;
    open.past_scans.max_scans = 9;
    const NuScenesDataset dataset(root.string(), open);
    EXPECT_EQ(dataset.Counts().sample_data, 3u * (7u + 4u));
    EXPECT_EQ(dataset.Counts().keyframe_sample_data, 3u * 7u);
    for (size_t f = 0; f < dataset.NumFrames(); ++f) {
        const Frame frame = dataset.LoadFrame(f);
        // The four sweeps 0.05 s apart, then (from the second keyframe on) the keyframe 0.5 s
        // before and that keyframe's newest sweep at exactly 0.55 s, the oldest max_age takes.
        const std::vector<int64_t> ages =
            f == 0 ? std::vector<int64_t>{50000, 100000, 150000, 200000}
                   : std::vector<int64_t>{50000, 100000, 150000, 200000, 500000, 550000};
        ASSERT_EQ(frame.past_scans.size(), ages.size()) << "frame " << f;
        for (size_t i = 0; i < ages.size(); ++i) {
            const PastScan& scan = frame.past_scans[i];
            EXPECT_EQ(frame.timestamp - scan.timestamp, ages[i]) << f << " " << i;
            EXPECT_GT(scan.points.cols(), 10000);
            EXPECT_EQ(scan.lidar_path.find("/sweeps/") != std::string::npos, ages[i] != 500000);
        }
        // The ego moves between the scans: their poses differ, by the ego's speed.
        EXPECT_FALSE(frame.past_scans[0].T_global_lidar.isApprox(frame.T_global_lidar, 1e-12) &&
                     frame.past_scans[3].T_global_lidar.isApprox(frame.T_global_lidar, 1e-12));
    }
    // The sweeps show each annotated car's motion (tests/workflows/test_synth_workflows.cpp).
    const Frame frame = dataset.LoadFrame(2);
    // A sweep file that is absent (a keyframe-only copy) ends the chain there, without an error.
    fs::remove(frame.past_scans[2].lidar_path);
    EXPECT_EQ(dataset.LoadFrame(2).past_scans.size(), 2u);
    EXPECT_EQ(dataset.LoadFrame(2, false).past_scans.size(), 6u);  // no points: no file read
    options.sweeps_per_sample = 10;
    EXPECT_THROW(WriteSyntheticNuScenes(root.string(), options), std::invalid_argument);
}

TEST(SynthWriter, AFailedSampleWriteIsRethrownWithAnyThreadCount) {
    // A regular file where the samples/ folder should be: every sample file write fails.
    const fs::path root = testing::ScratchDir("synth_write_failure");
    WriteFileAtomic((root / "samples").string(), "not a folder");
    SynthOptions options;
    options.num_scenes = 2;
    options.samples_per_scene = 2;
    options.write_images = false;
    for (const int threads : {1, 3}) {
        options.threads = threads;
        EXPECT_THROW(WriteSyntheticNuScenes(root.string(), options), DatasetError) << threads;
    }
}

TEST(SynthWriter, PngFilesAreValid) {
    std::vector<uint8_t> pixels(7 * 3);
    for (size_t i = 0; i < pixels.size(); ++i) pixels[i] = uint8_t(i < 10 ? 5 : i);
    const std::string png = EncodePalettePng(pixels, 7, 3, Palette());
    EXPECT_EQ(png.substr(1, 3), "PNG");
    EXPECT_EQ(png.substr(png.size() - 8, 4), "IEND");
    EXPECT_THROW(EncodePalettePng(pixels, 8, 3, Palette()), std::invalid_argument);
}

}  // namespace
}  // namespace frustum3d::synth
