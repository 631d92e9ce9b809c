#include "frustum3d/workflows/run_text.hpp"

#include <cstdarg>
#include <cstdio>

#include "frustum3d/workflows/results.hpp"

namespace frustum3d {
namespace {

std::string Format(const char* format, ...) {
    char line[1024];
    va_list args;
    va_start(args, format);
    std::vsnprintf(line, sizeof(line), format, args);
    va_end(args);
    return line;
}

}  // namespace

std::string DescribeObserved(const DatasetRun& run, const CollectResult& result, size_t instances) {
    std::string text = Format(
        "%d frames, %d proposals (%s), %zu instances (%d without LiDAR points, %d removed by the "
        "paper's filters, %d detector boxes matched no annotation, %d of classes without a "
        "trained model) in %.2f s\n",
        result.frames, result.proposals, run.source != nullptr ? run.source->Name().c_str() : "gt",
        instances, result.dropped_no_points, result.dropped_paper_filter, result.dropped_unmatched,
        result.dropped_no_model, result.seconds);
    if (run.source == nullptr) return text;
    for (const std::string& line : run.source->SkippedSummary()) text += line + "\n";
    if (!run.source->TimesSummary().empty()) text += run.source->TimesSummary() + "\n";
    return text;
}

std::string DescribeSkipped(const Detector& detector) {
    std::string text;
    for (const SkippedClass& c : detector.skipped()) {
        text += Format(
            "skipped class %s: %d training objects with points (fewer than --min-class-objects "
            "%d); its proposals get no box\n",
            c.detection_class.c_str(), c.objects, detector.config().min_class_objects);
    }
    return text;
}

std::string DescribeClusterChoice(const std::string& set, const EvalResult& eval) {
    return Format(
        "cluster choice on %s: the right cluster (most of the true box's points) in %d of the %d "
        "objects where a candidate holds any\n",
        set.c_str(), eval.right_cluster_chosen, eval.right_cluster_possible);
}

std::string EvaluationText(const Evaluation& evaluation, const Detector& detector) {
    const EvalResult& eval = evaluation.eval;
    std::string text = Table1({{"eval", &eval}});
    text += '\n';  // appended: GCC 12's -Wrestrict misfires on "\n" + std::string
    text += BreakdownTable(eval);
    text += '\n';
    text += LearnerTable(detector);
    if (evaluation.objects.empty()) return text + "\nno objects, so no time per object\n";
    return text + Format(
                      "\nper object: %.3f +- %.3f ms (frustum %.3f, ground %.3f, dbscan %.3f, "
                      "features %.3f, regression %.3f); fallbacks: %d no cluster, %d no points\n",
                      eval.total.mean, eval.total.std, eval.frustum.mean, eval.ground.mean,
                      eval.segmentation.mean, eval.features.mean, eval.regression.mean,
                      eval.fallbacks, eval.empties);
}

std::string ExperimentText(const Experiment& experiment, const std::string& filters) {
    std::string text;
    for (const auto& [name, count] : experiment.unserved) {
        text += Format("left out of the test set: %d objects of class %s (no trained model)\n",
                       count, name.c_str());
    }
    const EvalResult& test = experiment.test;
    text += "protocol: " + experiment.protocol.description + "\nfilters: " + filters + "\n\n";
    text += Table1({{"train", &experiment.train}, {"test", &test}}) + "\n";
    text += "Test set: ";
    text += BreakdownTable(test);
    text += '\n';
    return text + Table2(experiment.protocol.split.train, experiment.times, test);
}

std::string DescribeTraining(const DatasetTraining& trained, const std::string& out) {
    return Format("trained on %d objects in %.2f s (features %.2f s, %s %.2f s); wrote %s\n",
                  trained.record.instances, trained.record.seconds, trained.features_s,
                  trained.detector.config().regression.learner.kind.c_str(), trained.regression_s,
                  out.c_str());
}

std::string DescribeTraining(const StoreTraining& trained, size_t stores, const std::string& out) {
    return Format(
        "read %zu observed objects from %zu store(s) in %.2f s; trained in %.2f s (features %.2f "
        "s, %s %.2f s); wrote %s\n",
        trained.objects, stores, trained.read_s, trained.record.seconds, trained.features_s,
        trained.detector.config().regression.learner.kind.c_str(), trained.regression_s,
        out.c_str());
}

std::string DescribeDetected(const DetectOutcome& outcome, const DetectJob& job,
                             const std::string& source) {
    std::string text;
    for (const std::string& note : outcome.notes) text += note + "\n";
    text += DescribeDetectRun(outcome.run, source) + "; wrote " + job.out + "\n";
    if (outcome.history_frames > 0) {
        text += Format(
            "%d earlier samples ran first as the tracker's history (not written; the wall time "
            "above includes them, the per-object times do not)\n",
            outcome.history_frames);
    }
    if (!job.config.track) return text;
    text += DescribeTracks(outcome.run);
    if (!job.tracks.empty()) text += "; wrote " + job.tracks;
    return text + "\n";
}

}  // namespace frustum3d
