// frustum3d observe | train | eval | experiment: the paper's pipeline on a dataset.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <optional>
#include <set>

#include "common.hpp"
#include "frustum3d/core/base/text.hpp"
#include "frustum3d/core/base/timer.hpp"
#include "frustum3d/core/detector/config_names.hpp"
#include "frustum3d/datasets/nuscenes.hpp"
#include "frustum3d/io/config_json.hpp"
#include "frustum3d/io/errors.hpp"
#include "frustum3d/io/files.hpp"
#include "frustum3d/io/model_file.hpp"
#include "frustum3d/io/observation_store.hpp"
#include "frustum3d/io/staged_output.hpp"
#include "frustum3d/viz/report.hpp"
#include "frustum3d/workflows/report.hpp"

namespace frustum3d::cli {
namespace {

/// Options that shape the detector (steps 2-4). Defaults come from DetectorConfig{}; with --paper
/// the base is DetectorConfig::Paper() and only the options given explicitly change it.
struct DetectorArgs {
    const DetectorConfig defaults;
    bool paper = false;
    std::string cluster_rule = NameOf(defaults.cluster.rule, kClusterRuleNames);
    std::string fit_cluster = defaults.scorer.fit_on_right_cluster ? "right" : "chosen";
    std::string feature_set = Join(defaults.features.blocks, ",");
    std::string ground = NameOf(defaults.ground.method, kGroundMethodNames);
    std::string centre = NameOf(defaults.regression.centre, kCentreNames);
    std::string yaw = NameOf(defaults.regression.yaw, kYawNames);
    std::string learner = defaults.regression.learner.kind;
    std::string frame = NameOf(defaults.frame, kObjectFrameNames);
    int esf_samples = defaults.features.esf.samples;
    int esf_grid = defaults.features.esf.grid;
    int esf_bins = defaults.features.esf.bins;
    int grid_cells = defaults.features.grid.cells;
    double grid_cell_size = defaults.features.grid.cell_size;
    double eps = defaults.dbscan.eps;
    int min_samples = defaults.dbscan.min_samples;
    double reference_depth = defaults.dbscan.reference_depth;
    int min_samples_far = defaults.dbscan.min_samples_far;
    int reference_scan_points = defaults.dbscan.reference_scan_points;
    double split_eps_ratio = defaults.split.eps_ratio;
    double split_growth = defaults.split.max_growth;
    double heading_snap = defaults.heading_snap.max_difference_deg;
    double truncated_extension = defaults.frustum.truncated_extension;
    int heading_snap_points = defaults.heading_snap.min_points;
    int front_check_points = defaults.front_choice.min_points;
    int axis_check_points = defaults.axis_choice.min_points;
    int projection_fit_points = defaults.projection_fit.max_points;
    std::string axis_check_criterion =
        NameOf(defaults.axis_choice.lshape.criterion, kLShapeCriterionNames);
    double front_check_reach = defaults.front_choice.scan_growth.reach;
    double front_check_link = defaults.front_choice.scan_growth.link;
    double front_check_grow_height = defaults.front_choice.scan_growth.min_height;
    bool front_check_grow_all = !defaults.front_choice.scan_growth.truncated_only;
    double box_fit = defaults.box_fit.min_share;
    double box_fit_margin = defaults.box_fit.margin;
    double C = defaults.regression.learner.svr.C;
    double epsilon = defaults.regression.learner.svr.epsilon;
    double gamma = defaults.regression.learner.svr.gamma;
    bool grid_search = defaults.regression.learner.grid_search;
    std::string scorer_learner = defaults.scorer.learner.kind;
    int gbdt_rounds = defaults.regression.learner.gbdt.max_rounds;
    int gbdt_depth = defaults.regression.learner.gbdt.max_depth;
    double gbdt_eta = defaults.regression.learner.gbdt.learning_rate;
    bool shared_model = false;
    bool class_settings = defaults.class_settings;
    int min_class_objects = defaults.min_class_objects;
    std::vector<std::string> settings;  ///< --set PATH=VALUE, applied last
    std::vector<CLI::Option*> options;

