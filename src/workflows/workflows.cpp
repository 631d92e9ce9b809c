#include "frustum3d/workflows/workflows.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <numeric>
#include <random>
#include <set>
#include <stdexcept>

#include "frustum3d/core/base/parallel.hpp"
#include "frustum3d/core/base/text.hpp"
#include "frustum3d/core/base/timer.hpp"
#include "frustum3d/datasets/nuscenes.hpp"

namespace frustum3d {
namespace {

TimeSummary Summarize(const std::vector<double>& values) {
    TimeSummary s;
    if (values.empty()) return s;
    s.mean = std::accumulate(values.begin(), values.end(), 0.0) / double(values.size());
    double squared = 0.0;
    for (double v : values) squared += (v - s.mean) * (v - s.mean);
    s.std = std::sqrt(squared / double(values.size()));
    return s;
}

}  // namespace

std::string InstanceFilter::Describe() const {
    if (!paper) return "default (>= 1 LiDAR point, visible 2D box)";
    return "paper (visibility level >= " + std::to_string(paper_min_visibility) +
           " (KITTI: occlusion 0), >= " + std::to_string(paper_min_object_points) +
           " frustum points after ground removal)";
}

ObservationStore StoreOfObjects(const DetectorConfig& config, const TrainingRecord& source,
                                int shard, int shards, std::vector<ObjectRecord>* objects) {
    ObservationStore store;
    store.config = config;
    store.source = source;
    store.shard = shard;
    store.shards = shards;
    store.objects.reserve(objects->size());
    store.samples.reserve(objects->size());
    for (ObjectRecord& o : *objects) {
        store.objects.push_back({o.scene, o.sample_token, o.annotation_token, o.camera,
                                 o.detection_class, int64_t(o.frame_index),
                                 int64_t(o.object_index)});
        store.samples.push_back(std::move(o.sample));
    }
    return store;
}

std::set<std::string> ScenesOfShard(std::vector<std::string> scenes, int shard, int shards) {
    if (shards < 1 || shard < 0 || shard >= shards) {
        throw std::invalid_argument("shard " + std::to_string(shard) + "/" +
                                    std::to_string(shards) + ": expected 0 <= K < N");
    }
    std::sort(scenes.begin(), scenes.end());
    std::set<std::string> kept;
    for (size_t i = 0; i < scenes.size(); ++i) {
        if (int(i % size_t(shards)) == shard) kept.insert(scenes[i]);
    }
    return kept;
}

CollectResult CollectObjects(const Dataset& dataset, const Detector& detector,
                             const GtProposalConfig& proposal_config, const InstanceFilter& filter,
                             int threads, const std::function<void(size_t, size_t)>& progress,
                             const ProposalFunction& propose, const CollectOptions& options) {
    const Stopwatch watch;
    const std::set<std::string> shard_scenes =
        ScenesOfShard(dataset.SceneNames(), options.shard, options.shards);
    const size_t frames = dataset.NumFrames();
    std::vector<std::vector<ObjectRecord>> per_frame(frames);
    std::vector<StageTimes> times(frames);
    std::vector<char> visited(frames, 0);
    std::vector<int> proposals_formed(frames, 0), no_points(frames, 0), paper_dropped(frames, 0),
        unmatched(frames, 0), no_model(frames, 0);
    GtProposalConfig config = proposal_config;
    config.crop_frustums = false;  // the detector crops (and times) the frustums itself

    ParallelFor(
        frames, threads,
        [&](size_t f) {
            if (options.shards > 1 && !shard_scenes.count(dataset.LoadFrame(f, false).scene)) {
                return;
            }
            visited[f] = 1;
            const Frame frame = dataset.LoadFrame(f, true);
            std::vector<Proposal> proposals =
                propose ? propose(frame) : GenerateGtProposals(frame, config);
            proposals_formed[f] = int(proposals.size());
            if (propose) {
                const auto matched =
                    std::partition(proposals.begin(), proposals.end(), [&](const Proposal& p) {
                        return p.annotation_index >= 0 &&
                               size_t(p.annotation_index) < frame.annotations.size();
                    });
                unmatched[f] = int(proposals.end() - matched);
                proposals.erase(matched, proposals.end());
            }
            std::vector<Proposal2D> inputs;
            std::vector<const Proposal*> kept;
            for (const Proposal& proposal : proposals) {
                const Annotation& a = frame.annotations[proposal.annotation_index];
                if (!detector.Serves(a.detection_class)) {
                    ++no_model[f];
                    continue;
                }
                const int points =
                    a.num_lidar_pts >= 0 ? a.num_lidar_pts : CountPointsInBox(frame.points, a.box);
                if (points < 1) {
                    ++no_points[f];
                    continue;
                }
                if (filter.paper) {
                    const bool fully_visible = frame.dataset == "kitti"
                                                   ? a.occlusion == 0
                                                   : a.visibility >= filter.paper_min_visibility;
                    if (!fully_visible) {
                        ++paper_dropped[f];
                        continue;
                    }
                }
                inputs.push_back(
                    {proposal.camera_index, proposal.box2d, proposal.score, a.detection_class});
                kept.push_back(&proposal);
            }
            std::vector<PinholeCamera> cameras;
            for (const CameraView& view : frame.cameras) cameras.push_back(view.camera);
            // Training may describe any candidate: each one's outline is made whole.
            FrameContext context = DetectorContextOf(frame);
            context.every_candidate_outline = true;
            std::vector<ObjectObservation> observations =
                detector.Observe(frame.points, cameras, inputs, &times[f], nullptr, context);
            for (size_t i = 0; i < kept.size(); ++i) {
                if (filter.paper &&
                    observations[i].object_points < filter.paper_min_object_points) {
                    ++paper_dropped[f];
                    continue;
                }
                const Proposal& p = *kept[i];
                const Annotation& a = frame.annotations[p.annotation_index];
                ObjectRecord record;
                record.frame_index = f;
                record.scene = frame.scene;
                record.timestamp = frame.timestamp;
                record.sample_token = frame.token;
                record.camera = p.camera_name;
                record.annotation_token = a.token;
                record.instance_token = a.instance_token.empty() ? a.token : a.instance_token;
                record.detection_class = a.detection_class;
                record.box2d = p.box2d;
                record.gt_box = a.box;
                record.num_lidar_pts = a.num_lidar_pts;
                record.visibility = a.visibility;
                record.object_index = per_frame[f].size();
                if (options.samples_only) {
                    record.sample = detector.Sample(observations[i], a.box);
                    record.sample.detection_class = a.detection_class;
                } else {
                    record.observation = std::move(observations[i]);
                }
                per_frame[f].push_back(std::move(record));
            }
        },
        progress);

    CollectResult result;
    result.frames = int(std::count(visited.begin(), visited.end(), 1));
    for (size_t f = 0; f < frames; ++f) {
        result.times.Add(times[f]);
        result.proposals += proposals_formed[f];
        result.dropped_no_points += no_points[f];
        result.dropped_paper_filter += paper_dropped[f];
        result.dropped_unmatched += unmatched[f];
        result.dropped_no_model += no_model[f];
        for (ObjectRecord& record : per_frame[f]) result.objects.push_back(std::move(record));
    }
    result.seconds = watch.Seconds();
    return result;
}

TrainTimes TrainDetector(const std::vector<const ObjectRecord*>& train,
                         const std::vector<TrainingSample>& extra, Detector* detector) {
    if (train.empty()) throw std::invalid_argument("training: no training objects");
    // Fit(observations, boxes) is Fit of their samples: the same model either way.
    TrainTimes times;
    const Stopwatch watch;
    std::vector<TrainingSample> samples;
    samples.reserve(train.size() + extra.size());
    for (const ObjectRecord* record : train) {
        samples.push_back(detector->Sample(record->observation, record->gt_box));
    }
    samples.insert(samples.end(), extra.begin(), extra.end());
    detector->Fit(samples, &times.features_fit_s, &times.regression_fit_s);
    times.total_s = watch.Seconds();
    return times;
}

TrainTimes TrainDetector(const std::vector<const ObjectRecord*>& train, Detector* detector) {
    return TrainDetector(train, {}, detector);
}

namespace {

// Metrics by distance band, by camera and within 50 m.
void AddBreakdowns(const std::vector<const ObjectRecord*>& objects, const std::vector<Box3D>& truth,
                   const std::vector<Box3D>& predicted, EvalResult* result) {
    std::map<std::string, std::vector<size_t>> cameras;
    constexpr size_t kBands = std::size(kDistanceBandEdges);
    std::vector<std::vector<size_t>> bands(kBands);
    std::vector<size_t> near, dense;
    for (size_t i = 0; i < objects.size(); ++i) {
        if (result->detections[i].cluster_points >= kDenseClusterPoints) dense.push_back(i);
        cameras[objects[i]->camera].push_back(i);
        const double distance = truth[i].center.head<2>().norm();
        size_t band = 0;
        while (band + 1 < kBands && distance >= kDistanceBandEdges[band + 1]) ++band;
        bands[band].push_back(i);
        if (distance < 50.0) near.push_back(i);
    }
    auto group = [&](const std::string& name, const std::vector<size_t>& members) {
        MetricsGroup g;
        g.name = name;
        std::vector<Box3D> t, p;
        for (const size_t i : members) {
            t.push_back(truth[i]);
            p.push_back(predicted[i]);
            g.fallbacks += result->detections[i].fallback;
        }
        g.metrics = ComputeBoxMetrics(t, p);
        return g;
    };
    for (size_t b = 0; b < kBands; ++b) {
        const std::string lo = std::to_string(int(kDistanceBandEdges[b]));
        const std::string name =
            b + 1 < kBands ? lo + "-" + std::to_string(int(kDistanceBandEdges[b + 1])) : lo + "+";
        result->by_distance.push_back(group(name, bands[b]));
    }
    for (const auto& [name, members] : cameras) result->by_camera.push_back(group(name, members));
    result->within_50m = group("within 50 m", near);
    result->dense = group(">= " + std::to_string(kDenseClusterPoints) + " points", dense);
}

}  // namespace

EvalResult EvaluateDetector(const Detector& detector,
                            const std::vector<const ObjectRecord*>& objects,
                            const StageTimes& collect_times) {
    EvalResult result;
    std::vector<Box3D> truth, predicted;
    std::vector<double> frustum, ground, segmentation, features, regression, total;
    for (const ObjectRecord* record : objects) {
        Detection detection = detector.Regress(record->observation, 1.0);
        truth.push_back(record->gt_box);
        predicted.push_back(detection.box);
        result.fallbacks += detection.fallback;
        result.empties += detection.empty;
        const int right = RightCandidate(record->observation.candidates, record->gt_box);
        result.right_cluster.push_back(right < 0 ? -1 : int(right == detection.candidate));
        result.right_cluster_possible += right >= 0;
        result.right_cluster_chosen += right >= 0 && right == detection.candidate;
        const ObjectTimes& t = detection.times;
        frustum.push_back(t.frustum_ms);
        ground.push_back(t.ground_ms);
        segmentation.push_back(t.segmentation_ms);
        features.push_back(t.features_ms);
        regression.push_back(t.regression_ms);
        total.push_back(double(t.frustum_ms) + t.ground_ms + t.segmentation_ms + t.features_ms +
                        t.regression_ms);
        result.detections.push_back(std::move(detection));
    }
    result.metrics = ComputeBoxMetrics(truth, predicted);
    AddBreakdowns(objects, truth, predicted, &result);
    result.frustum = Summarize(frustum);
    result.ground = Summarize(ground);
    result.segmentation = Summarize(segmentation);
    result.features = Summarize(features);
    result.regression = Summarize(regression);
    result.total = Summarize(total);
    if (collect_times.frames > 0) {
        result.ground_fit_per_frame_ms = collect_times.ground_fit_ms / collect_times.frames;
        result.projection_per_frame_ms = collect_times.projection_ms / collect_times.frames;
    }
    return result;
}

ObjectSplit SplitRandomly(const std::vector<ObjectRecord>& objects, double train_fraction,
                          uint64_t seed) {
    std::vector<size_t> order(objects.size());
    std::iota(order.begin(), order.end(), 0);
    // A hand-rolled Fisher-Yates over mt19937_64 keeps the split identical on every standard
    // library (std::shuffle's use of the engine is unspecified).
    std::mt19937_64 rng(seed);
    for (size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng() % i]);
    const size_t n_train = size_t(std::llround(train_fraction * double(objects.size())));
    ObjectSplit split;
    for (size_t i = 0; i < order.size(); ++i) {
        (i < n_train ? split.train : split.test).push_back(&objects[order[i]]);
    }
    return split;
}

