#include "frustum3d/workflows/detect.hpp"

#include <algorithm>
#include <numeric>

#include "frustum3d/core/parallel.hpp"
#include "frustum3d/core/timer.hpp"

namespace frustum3d {

int MergeDuplicates(const DuplicateConfig& config, std::vector<DetectedObject>* objects) {
    if (!config.enabled || objects->size() < 2) return 0;
    std::vector<size_t> order(objects->size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
        return (*objects)[a].detection.score > (*objects)[b].detection.score;
    });
    const double max_d2 = config.max_centre_distance * config.max_centre_distance;
    std::vector<size_t> kept;
    for (const size_t i : order) {
        const DetectedObject& candidate = (*objects)[i];
        const bool duplicate = std::any_of(kept.begin(), kept.end(), [&](size_t k) {
            const DetectedObject& better = (*objects)[k];
            // Within one camera the proposals are distinct objects (a 2D detector's NMS has run);
            // only another camera's view of the same object is a duplicate.
            if (better.detection_class != candidate.detection_class ||
                better.camera_index == candidate.camera_index) {
                return false;
            }
            const Box3D& a = better.detection.box;
            const Box3D& b = candidate.detection.box;
            const double d2 = (a.center.head<2>() - b.center.head<2>()).squaredNorm();
            return d2 <= max_d2 || BevIou(a, b) >= config.min_bev_iou;
        });
        if (!duplicate) kept.push_back(i);
    }
    std::sort(kept.begin(), kept.end());  // back to proposal order
    std::vector<DetectedObject> result;
    result.reserve(kept.size());
    for (const size_t k : kept) result.push_back(std::move((*objects)[k]));
    const int dropped = int(objects->size() - result.size());
    *objects = std::move(result);
    return dropped;
}

DetectRunResult DetectDataset(const Dataset& dataset, const Detector& detector,
                              const ProposalFunction& propose, const DetectRunConfig& config,
                              const std::function<void(size_t, size_t)>& progress) {
    const Stopwatch watch;
    const size_t n = dataset.NumFrames();
    DetectRunResult result;
    result.frames.resize(n);
    std::vector<StageTimes> times(n);
    ParallelFor(
        n, config.threads,
        [&](size_t f) {
            const Frame frame = dataset.LoadFrame(f, true);
            const std::vector<Proposal> proposals = propose(frame);
            std::vector<Proposal2D> inputs;
            inputs.reserve(proposals.size());
            for (const Proposal& p : proposals)
                inputs.push_back({p.camera_index, p.box2d, p.score});
            std::vector<PinholeCamera> cameras;
            for (const CameraView& view : frame.cameras) cameras.push_back(view.camera);
            std::vector<Detection> detections =
                detector.Detect(frame.points, cameras, inputs, &times[f], DetectorContextOf(frame));
            FrameDetections& out = result.frames[f];
            out.frame_index = f;
            out.token = frame.token;
            out.scene = frame.scene;
            out.T_global_lidar = frame.T_global_lidar;
            out.proposals = int(proposals.size());
            for (size_t i = 0; i < proposals.size(); ++i) {
                DetectedObject object;
                object.detection_class = proposals[i].detection_class;
                object.camera_index = proposals[i].camera_index;
                object.camera_name = proposals[i].camera_name;
                object.box2d = proposals[i].box2d;
                object.score_2d = proposals[i].score;
                object.annotation_index = proposals[i].annotation_index;
                object.detection = std::move(detections[i]);
                out.objects.push_back(std::move(object));
            }
            out.merged = MergeDuplicates(config.duplicates, &out.objects);
        },
        progress);
    for (size_t f = 0; f < n; ++f) {
        result.times.Add(times[f]);
        result.proposals += result.frames[f].proposals;
        result.merged += result.frames[f].merged;
        result.detections += int(result.frames[f].objects.size());
    }
    result.seconds = watch.Seconds();
    return result;
}

}  // namespace frustum3d