    void Register(CLI::App* command) {
        command->add_flag("--paper", paper,
                          "The paper's method exactly: largest cluster, absolute centre, raw yaw, "
                          "ESF with 20000 samples (the options below, when given, change it)");
        options = {
            command
                ->add_option("--cluster-rule", cluster_rule, "Which DBSCAN cluster is the object")
                ->check(CLI::IsMember(NamesOf(kClusterRuleNames))),
            command
                ->add_option("--fit-cluster", fit_cluster,
                             "Learned rule, training: fit the box learners on each object's right "
                             "cluster (the one holding most of its true box's points) or on the "
                             "chosen one")
                ->check(CLI::IsMember({"right", "chosen"})),
            command
                ->add_option("--features", feature_set,
                             "Feature blocks: paper (= esf,statistics) or block names joined by "
                             "commas (" +
                                 Join(FeatureBlockNames()) + ")")
                ->check([](const std::string& spec) {
                    try {
                        FeatureBlocksOf(spec);
                    } catch (const std::invalid_argument& e) {
                        return std::string(e.what());
                    }
                    return std::string();
                }),
            command->add_option("--esf-samples", esf_samples, "ESF point triplets per object")
                ->check(CLI::PositiveNumber),
            command
                ->add_option("--esf-grid", esf_grid,
                             "ESF occupancy grid: voxels along each side of the object's cube")
                ->check(CLI::Range(2, 256)),
            command->add_option("--esf-bins", esf_bins, "ESF bins per histogram (10 histograms)")
                ->check(CLI::Range(1, 1024)),
            command
                ->add_option("--grid-cells", grid_cells,
                             "BEV grid block: cells along each side of the square around the "
                             "cluster's BEV centroid")
                ->check(CLI::Range(1, 64)),
            command->add_option("--grid-cell-size", grid_cell_size, "BEV grid block: cell side [m]")
                ->check(CLI::PositiveNumber),
            command
                ->add_option("--ground", ground,
                             "Ground removal: ransac = one plane per frame (the paper's); local "
                             "= that plane, then a plane per 5 m cell fitted on the lowest "
                             "points near it (ground that is not one plane: a raised lot, a "
                             "hill), heights counting from the ground at the object; none")
                ->check(CLI::IsMember(NamesOf(kGroundMethodNames))),
            command
                ->add_option("--truncated-extension", truncated_extension,
                             "A 2D box side on the image border is cut by it while the LiDAR sees "
                             "on: crop that far beyond it [box heights] (0 = off)")
                ->check(CLI::NonNegativeNumber),
            command->add_option("--eps", eps, "DBSCAN radius [m]"),
            command->add_option("--min-samples", min_samples,
                                "DBSCAN core point neighbours (self included)"),
            command
                ->add_option("--range-adaptive", reference_depth,
                             "DBSCAN: beyond this depth, min-samples shrinks as 1/depth^2 "
                             "(point density) [m] (0 = off)")
                ->check(CLI::NonNegativeNumber),
            command
                ->add_option("--min-samples-far", min_samples_far,
                             "DBSCAN: the floor of the range-adapted min-samples")
                ->check(CLI::PositiveNumber),
            command
                ->add_option("--reference-scan-points", reference_scan_points,
                             "DBSCAN: a scan of fewer points (a sparser LiDAR) scales "
                             "min-samples by its share of this many, down to --min-samples-far "
                             "(0 = off)")
                ->check(CLI::NonNegativeNumber),
            command
                ->add_option("--split-eps-ratio", split_eps_ratio,
                             "A cluster too large for one object is segmented again with this "
                             "share of the DBSCAN radius (0 = off, the paper)")
                ->check(CLI::Range(0.0, 0.99)),
            command
                ->add_option("--split-growth", split_growth,
                             "A cluster is too large when its extent along its principal axis "
                             "passes this many typical lengths of its class, or across it "
                             "typical widths")
                ->check(CLI::PositiveNumber),
        };
        RegisterStep4(command);
        command->add_option("--set", settings,
                            "Any detector setting by its path in the model file's \"config\", "
                            "e.g. --set ground/local/cell_size=4 or --set "
                            "regression/learner/svr/C=2 (repeatable; applied after the options "
                            "above; values are JSON, or names)");
        for (CLI::Option* option : options) {
            if (option->get_expected_min() > 0) option->capture_default_str();
        }
    }