ObjectSplit SplitByScene(const std::vector<ObjectRecord>& objects,
                         const std::vector<std::string>& train_scenes,
                         const std::vector<std::string>& test_scenes) {
    const std::set<std::string> train(train_scenes.begin(), train_scenes.end());
    const std::set<std::string> test(test_scenes.begin(), test_scenes.end());
    for (const std::string& scene : train) {
        if (test.count(scene)) {
            throw std::invalid_argument("scene '" + scene +
                                        "' is in both the train and test scenes");
        }
    }
    ObjectSplit split;
    for (const ObjectRecord& object : objects) {
        if (train.count(object.scene)) split.train.push_back(&object);
        if (test.count(object.scene)) split.test.push_back(&object);
    }
    if (split.train.empty())
        throw std::invalid_argument("scene split: no objects in the train scenes");
    if (split.test.empty())
        throw std::invalid_argument("scene split: no objects in the test scenes");
    return split;
}

ObjectSplit SplitByTime(const std::vector<ObjectRecord>& objects, double train_fraction, int gap) {
    return SplitByTime(AllObjects(objects), train_fraction, gap);
}

ObjectSplit SplitByTime(const std::vector<const ObjectRecord*>& objects, double train_fraction,
                        int gap) {
    if (!(train_fraction > 0.0 && train_fraction < 1.0)) {
        throw std::invalid_argument("time split: the train fraction must be in (0, 1)");
    }
    if (gap < 0) throw std::invalid_argument("time split: the gap must be >= 0");
    // Each scene's samples in time order (frame order breaks ties, e.g. KITTI's zero stamps).
    std::map<std::string, std::set<std::pair<int64_t, size_t>>> samples;
    for (const ObjectRecord* o : objects) samples[o->scene].insert({o->timestamp, o->frame_index});
    std::map<std::pair<std::string, size_t>, int> side;  // (scene, frame) -> 0 train, 1 test
    for (const auto& [scene, frames] : samples) {
        const int n = int(frames.size());
        const int train = int(std::floor(train_fraction * n));
        int k = 0;
        for (const auto& [time, frame] : frames) {
            side[{scene, frame}] = k < train ? 0 : (k < train + gap ? -1 : 1);
            ++k;
        }
    }
    ObjectSplit split;
    for (const ObjectRecord* o : objects) {
        const int s = side.at({o->scene, o->frame_index});
        if (s == 0) split.train.push_back(o);
        if (s == 1) split.test.push_back(o);
    }
    if (split.train.empty()) throw std::invalid_argument("time split: no training objects");
    if (split.test.empty()) {
        throw std::invalid_argument(
            "time split: no test objects (fewer samples than the split "
            "and the gap need)");
    }
    return split;
}

