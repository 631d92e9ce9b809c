#include "run_args.hpp"

#include <algorithm>
#include <cstdio>

#include "frustum3d/io/config_json.hpp"

namespace frustum3d::cli {
namespace {

const char* GroupName(DetectorOption::Group group) {
    switch (group) {
        case DetectorOption::Group::kSegmentation:
            return "Steps 1-2: frustum, ground, DBSCAN";
        case DetectorOption::Group::kFeatures:
            return "Step 3: features";
        case DetectorOption::Group::kRegression:
            return "Step 4: learners and the box checks";
        case DetectorOption::Group::kModels:
            return "Models";
    }
    return "Detector";
}

// CLI11's check: the option's own rule, then the setting's type against the schema.
std::string Refusal(const DetectorOption& option, const std::string& text) {
    try {
        WithSettings(DetectorConfig{}, {AssignmentOf(option, text)});
    } catch (const std::invalid_argument& e) {
        // CLI11 names the option itself.
        const std::string message = e.what(), named = "--" + option.name + " ";
        return message.starts_with(named) ? message.substr(named.size()) : message;
    }
    return {};
}

}  // namespace

void DetectorArgs::Register(CLI::App* command) {
    command->add_flag("--paper", paper,
                      "The paper's method exactly: largest cluster, absolute centre, raw yaw, ESF "
                      "with 20000 samples (the options below, when given, change it)");
    const std::vector<DetectorOption>& table = DetectorOptions();
    named_.resize(table.size());
    for (size_t i = 0; i < table.size(); ++i) {
        const DetectorOption& option = table[i];
        Named& named = named_[i];
        named.option = &option;
        const std::string flag = "--" + option.name;
        if (option.IsFlag()) {
            named.cli = command->add_flag(flag, option.help);
        } else {
            named.cli = command->add_option(flag, named.text, option.help)
                            ->default_str(DefaultText(option))
                            ->type_name(ValueKind(option));
            if (!option.choices.empty()) named.cli->check(CLI::IsMember(option.choices));
            named.cli->check([&option](const std::string& text) { return Refusal(option, text); });
        }
        named.cli->group(GroupName(option.group));
    }
    command
        ->add_flag("--shared-model", shared_model,
                   "One model for every class of --classes (the paper) instead of one model per "
                   "class")
        ->group(GroupName(DetectorOption::Group::kModels));
    command->add_option("--set", settings,
                        "Any detector setting by its path in the model file's \"config\", e.g. "
                        "--set ground/local/cell_size=4 or --set regression/learner/svr/C=2 "
                        "(repeatable; applied after the options above; values are JSON, or names)");
}

bool DetectorArgs::Given(const std::string& name) const {
    for (const Named& named : named_) {
        if (named.option->name == name) return named.cli->count() > 0;
    }
    throw std::logic_error("DetectorArgs: no option --" + name);
}

std::vector<std::string> DetectorArgs::GivenAssignments() const {
    std::vector<std::string> assignments;
    for (const Named& named : named_) {
        if (named.cli->count() > 0) assignments.push_back(AssignmentOf(*named.option, named.text));
    }
    return assignments;
}

DetectorConfig DetectorArgs::ToConfig(int threads, const std::vector<std::string>& classes) const {
    DetectorConfig config = paper ? DetectorConfig::Paper() : DetectorConfig{};
    config = WithSettings(std::move(config), GivenAssignments());
    if (config.frame != ObjectFrame::kObject) {
        // The checks exist in the object frame only: off there unless asked for, which
        // CheckDetectorConfig then refuses; so is their growth, which serves the front check.
        if (!Given("front-check-points")) config.front_choice.min_points = 0;
        if (!Given("axis-check-points")) config.axis_choice.min_points = 0;
        for (const char* growth : {"front-check-reach", "front-check-link",
                                   "front-check-grow-height", "front-check-grow-all"}) {
            if (Given(growth)) {
                throw std::invalid_argument("--" + std::string(growth) +
                                            " needs --frame object (the front check's)");
            }
        }
    }
    config = WithSettings(std::move(config), settings);
    if (!shared_model) config.classes = classes;
    config.regression.threads = threads;
    CheckDetectorConfig(config);  // the library's rules, before any data is read
    return config;
}

std::vector<std::string> DetectorArgs::StoreSettings() const {
    if (paper) throw CLI::ValidationError("--paper", "is fixed by the observation store");
    if (shared_model) throw CLI::ValidationError("--shared-model", "is fixed by the store");
    for (const Named& named : named_) {
        if (named.cli->count() > 0 && !IsTrainingSetting(named.option->path)) {
            throw CLI::ValidationError("--" + named.option->name,
                                       "is fixed by the observation store (steps 1-3 ran with "
                                       "it): observe again to change it");
        }
    }
    std::vector<std::string> assignments = GivenAssignments();
    assignments.insert(assignments.end(), settings.begin(), settings.end());
    return assignments;
}

void RunArgs::Register(CLI::App* command) {
    data.classes = {"car"};
    data.Register(command);
    proposals.Register(command);
    sources.Register(command, "of the objects");
    command->add_flag("--paper-filters", paper_filters,
                      "Add the paper's instance filters: visibility level 4 and >= 100 frustum "
                      "points after ground removal");
    command->add_option("--threads", threads, "Worker threads (0 = all cores)")
        ->check(CLI::NonNegativeNumber);
}

DatasetRun RunArgs::Run(std::unique_ptr<ProposalSource>* source) const {
    DatasetRun run;
    run.name = data.dataset;
    run.root = data.dataroot;
    run.options = data.ToOptions();
    run.proposals = proposals.config;
    run.filter.paper = paper_filters;
    run.threads = threads;
    const ProposalSourceOptions options = sources.ToOptions(proposals.config);
    if (options.kind != ProposalKind::kGroundTruth) {
        *source = MakeProposalSource(options);
        run.source = source->get();
    }
    return run;
}

void PrintObserved(const DatasetRun& run, const CollectResult& result, size_t instances) {
    std::fprintf(stderr,
                 "%d frames, %d proposals (%s), %zu instances (%d without LiDAR points, %d "
                 "removed by the paper's filters, %d detector boxes matched no annotation, %d of "
                 "classes without a trained model) in %.2f s\n",
                 result.frames, result.proposals,
                 run.source != nullptr ? run.source->Name().c_str() : "gt", instances,
                 result.dropped_no_points, result.dropped_paper_filter, result.dropped_unmatched,
                 result.dropped_no_model, result.seconds);
    if (run.source != nullptr) {
        for (const std::string& line : run.source->SkippedSummary()) {
            std::fprintf(stderr, "%s\n", line.c_str());
        }
        if (!run.source->TimesSummary().empty()) {
            std::fprintf(stderr, "%s\n", run.source->TimesSummary().c_str());
        }
    }
}

CollectResult Observe(const DatasetRun& run, const Dataset& dataset, const Detector& detector,
                      const CollectOptions& options) {
    ProgressBar bar("observing frames");
    CollectResult result =
        ObserveRun(run, dataset, detector, options,
                   [&bar](size_t done, size_t total) { bar.Update(done, total); });
    PrintObserved(run, result, result.objects.size());
    return result;
}

void PrintSkipped(const Detector& detector) {
    for (const SkippedClass& c : detector.skipped()) {
        std::printf(
            "skipped class %s: %d training objects with points (fewer than "
            "--min-class-objects %d); its proposals get no box\n",
            c.detection_class.c_str(), c.objects, detector.config().min_class_objects);
    }
}

void PrintClusterChoice(const char* set, const EvalResult& eval) {
    std::printf(
        "cluster choice on %s: the right cluster (most of the true box's points) in %d of the %d "
        "objects where a candidate holds any\n",
        set, eval.right_cluster_chosen, eval.right_cluster_possible);
}

void PrintWritten(const WrittenEvalOutputs& written) {
    if (!written.metrics.empty()) {
        std::printf("wrote %s (and %s)\n", written.metrics.c_str(), written.objects.c_str());
        std::printf("wrote the gallery %s\n", written.gallery.c_str());
    }
    if (!written.report_index.empty()) {
        std::printf("wrote the report %s (with metrics.json, its objects and gallery)\n",
                    written.report_index.c_str());
    }
}

}  // namespace frustum3d::cli