    // Step 4's options: what the learners regress, how, and the box's geometric checks.
    void RegisterStep4(CLI::App* command) {
        const std::vector<CLI::Option*> step4 = {
            command
                ->add_option("--centre", centre,
                             "Regress the centre absolutely (paper) or from the cluster centroid")
                ->check(CLI::IsMember(NamesOf(kCentreNames))),
            command
                ->add_option("--heading-snap", heading_snap,
                             "Move the learned heading onto the nearest of the cluster's four "
                             "L-shape directions when within this angle [deg] (0 = off)")
                ->check(CLI::Range(0.0, 45.0)),
            command
                ->add_option("--heading-snap-points", heading_snap_points,
                             "Smallest cluster whose L-shape the heading snaps to")
                ->check(CLI::PositiveNumber),
            command
                ->add_option(
                    "--front-check-points", front_check_points,
                    "The learned front check: a vehicle's cluster of at least this many "
                    "points may turn its box end for end when its cabin's setbacks, its "
                    "outline and its place say the learned heading points backwards (0 = off, as "
                    "the paper; per-class models with class settings, the default, check "
                    "vehicles only: docs/ACCURACY.md)")
                ->check(CLI::NonNegativeNumber),
            command
                ->add_option("--axis-check-points", axis_check_points,
                             "The axis check: a vehicle's cluster of at least this many points "
                             "takes the axis of one of its bird's-eye-view rectangle's edges "
                             "instead of the learned one when boosted trees, from the fit's "
                             "shape, quality and place, expect it nearer the truth (0 = off, as "
                             "the paper; per-class models check vehicles only)")
                ->check(CLI::NonNegativeNumber),
            command
                ->add_option("--axis-check-criterion", axis_check_criterion,
                             "The rectangle fit's criterion for --axis-check-points (Zhang et "
                             "al. 2017): the smallest area, the points closest to the edges, "
                             "or the least variance of their distances to them")
                ->check(CLI::IsMember(NamesOf(kLShapeCriterionNames))),
            command
                ->add_option("--projection-fit-points", projection_fit_points,
                             "The 2D-3D box constraint: a cluster of fewer points takes the "
                             "depth along its ray at which its box projects onto its 2D box "
                             "(0 = off, as the paper)")
                ->check(CLI::NonNegativeNumber),
            command
                ->add_option("--front-check-reach", front_check_reach,
                             "The front check reads a cluster the image's border cuts together "
                             "with the scan points joined to it beyond the frustum, up to this "
                             "far from its centroid [m] (0 = the cluster alone)")
                ->check(CLI::Range(0.0, 50.0)),
            command
                ->add_option("--front-check-link", front_check_link,
                             "The longest gap a chain of scan points bridges for "
                             "--front-check-reach [m]")
                ->check(CLI::Range(0.01, 5.0)),
            command
                ->add_option(
                    "--front-check-grow-height", front_check_grow_height,
                    "Only scan points this far above the ground join --front-check-reach's "
                    "chains [m]: a kerb or pavement would link every parked car")
                ->check(CLI::Range(0.0, 3.0)),
            command->add_flag("--front-check-grow-all", front_check_grow_all,
                              "Grow every cluster through the scan for --front-check-reach, not "
                              "only the cut ones"),
            command
                ->add_option("--box-fit", box_fit,
                             "Move each box along its viewing ray until it holds this share of "
                             "its cluster's points in bird's-eye view (0 = off, the paper's)")
                ->check(CLI::Range(0.0, 1.0)),
            command
                ->add_option("--box-fit-margin", box_fit_margin,
                             "Grow the box by this much for --box-fit's test [m]")
                ->check(CLI::Range(0.0, 10.0)),
            command
                ->add_option("--yaw", yaw,
                             "Regress yaw as a raw angle (paper), as sin and cos, or as the axis "
                             "(sin and cos of twice the angle) with its direction from sin and cos")
                ->check(CLI::IsMember(NamesOf(kYawNames))),
            command
                ->add_option("--frame", frame,
                             "Describe and regress the object in the LiDAR frame (paper) or in "
                             "its own frame: the frustum's ray along +x, heights from the ground")
                ->check(CLI::IsMember(NamesOf(kObjectFrameNames))),
            command->add_option("--learner", learner, "Learner of every box target")
                ->check(CLI::IsMember(LearnerKinds())),
            command->add_option("--scorer-learner", scorer_learner, "Learner of the cluster scorer")
                ->check(CLI::IsMember(LearnerKinds())),
            command->add_option("--C", C, "SVR penalty"),
            command->add_option("--epsilon", epsilon, "SVR tube half-width"),
            command->add_option("--gamma", gamma, "RBF gamma (0 = 'scale')"),
            command->add_flag("--grid-search", grid_search,
                              "SVR: choose C, epsilon, gamma per target by 5-fold CV"),
            command
                ->add_option("--gbdt-rounds", gbdt_rounds,
                             "GBDT: boosting rounds at most (early stopping on a 15 % fold "
                             "chooses fewer)")
                ->check(CLI::PositiveNumber),
            command->add_option("--gbdt-depth", gbdt_depth, "GBDT: tree depth")
                ->check(CLI::PositiveNumber),
            command->add_option("--gbdt-eta", gbdt_eta, "GBDT: learning rate (shrinkage)")
                ->check(CLI::PositiveNumber),
            command->add_flag("--shared-model", shared_model,
                              "One model for every class of --classes (the paper) instead of one "
                              "model per class"),
            command->add_flag("!--no-class-settings", class_settings,
                              "Per-class models: every class with the options' segmentation "
                              "settings (default: pedestrians, cycles, cones and barriers get "
                              "their own)"),
            command
                ->add_option("--min-class-objects", min_class_objects,
                             "Per-class models: a class with fewer training objects is skipped "
                             "(and reported)")
                ->check(CLI::PositiveNumber),
        };
        options.insert(options.end(), step4.begin(), step4.end());
    }

    bool Given(const std::string& name) const {
        for (const CLI::Option* option : options) {
            if (option->check_lname(name.substr(2))) return option->count() > 0;
        }
        throw std::logic_error("DetectorArgs: no option " + name);
    }

