#include "frustum3d/workflows/run_options.hpp"

#include "frustum3d/datasets/dataset_options.hpp"
#include "frustum3d/proposals/proposal_options.hpp"

namespace frustum3d {
namespace {

using Check = OptionSpec::Check;

std::vector<OptionSpec> TrackingOptionTable() {
    const DetectRunConfig config;
    return {
        FlagOption("no-track",
                   "Do not associate boxes through each scene's samples (velocities stay 0, "
                   "attributes the class's usual ones)"),
        NumberOption("heading-from-motion",
                     "A tracked box moving faster than this [m/s] takes its heading from the "
                     "motion's direction (0 = off; pedestrians: --pedestrian-heading-from-motion)",
                     DefaultNumber(config.heading_min_speed), Check::kNonNegative),
        NumberOption("pedestrian-heading-from-motion",
                     "The same for pedestrians, who walk slower [m/s] (0 = off)",
                     DefaultNumber(config.pedestrian_heading_min_speed), Check::kNonNegative),
        InRange(NumberOption("still-significance",
                             "A track's velocity under this many standard errors (from its "
                             "centres' jitter) is written as 0, the object as still (0 = off)",
                             DefaultNumber(config.tracker.still_significance)),
                0.0, 100.0, true),
        InRange(IntOption("past-scans",
                          "nuScenes: measure each box's velocity on at most this many earlier "
                          "LiDAR scans (sweeps, or earlier keyframes where every scan is one) "
                          "within --past-scan-age (0 = off: velocities from the tracks alone)",
                          std::to_string(DetectJob{}.past_scans.max_scans)),
                0, 50),
        InRange(NumberOption("past-scan-age", "The oldest past scan used, before the frame [s]",
                             DefaultNumber(PastScanOptions{}.max_age)),
                0.01, 10.0, true),
        FlagOption("heading-votes",
                   "A tracked box, not a pedestrian's, takes the end its track's boxes voted for, "
                   "weighted by the front check's evidence (a vehicle model's, train "
                   "--front-check-points)"),
        FlagOption("no-history",
                   "With --time-part: track within the part only (default: the scene's earlier "
                   "samples run first as the tracker's history, and only the part is written)"),
    };
}

}  // namespace

std::vector<OptionSpec> RunOptionTable() {
    return {
        FlagOption("paper-filters",
                   "Add the paper's instance filters: visibility level 4 and >= 100 frustum "
                   "points after ground removal"),
        IntOption("threads", "Worker threads (0 = all cores)", {}, Check::kNonNegative),
    };
}

DatasetRun DatasetRunOf(const OptionValues& values, DatasetOptions base) {
    DatasetRun run;
    run.name = TextOf(values, "dataset");
    run.root = TextOf(values, "dataroot");
    run.options = DatasetOptionsOf(values, std::move(base));
    run.proposals = GtProposalConfigOf(values);
    run.filter.paper = FlagOf(values, "paper-filters");
    run.threads = int(IntOf(values, "threads", 0));
    return run;
}

std::vector<OptionSpec> ObserveOptionTable() {
    return {
        TextOption("shard", "Scene shard K/N: scene i (by sorted name) is in shard i mod N", "0/1"),
        Required(TextOption("out", "Store folder to write (replaced once complete)")),
    };
}

std::vector<OptionSpec> TrainOptionTable() {
    return {
        Required(TextOption("out", "Model file to write")),
        ExistingPath(ListOption("observations",
                                "Train on these observation stores (from observe; shards merge) "
                                "instead of observing a dataset; only step 4's options apply"),
                     OptionSpec::Path::kDirectory),
    };
}

std::vector<OptionSpec> EvalOptionTable() {
    return {
        Required(TextOption("model", "Model file from train")),
        TextOption("out",
                   "Metrics JSON to write (with METRICS.objects.json and METRICS.gallery/ beside "
                   "it, for `report`)"),
        TextOption("report",
                   "Folder for the HTML report (index.html) and its inputs (replaced as a whole "
                   "once complete)"),
    };
}

std::optional<std::pair<int, int>> ShardOf(const std::string& text) {
    const size_t slash = text.find('/');
    if (slash == std::string::npos) return std::nullopt;
    try {
        size_t used = 0;
        const int k = std::stoi(text.substr(0, slash), &used);
        if (used != slash) return std::nullopt;
        const int n = std::stoi(text.substr(slash + 1), &used);
        if (used != text.size() - slash - 1 || n < 1 || k < 0 || k >= n) return std::nullopt;
        return std::pair{k, n};
    } catch (const std::exception&) {
        return std::nullopt;
    }
}

std::vector<OptionSpec> DetectOptionTable() {
    std::vector<OptionSpec> table = {
        ChoiceOption("format",
                     "Results format: nuscenes (one submission JSON) or kitti (a folder of label "
                     "files); default: the dataset's",
                     {"nuscenes", "kitti"}),
        Required(TextOption("out",
                            "Results file (nuscenes) or folder (kitti; replaced as a whole once "
                            "complete)")),
        TextOption("report",
                   "Also evaluate the results officially and write an HTML report with pictures "
                   "of the frames to this folder (replaced as a whole once complete)"),
        IntOption("threads", "Frames in parallel (0 = all cores)", {}, Check::kNonNegative),
        TextOption("tracks", "nuScenes: also write the tracks as a nuScenes tracking submission"),
    };
    for (OptionSpec& spec : TrackingOptionTable()) table.push_back(std::move(spec));
    table.push_back(FlagOption("no-merge",
                               "Keep every proposal's box (default: one box per object where "
                               "several cameras saw it)"));
    return table;
}

DetectJob DetectJobOf(const OptionValues& values) {
    DetectJob job;
    DetectRunConfig& config = job.config;
    job.format = TextOf(values, "format");
    job.out = TextOf(values, "out");
    job.report = TextOf(values, "report");
    job.tracks = TextOf(values, "tracks");
    job.history = !FlagOf(values, "no-history");
    job.past_scans.max_scans = int(IntOf(values, "past-scans", job.past_scans.max_scans));
    job.past_scans.max_age = NumberOf(values, "past-scan-age", job.past_scans.max_age);
    config.threads = int(IntOf(values, "threads", 0));
    config.duplicates.enabled = !FlagOf(values, "no-merge");
    config.scan_velocity = job.past_scans.max_scans > 0;
    config.track = !FlagOf(values, "no-track");
    config.heading_min_speed = NumberOf(values, "heading-from-motion", config.heading_min_speed);
    config.pedestrian_heading_min_speed =
        NumberOf(values, "pedestrian-heading-from-motion", config.pedestrian_heading_min_speed);
    config.heading_votes = FlagOf(values, "heading-votes");
    config.tracker.still_significance =
        NumberOf(values, "still-significance", config.tracker.still_significance);
    return job;
}

std::vector<OptionSpec> ExperimentOptionTable() {
    const ProtocolConfig defaults;
    return {
        ChoiceOption("protocol",
                     "paper: random split of instances (as the paper; the same car may be in "
                     "both sets); time: in every scene the first --train-fraction of the samples "
                     "train, --gap samples are dropped, the rest test; scene: split by scene",
                     ProtocolNames(), "paper"),
        UnsignedOption("seed", "Seed of the paper protocol's random split",
                       std::to_string(defaults.seed)),
        InRange(NumberOption("train-fraction",
                             "Paper protocol: share of instances for training; time protocol: "
                             "share of each scene's samples",
                             DefaultNumber(defaults.train_fraction)),
                0.05, 0.95),
        IntOption("gap", "Time protocol: samples dropped between the training and the test part",
                  std::to_string(defaults.gap), Check::kNonNegative),
        FlagOption("validation",
                   "Time protocol, for choosing settings: split the training part again by the "
                   "same rule and test on its later part (the test part is never read)"),
        ListOption("train-scenes", "Scene protocol: training scenes"),
        ListOption("test-scenes", "Scene protocol: test scenes"),
        ListOption("also-train",
                   "Observation stores (`observe --out`) of other datasets whose objects join "
                   "the training part, e.g. another sensor's drive; observed with the same steps "
                   "1-3 settings"),
        TextOption("out",
                   "Metrics JSON of the test set to write (with METRICS.objects.json and "
                   "METRICS.gallery/ beside it, for `report`)"),
        TextOption("report",
                   "Folder for the HTML report of the test set (index.html) and its inputs "
                   "(replaced as a whole once complete)"),
    };
}

ProtocolConfig ProtocolConfigOf(const OptionValues& values) {
    ProtocolConfig config;
    config.kind = ProtocolKindOf(TextOf(values, "protocol", "paper"));
    config.seed = UnsignedOf(values, "seed", config.seed);
    config.train_fraction = NumberOf(values, "train-fraction", config.train_fraction);
    config.gap = int(IntOf(values, "gap", config.gap));
    config.validation = FlagOf(values, "validation");
    config.train_scenes = ListOf(values, "train-scenes");
    config.test_scenes = ListOf(values, "test-scenes");
    return config;
}

std::vector<OptionSpec> EvaluateOptionTable() {
    return {
        ExistingPath(Required(TextOption("results",
                                         "Results: a nuScenes submission JSON {meta, results} "
                                         "with every sample of the split, or a folder of KITTI "
                                         "label files with scores (a frame without a file has no "
                                         "detections)")),
                     OptionSpec::Path::kExisting),
        ChoiceOption("format", "Results format (default: the dataset's)", {"nuscenes", "kitti"}),
        TextOption("out",
                   "Summary JSON to write (nuScenes: the devkit's metrics_summary.json fields; "
                   "KITTI: AP per class, metric and difficulty, R11 and R40)"),
        TextOption("details",
                   "nuScenes: curves JSON to write (metrics_details.json: recall, precision, "
                   "confidence and TP errors at 101 recall points per class and threshold)"),
    };
}

}  // namespace frustum3d