SceneLists ResolveSceneSplit(const Dataset& dataset, const std::vector<std::string>& train,
                             const std::vector<std::string>& test) {
    const std::vector<std::string> scenes = dataset.SceneNames();
    const std::set<std::string> have(scenes.begin(), scenes.end());
    SceneLists lists{train, test};
    if (lists.train.empty() && lists.test.empty()) {
        for (const auto& s : NuScenesOfficialSplit("mini_train"))
            if (have.count(s)) lists.train.push_back(s);
        for (const auto& s : NuScenesOfficialSplit("mini_val"))
            if (have.count(s)) lists.test.push_back(s);
        if (lists.train.empty() || lists.test.empty()) {
            throw std::invalid_argument(
                "--protocol scene: the dataset does not hold the official mini_train and mini_val "
                "scenes; give --train-scenes and --test-scenes (scenes here: " +
                Join(scenes) + ")");
        }
    }
    for (const auto* list : {&lists.train, &lists.test}) {
        for (const auto& s : *list) {
            if (!have.count(s)) {
                throw std::invalid_argument("--protocol scene: scene '" + s +
                                            "' is not in the dataset (scenes: " + Join(scenes) +
                                            ")");
            }
        }
    }
    return lists;
}

std::vector<const ObjectRecord*> AllObjects(const std::vector<ObjectRecord>& objects) {
    std::vector<const ObjectRecord*> all;
    for (const ObjectRecord& object : objects) all.push_back(&object);
    return all;
}

std::vector<const ObjectRecord*> ServedObjects(const Detector& detector,
                                               const std::vector<const ObjectRecord*>& objects,
                                               std::map<std::string, int>* unserved) {
    std::vector<const ObjectRecord*> served;
    for (const ObjectRecord* o : objects) {
        if (detector.Serves(o->detection_class)) {
            served.push_back(o);
        } else if (unserved != nullptr) {
            ++(*unserved)[o->detection_class];
        }
    }
    return served;
}

}  // namespace frustum3d