    /// Training from an observation store: steps 1-3 are fixed by the store's configuration;
    /// only step 4's options (the learner, the yaw encoding, the box fit) may change it.
    DetectorConfig OnStoreConfig(DetectorConfig config, int threads) const {
        const std::vector<std::string> step4 = {"--learner",
                                                "--scorer-learner",
                                                "--C",
                                                "--epsilon",
                                                "--gamma",
                                                "--grid-search",
                                                "--gbdt-rounds",
                                                "--gbdt-depth",
                                                "--gbdt-eta",
                                                "--yaw",
                                                "--min-class-objects",
                                                "--box-fit",
                                                "--box-fit-margin",
                                                "--axis-check-points",
                                                "--projection-fit-points",
                                                "--axis-check-criterion"};
        for (const CLI::Option* option : options) {
            const std::string name = "--" + option->get_lnames().front();
            if (option->count() > 0 && std::find(step4.begin(), step4.end(), name) == step4.end()) {
                throw CLI::ValidationError(name,
                                           "is fixed by the observation store (steps 1-3 "
                                           "ran with it): observe again to change it");
            }
        }
        if (paper) throw CLI::ValidationError("--paper", "is fixed by the observation store");
        const DetectorConfig mine = ToConfig(threads);
        LearnerConfig& l = config.regression.learner;
        auto take = [&](const char* name, auto member) {
            if (Given(name)) l.*member = mine.regression.learner.*member;
        };
        take("--learner", &LearnerConfig::kind);
        if (Given("--scorer-learner")) config.scorer.learner.kind = mine.scorer.learner.kind;
        take("--grid-search", &LearnerConfig::grid_search);
        if (Given("--C") || Given("--epsilon") || Given("--gamma"))
            l.svr = mine.regression.learner.svr;
        if (Given("--gbdt-rounds") || Given("--gbdt-depth") || Given("--gbdt-eta"))
            l.gbdt = mine.regression.learner.gbdt;
        if (Given("--yaw")) config.regression.yaw = mine.regression.yaw;
        if (Given("--min-class-objects")) config.min_class_objects = min_class_objects;
        if (Given("--box-fit")) config.box_fit.min_share = box_fit;
        if (Given("--box-fit-margin")) config.box_fit.margin = box_fit_margin;
        // The axis check reads the outlines of a store observed with either check on.
        if (Given("--axis-check-points")) {
            if (axis_check_points > 0 && !KeepsOutlines(config)) {
                throw CLI::ValidationError("--axis-check-points",
                                           "needs outlines, which this store has none of "
                                           "(observed with both checks off)");
            }
            config.axis_choice.min_points = axis_check_points;
        }
        if (Given("--projection-fit-points")) {
            config.projection_fit.max_points = projection_fit_points;
        }
        if (Given("--axis-check-criterion")) {
            config.axis_choice.lshape.criterion = mine.axis_choice.lshape.criterion;
        }
        for (const std::string& setting : settings) {
            // Step 4's settings only: steps 1-3 ran when the store was observed.
            const bool step4_setting =
                setting.starts_with("regression/") || setting.starts_with("scorer/learner/") ||
                setting.starts_with("box_fit/") || setting.starts_with("projection_fit/") ||
                setting.starts_with("min_class_objects=");
            if (!step4_setting) {
                throw CLI::ValidationError("--set " + setting,
                                           "is fixed by the observation store (steps 1-3 ran "
                                           "with it): observe again to change it");
            }
        }
        config = WithSettings(std::move(config), settings);
        config.regression.threads = threads;
        return config;
    }

    /// The configuration for `classes` (one model per class unless --shared-model).
    DetectorConfig ToConfig(int threads, const std::vector<std::string>& classes) const {
        DetectorConfig config = ToConfig(threads);
        if (!shared_model) config.classes = classes;
        config.class_settings = class_settings;
        config.min_class_objects = min_class_objects;
        return config;
    }

    DetectorConfig ToConfig(int threads) const {
        DetectorConfig config = paper ? DetectorConfig::Paper() : defaults;
        // Without --paper every option applies (its value is the default when not given).
        auto use = [&](const char* name) { return !paper || Given(name); };
        if (use("--cluster-rule")) config.cluster.rule = ValueOf(cluster_rule, kClusterRuleNames);
        if (use("--fit-cluster")) config.scorer.fit_on_right_cluster = fit_cluster == "right";
        if (use("--features")) config.features.blocks = FeatureBlocksOf(feature_set);
        if (use("--esf-samples")) config.features.esf.samples = esf_samples;
        if (use("--esf-grid")) config.features.esf.grid = esf_grid;
        if (use("--esf-bins")) config.features.esf.bins = esf_bins;
        if (use("--grid-cells")) config.features.grid.cells = grid_cells;
        if (use("--grid-cell-size")) config.features.grid.cell_size = grid_cell_size;
        if (use("--ground")) config.ground.method = ValueOf(ground, kGroundMethodNames);
        if (use("--truncated-extension")) config.frustum.truncated_extension = truncated_extension;
        if (use("--eps")) config.dbscan.eps = eps;
        if (use("--min-samples")) config.dbscan.min_samples = min_samples;
        if (use("--range-adaptive")) config.dbscan.reference_depth = reference_depth;
        if (use("--min-samples-far")) config.dbscan.min_samples_far = min_samples_far;
        if (use("--reference-scan-points")) {
            config.dbscan.reference_scan_points = reference_scan_points;
        }
        if (use("--split-eps-ratio")) config.split.eps_ratio = split_eps_ratio;
        if (use("--split-growth")) config.split.max_growth = split_growth;
        if (use("--centre")) config.regression.centre = ValueOf(centre, kCentreNames);
        if (use("--yaw")) config.regression.yaw = ValueOf(yaw, kYawNames);
        if (use("--heading-snap")) config.heading_snap.max_difference_deg = heading_snap;
        if (use("--heading-snap-points")) config.heading_snap.min_points = heading_snap_points;
        if (use("--front-check-points")) {
            config.front_choice.min_points = front_check_points;
        }
        if (use("--axis-check-points")) config.axis_choice.min_points = axis_check_points;
        if (use("--projection-fit-points")) {
            config.projection_fit.max_points = projection_fit_points;
        }
        if (use("--axis-check-criterion")) {
            config.axis_choice.lshape.criterion =
                ValueOf(axis_check_criterion, kLShapeCriterionNames);
        }
        ScanGrowthConfig& growth = config.front_choice.scan_growth;
        if (use("--front-check-reach")) growth.reach = front_check_reach;
        if (use("--front-check-link")) growth.link = front_check_link;
        if (use("--front-check-grow-height")) growth.min_height = front_check_grow_height;
        if (use("--front-check-grow-all")) growth.truncated_only = !front_check_grow_all;
        if (use("--box-fit")) config.box_fit.min_share = box_fit;
        if (use("--box-fit-margin")) config.box_fit.margin = box_fit_margin;
        if (use("--frame")) config.frame = ValueOf(frame, kObjectFrameNames);
        if (config.frame != ObjectFrame::kObject) {
            // The checks exist in the object frame only: off there unless asked for, which
            // CheckDetectorConfig then refuses.
            if (!Given("--front-check-points")) config.front_choice.min_points = 0;
            if (!Given("--axis-check-points")) config.axis_choice.min_points = 0;
        }
        for (const char* growth_option : {"--front-check-reach", "--front-check-link",
                                          "--front-check-grow-height", "--front-check-grow-all"}) {
            if (config.frame != ObjectFrame::kObject && Given(growth_option)) {
                // The growth serves the front check, which the LiDAR frame does not have.
                throw std::invalid_argument(std::string(growth_option) +
                                            " needs --frame object (the front check's)");
            }
        }
        LearnerConfig& l = config.regression.learner;
        if (use("--learner")) l.kind = learner;
        if (Given("--scorer-learner")) config.scorer.learner.kind = scorer_learner;
        if (use("--C")) l.svr.C = C;
        if (use("--epsilon")) l.svr.epsilon = epsilon;
        if (use("--gamma")) l.svr.gamma = gamma;
        if (use("--grid-search")) l.grid_search = grid_search;
        if (use("--gbdt-rounds")) l.gbdt.max_rounds = gbdt_rounds;
        if (use("--gbdt-depth")) l.gbdt.max_depth = gbdt_depth;
        if (use("--gbdt-eta")) l.gbdt.learning_rate = gbdt_eta;
        config = WithSettings(std::move(config), settings);
        config.regression.threads = threads;
        CheckDetectorConfig(config);  // the library's rules, before any data is read
        return config;
    }
};

/// Says which classes training skipped (per-class models).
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

/// Shared by the three commands.
struct RunArgs {
    DatasetArgs data;
    ProposalArgs proposals;
    ProposalSourceArgs sources;
    bool paper_filters = false;
    int threads = 0;

