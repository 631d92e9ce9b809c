// The run API's `detect` (run.hpp): a dataset's frames detected, tracked and written.

#include <set>
#include <stdexcept>

#include "frustum3d/core/base/text.hpp"
#include "frustum3d/datasets/kitti.hpp"
#include "frustum3d/datasets/nuscenes.hpp"
#include "frustum3d/workflows/results.hpp"
#include "frustum3d/workflows/run.hpp"

namespace frustum3d {
namespace {

// Whether the model (or one of its class models) has a trained front check.
bool HasFrontCheck(const Detector& detector) {
    for (const ClassModel& model : detector.models()) {
        if (model.front_chooser().fitted()) return true;
    }
    return false;
}

}  // namespace

DatasetOptions WithModelClasses(DatasetOptions options, const TrainingRecord& record) {
    if (options.filter.classes.empty()) options.filter.classes = SplitList(record.classes);
    return options;
}

std::string CheckDetectJob(const DatasetRun& run, const DetectJob& job) {
    const std::string format = job.format.empty() ? run.name : job.format;
    if (format != run.name) {
        throw std::invalid_argument("--format " + format + " needs a " + format + " dataset");
    }
    if (!job.tracks.empty() && (!job.config.track || format != "nuscenes")) {
        throw std::invalid_argument("--tracks needs nuScenes results and tracking (no --no-track)");
    }
    if (job.config.heading_votes && !job.config.track) {
        throw std::invalid_argument("--heading-votes needs tracking (no --no-track)");
    }
    return format;
}

DetectOutcome DetectOnDataset(DatasetRun run, const Detector& detector,
                              const ProposalSource& source, const DetectJob& job,
                              const std::function<void(size_t, size_t)>& progress) {
    DetectOutcome outcome;
    outcome.format = CheckDetectJob(run, job);
    run.options.past_scans = job.past_scans;
    outcome.dataset = OpenDataset(run.name, run.root, run.options);
    source.CheckDataset(*outcome.dataset);
    const ProposalFunction propose = ProposalsOfClasses(source, run.options.filter.classes);
    if (job.config.heading_votes && !HasFrontCheck(detector)) {
        outcome.notes.push_back(
            "note: the model has no front check (too few training objects, or train "
            "--front-check-points 0): the heading votes count boxes alone");
    }
    if (!job.config.track || run.options.time.part.empty() || !job.history) {
        outcome.run = DetectDataset(*outcome.dataset, detector, propose, job.config, progress);
    } else {
        DatasetOptions options = run.options;
        options.time.from_scene_start = true;
        const auto with_earlier = OpenDataset(run.name, run.root, options);
        outcome.run = DetectDataset(*with_earlier, detector, propose, job.config, progress);
        const auto& part = dynamic_cast<const NuScenesDataset&>(*outcome.dataset).SampleTokens();
        outcome.history_frames =
            KeepFrames(std::set<std::string>(part.begin(), part.end()), &outcome.run);
    }
    if (outcome.format == "kitti") {
        WriteKittiResults(dynamic_cast<const KittiDataset&>(*outcome.dataset), outcome.run,
                          job.out);
    } else {
        WriteNuScenesResults(outcome.run, job.out);
        if (!job.tracks.empty()) WriteNuScenesTracks(outcome.run, job.tracks);
    }
    return outcome;
}

}  // namespace frustum3d