    void Register(CLI::App* command) {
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
    InstanceFilter Filter() const {
        InstanceFilter filter;
        filter.paper = paper_filters;
        return filter;
    }
    RunInfo Info(const std::string& protocol) const {
        RunInfo info;
        info.dataset = data.dataset;
        info.dataroot = data.dataroot;
        if (data.dataset == "nuscenes") info.version = data.version;
        info.split = !data.scenes.empty() ? "scenes:" + Join(data.scenes, ",") : data.split;
        info.classes = Join(data.classes, ",");
        info.filters = Filter().Describe();
        info.protocol = protocol;
        return info;
    }
};

CollectResult Collect(const RunArgs& args, const Dataset& dataset, const Detector& detector,
                      const CollectOptions& collect_options = {}) {
    ProgressBar bar("observing frames");
    ProposalFunction propose;
    std::unique_ptr<ProposalSource> source;
    const ProposalSourceOptions options = args.sources.ToOptions(args.proposals.config);
    if (options.kind != ProposalKind::kGroundTruth) {
        source = MakeProposalSource(options);
        source->CheckDataset(dataset);
        propose = ProposalsOfClasses(*source, args.data.classes);
    }
    CollectResult result = CollectObjects(
        dataset, detector, args.proposals.config, args.Filter(), args.threads,
        [&bar](size_t done, size_t total) { bar.Update(done, total); }, propose, collect_options);
    std::fprintf(stderr,
                 "%d frames, %d proposals (%s), %zu instances (%d without LiDAR points, %d "
                 "removed by the paper's filters, %d detector boxes matched no annotation, %d of "
                 "classes without a trained model) in %.2f s\n",
                 result.frames, result.proposals, args.sources.source.c_str(),
                 result.objects.size(), result.dropped_no_points, result.dropped_paper_filter,
                 result.dropped_unmatched, result.dropped_no_model, result.seconds);
    if (source) {
        for (const std::string& line : source->SkippedSummary()) {
            std::fprintf(stderr, "%s\n", line.c_str());
        }
    }
    if (source && !source->TimesSummary().empty()) {
        std::fprintf(stderr, "%s\n", source->TimesSummary().c_str());
    }
    return result;
}

/// The metrics JSON and, beside it, what a report needs: the per-object records and a gallery
/// of the best, median and worst objects. With `report_dir`, the metrics go there and the HTML
/// report is written too; the report folder appears whole (StagedFolder) or not at all.
void WriteEvalOutputs(const std::string& metrics_path, const std::string& report_dir,
                      const RunInfo& info, const EvalResult& eval, const Detector& detector,
                      const Dataset& dataset, const std::vector<const ObjectRecord*>& objects) {
    std::optional<StagedFolder> report;
    if (!report_dir.empty()) report.emplace(report_dir);
    std::vector<std::string> metrics_files;
    if (!metrics_path.empty()) metrics_files.push_back(metrics_path);
    if (report) metrics_files.push_back(report->path() + "/metrics.json");
    if (metrics_files.empty()) return;
    // The gallery re-runs steps 1-2 on its frames: rendered once, beside the first metrics file.
    const std::string gallery = GalleryPathFor(metrics_files.front());
    RenderGallery(dataset, detector, objects, eval, gallery);
    for (const std::string& path : metrics_files) {
        WriteFileAtomic(path, MetricsJson(info, eval, detector));
        WriteFileAtomic(ObjectsPathFor(path), ObjectsJson(objects, eval));
    }
    if (report) {
        ReportInputs inputs;
        inputs.metrics_json = report->path() + "/metrics.json";
        inputs.gallery_dir = gallery;
        WriteReport(inputs, report->path());
        report->Commit();
    }
    if (!metrics_path.empty()) {
        std::printf("wrote %s (and %s)\n", metrics_path.c_str(),
                    ObjectsPathFor(metrics_path).c_str());
        std::printf("wrote the gallery %s\n", gallery.c_str());
    }
    if (report) {
        std::printf("wrote the report %s/index.html (with metrics.json, its objects and gallery)\n",
                    report_dir.c_str());
    }
}

// The samples of `dirs` (observation stores) for training `detector` beside a dataset's objects.
std::vector<TrainingSample> ExtraTrainingSamples(const std::vector<std::string>& dirs,
                                                 const Detector& detector) {
    std::vector<TrainingSample> samples;
    for (const std::string& dir : dirs) {
        ObservationStore store = ReadObservationStore(dir);
        if (!ObservedAlike(store.config, detector.config())) {
            throw DatasetError(dir,
                               "was observed with other steps 1-3 settings than this run's "
                               "(observe it again with the same options)");
        }
        std::fprintf(stderr, "also training on %zu objects of %s (%s)\n", store.samples.size(),
                     dir.c_str(), store.source.dataroot.c_str());
        samples.insert(samples.end(), std::make_move_iterator(store.samples.begin()),
                       std::make_move_iterator(store.samples.end()));
    }
    return samples;
}

void TrainFromStores(const std::vector<std::string>& dirs, const DetectorArgs& detector_args,
                     int threads, const std::string& out) {
    const Stopwatch watch;
    std::vector<ObservationStore> stores;
    for (const std::string& dir : dirs) stores.push_back(ReadObservationStore(dir));
    ObservationStore store;
    try {
        store = MergeObservationStores(std::move(stores));
    } catch (const std::invalid_argument& e) {
        throw DatasetError(Join(dirs, ", "), e.what());
    }
    const double read_s = watch.Seconds();
    Detector detector(detector_args.OnStoreConfig(store.config, threads));
    double features_s = 0.0, regression_s = 0.0;
    const Stopwatch fit_watch;
    detector.Fit(store.samples, &features_s, &regression_s);
    PrintSkipped(detector);
    TrainingRecord record = store.source;
    record.instances = int(store.samples.size());
    record.seconds = fit_watch.Seconds();
    SaveModel(out, detector, record);
    std::printf(
        "read %zu observed objects from %zu store(s) in %.2f s; trained in %.2f s "
        "(features %.2f s, %s %.2f s); wrote %s\n",
        store.samples.size(), dirs.size(), read_s, record.seconds, features_s,
        detector.config().regression.learner.kind.c_str(), regression_s, out.c_str());
}

TrainingRecord RecordOf(const RunArgs& args, int instances, double seconds) {
    TrainingRecord record;
    record.dataset = args.data.dataset;
    record.dataroot = args.data.dataroot;
    record.version = args.data.dataset == "nuscenes" ? args.data.version : "";
    record.split = args.Info("").split;
    record.classes = Join(args.data.classes, ",");
    record.filters = args.Filter().Describe();
    record.instances = instances;
    record.seconds = seconds;
    return record;
}

/// Shard "K/N" (0 <= K < N) as numbers.
std::pair<int, int> ParseShard(const std::string& text) {
    const size_t slash = text.find('/');
    try {
        if (slash == std::string::npos) throw std::invalid_argument("no slash");
        size_t used = 0;
        const int k = std::stoi(text.substr(0, slash), &used);
        if (used != slash) throw std::invalid_argument("K");
        const int n = std::stoi(text.substr(slash + 1), &used);
        if (used != text.size() - slash - 1 || n < 1 || k < 0 || k >= n)
            throw std::invalid_argument("range");
        return {k, n};
    } catch (const std::exception&) {
        throw CLI::ValidationError("--shard", "'" + text + "': expected K/N with 0 <= K < N");
    }
}

void RegisterObserve(CLI::App* app) {
    auto* command = app->add_subcommand(
        "observe",
        "Run steps 1-3 (frustum, ground, DBSCAN, cluster cues, features) on a dataset's objects "
        "once and write them as an observation store (.npy arrays + index.json) for train "
        "--observations; --shard K/N observes scene shard K of N (0-based), for N separate "
        "processes or machines");
    auto args = std::make_shared<RunArgs>();
    auto detector_args = std::make_shared<DetectorArgs>();
    auto out = std::make_shared<std::string>();
    auto shard = std::make_shared<std::string>("0/1");
    args->Register(command);
    detector_args->Register(command);
    command
        ->add_option("--shard", *shard,
                     "Scene shard K/N: scene i (by sorted name) is in "
                     "shard i mod N")
        ->capture_default_str();
    command->add_option("--out", *out, "Store folder to write (replaced once complete)")
        ->required();
    command->callback([args, detector_args, out, shard] {
        const auto [k, n] = ParseShard(*shard);
        const auto dataset = args->data.Open();
        const Detector detector(detector_args->ToConfig(args->threads, args->data.classes));
        CollectOptions options;
        options.samples_only = true;
        options.shard = k;
        options.shards = n;
        CollectResult collected = Collect(*args, *dataset, detector, options);
        const ObservationStore store =
            StoreOfObjects(detector.config(), RecordOf(*args, 0, 0.0), k, n, &collected.objects);
        WriteObservationStore(*out, store);
        std::printf("observed %zu objects of %d frames (shard %d/%d); wrote %s\n",
                    store.objects.size(), collected.frames, k, n, out->c_str());
    });
}

void RegisterTrain(CLI::App* app) {
    auto* command =
        app->add_subcommand("train",
                            "Train a detector on a dataset's objects (ground-truth proposals, or "
                            "detector proposals matched to the ground truth), or on observation "
                            "stores");
    auto args = std::make_shared<RunArgs>();
    auto detector_args = std::make_shared<DetectorArgs>();
    auto out = std::make_shared<std::string>();
    auto stores = std::make_shared<std::vector<std::string>>();
    args->Register(command);
    detector_args->Register(command);
    command->add_option("--out", *out, "Model file to write")->required();
    auto* from_stores =
        command
            ->add_option("--observations", *stores,
                         "Train on these observation stores (from observe; shards merge) instead "
                         "of observing a dataset; only the learner options and --yaw apply")
            ->check(CLI::ExistingDirectory);
    for (const char* name : {"--dataset", "--dataroot"}) {
        command->get_option(name)->required(false)->excludes(from_stores);
    }
    command->callback([args, detector_args, out, stores] {
        if (!stores->empty()) {
            TrainFromStores(*stores, *detector_args, args->threads, *out);
            return;
        }
        if (args->data.dataset.empty() || args->data.dataroot.empty()) {
            throw CLI::RequiredError("--dataset and --dataroot (or --observations)");
        }
        const auto dataset = args->data.Open();
        Detector detector(detector_args->ToConfig(args->threads, args->data.classes));
        // Only what the fit reads is kept of each object (no points): 10^5+ objects fit.
        CollectOptions options;
        options.samples_only = true;
        CollectResult collected = Collect(*args, *dataset, detector, options);
        std::vector<TrainingSample> samples;
        samples.reserve(collected.objects.size());
        for (ObjectRecord& o : collected.objects) samples.push_back(std::move(o.sample));
        collected.objects.clear();
        if (samples.empty()) throw std::invalid_argument("training: no training objects");
        double features_s = 0.0, regression_s = 0.0;
        const Stopwatch watch;
        detector.Fit(samples, &features_s, &regression_s);
        const double seconds = watch.Seconds();
        PrintSkipped(detector);
        SaveModel(*out, detector, RecordOf(*args, int(samples.size()), seconds));
        std::printf("trained on %zu objects in %.2f s (features %.2f s, %s %.2f s); wrote %s\n",
                    samples.size(), seconds, features_s,
                    detector.config().regression.learner.kind.c_str(), regression_s, out->c_str());
    });
}

void RegisterEval(CLI::App* app) {
    auto* command = app->add_subcommand("eval",
                                        "Evaluate a model on a dataset's objects with the paper's "
                                        "metrics (R², IoU, ATE, ASE, AOE, times)");
    auto args = std::make_shared<RunArgs>();
    auto model = std::make_shared<std::string>();
    auto out = std::make_shared<std::string>();
    auto report = std::make_shared<std::string>();
    args->Register(command);
    command->add_option("--model", *model, "Model file from train")->required();
    command->add_option("--out", *out,
                        "Metrics JSON to write (with METRICS.objects.json and METRICS.gallery/ "
                        "beside it, for `report`)");
    command->add_option(
        "--report", *report,
        "Folder for the HTML report (index.html) and its inputs (replaced as a whole "
        "once complete)");
    command->callback([args, model, out, report] {
        TrainingRecord record;
        const Detector detector = LoadModel(*model, &record);
        const auto dataset = args->data.Open();
        const CollectResult collected = Collect(*args, *dataset, detector);
        const auto objects = AllObjects(collected.objects);
        const EvalResult eval = EvaluateDetector(detector, objects, collected.times);
        std::printf("%s", Table1({{"eval", &eval}}).c_str());
        std::printf("\n%s", BreakdownTable(eval).c_str());
        std::printf("\n%s", LearnerTable(detector).c_str());
        if (objects.empty()) {
            std::printf("\nno objects, so no time per object\n");
        } else {
            std::printf(
                "\nper object: %.3f +- %.3f ms (frustum %.3f, ground %.3f, dbscan %.3f, "
                "features %.3f, regression %.3f); fallbacks: %d no cluster, %d no points\n",
                eval.total.mean, eval.total.std, eval.frustum.mean, eval.ground.mean,
                eval.segmentation.mean, eval.features.mean, eval.regression.mean, eval.fallbacks,
                eval.empties);
        }
        PrintClusterChoice("eval", eval);
        RunInfo info = args->Info("eval");
        info.model = *model;
        WriteEvalOutputs(*out, *report, info, eval, detector, *dataset, objects);
    });
}

void RegisterExperiment(CLI::App* app) {
    auto* command = app->add_subcommand(
        "experiment",
        "Train and test on one dataset: the paper's protocol, split by time or by scene");
    auto args = std::make_shared<RunArgs>();
    auto detector_args = std::make_shared<DetectorArgs>();
    auto protocol = std::make_shared<std::string>("paper");
    auto seed = std::make_shared<uint64_t>(0);
    auto train_fraction = std::make_shared<double>(0.8);
    auto train_scenes = std::make_shared<std::vector<std::string>>();
    auto test_scenes = std::make_shared<std::vector<std::string>>();
    auto out = std::make_shared<std::string>();
    args->Register(command);
    detector_args->Register(command);
    command
        ->add_option("--protocol", *protocol,
                     "paper: random split of instances (as the paper; the same car may be in "
                     "both sets); time: in every scene the first --train-fraction of the samples "
                     "train, --gap samples are dropped, the rest test; scene: split by scene")
        ->check(CLI::IsMember({"paper", "time", "scene"}))
        ->capture_default_str();
    command->add_option("--seed", *seed, "Seed of the paper protocol's random split")
        ->capture_default_str();
    command
        ->add_option("--train-fraction", *train_fraction,
                     "Paper protocol: share of instances for training; time protocol: share of "
                     "each scene's samples")
        ->check(CLI::Range(0.05, 0.95))
        ->capture_default_str();
    auto gap = std::make_shared<int>(5);
    command
        ->add_option("--gap", *gap,
                     "Time protocol: samples dropped between the training and the test part")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    auto validation = std::make_shared<bool>(false);
    command->add_flag("--validation", *validation,
                      "Time protocol, for choosing settings: split the training part again by "
                      "the same rule and test on its later part (the test part is never read)");
    command->add_option("--train-scenes", *train_scenes, "Scene protocol: training scenes")
        ->delimiter(',');
    command->add_option("--test-scenes", *test_scenes, "Scene protocol: test scenes")
        ->delimiter(',');
    auto also_train = std::make_shared<std::vector<std::string>>();
    command->add_option("--also-train", *also_train,
                        "Observation stores (`observe --out`) of other datasets whose objects "
                        "join the training part, e.g. another sensor's drive; observed with the "
                        "same steps 1-3 settings");
    auto report = std::make_shared<std::string>();
    command->add_option("--out", *out,
                        "Metrics JSON of the test set to write (with METRICS.objects.json and "
                        "METRICS.gallery/ beside it, for `report`)");
    command->add_option("--report", *report,
                        "Folder for the HTML report of the test set (index.html) and its inputs "
                        "(replaced as a whole once complete)");
    command->callback([=] {
        if (*validation && *protocol != "time") {
            throw std::invalid_argument("--validation needs --protocol time");
        }
        const auto dataset = args->data.Open();
        Detector detector(detector_args->ToConfig(args->threads, args->data.classes));
        const CollectResult collected = Collect(*args, *dataset, detector);
        ObjectSplit split;
        std::string description;
        if (*protocol == "paper") {
            split = SplitRandomly(collected.objects, *train_fraction, *seed);
            description = "paper (random " + std::to_string(int(*train_fraction * 100 + 0.5)) +
                          "/" + std::to_string(100 - int(*train_fraction * 100 + 0.5)) +
                          " split of instances, seed " + std::to_string(*seed) + ")";
        } else if (*protocol == "time") {
            split = SplitByTime(collected.objects, *train_fraction, *gap);
            description = "time (first " + std::to_string(int(*train_fraction * 100 + 0.5)) +
                          " % of each scene's samples train, " + std::to_string(*gap) +
                          " dropped, the rest test)";
            if (*validation) {
                split = SplitByTime(split.train, *train_fraction, *gap);
                description = "time, validation (" + description +
                              "; its training part split again by the same rule)";
            }
        } else {
            const SceneLists lists = ResolveSceneSplit(*dataset, *train_scenes, *test_scenes);
            split = SplitByScene(collected.objects, lists.train, lists.test);
            description = "scene (train: " + Join(lists.train, ",") +
                          "; test: " + Join(lists.test, ",") + ")";
        }
        std::fprintf(stderr, "protocol %s: %zu train, %zu test objects\n", description.c_str(),
                     split.train.size(), split.test.size());
        const std::vector<TrainingSample> extra = ExtraTrainingSamples(*also_train, detector);
        const TrainTimes times = TrainDetector(split.train, extra, &detector);
        PrintSkipped(detector);
        std::map<std::string, int> unserved;
        split.train = ServedObjects(detector, split.train);
        split.test = ServedObjects(detector, split.test, &unserved);
        for (const auto& [name, count] : unserved) {
            std::printf("left out of the test set: %d objects of class %s (no trained model)\n",
                        count, name.c_str());
        }
        const EvalResult train_eval = EvaluateDetector(detector, split.train, collected.times);
        const EvalResult test_eval = EvaluateDetector(detector, split.test, collected.times);
        std::printf("protocol: %s\nfilters: %s\n\n", description.c_str(),
                    args->Filter().Describe().c_str());
        std::printf("%s\n", Table1({{"train", &train_eval}, {"test", &test_eval}}).c_str());
        std::printf("Test set: %s\n", BreakdownTable(test_eval).c_str());
        std::printf("%s", Table2(split.train, times, test_eval).c_str());
        std::printf("%s", LearnerTable(detector).c_str());
        PrintClusterChoice("test", test_eval);
        std::printf("fallbacks on test: %d no cluster, %d no points\n", test_eval.fallbacks,
                    test_eval.empties);
        WriteEvalOutputs(*out, *report, args->Info(description), test_eval, detector, *dataset,
                         split.test);
    });
}

}  // namespace

void RegisterPipeline(CLI::App* app) {
    RegisterObserve(app);
    RegisterTrain(app);
    RegisterEval(app);
    RegisterExperiment(app);
}

}  // namespace frustum3d::cli
