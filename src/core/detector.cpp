#include "frustum3d/core/detector.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "frustum3d/core/class_settings.hpp"
#include "frustum3d/core/lshape.hpp"
#include "frustum3d/core/median.hpp"
#include "frustum3d/core/parallel.hpp"
#include "frustum3d/core/random.hpp"
#include "frustum3d/core/timer.hpp"
#include "frustum3d/core/transform.hpp"

namespace frustum3d {
namespace {

// Points kept per candidate once the cluster choice is made (see Segment).
constexpr Eigen::Index kKeptCandidatePoints = 512;

// The median depth along the axis of the frustum's object points: where its points mostly are,
// for the range adaptation of DBSCAN. `scratch` is reused.
double MedianDepth(const PointsView& points, const std::vector<int>& indices,
                   const FrustumAxis& axis, std::vector<double>* scratch) {
    scratch->clear();
    for (const int i : indices) {
        scratch->push_back((points.col(i).cast<double>() - axis.origin).dot(axis.direction));
    }
    return MedianInPlace(*scratch, 0.0);
}

// The proposal's 2D box in normalised image coordinates, with the camera seen from the object
// frame.
ProposalView ProposalViewOf(const PinholeCamera& camera, const Box2D& box,
                            const Transform& T_object_lidar) {
    ProposalView view;
    view.T_cam_object = camera.T_cam_lidar * T_object_lidar.inverse(Eigen::Isometry);
    const double fx = camera.K(0, 0), fy = camera.K(1, 1), cx = camera.K(0, 2), cy = camera.K(1, 2);
    view.box = {(box.x1 - cx) / fx, (box.y1 - cy) / fy, (box.x2 - cx) / fx, (box.y2 - cy) / fy};
    const BorderCuts cut = BorderCutsOf(box, camera.width, camera.height);
    view.cut_left = cut.left;
    view.cut_top = cut.top;
    view.cut_right = cut.right;
    view.cut_bottom = cut.bottom;
    view.valid = fx > 0.0 && fy > 0.0 && std::isfinite(view.box.x1) && std::isfinite(view.box.x2) &&
                 std::isfinite(view.box.y1) && std::isfinite(view.box.y2);
    return view;
}

}  // namespace

DetectorConfig DetectorConfig::Paper() {
    DetectorConfig config;
    config.cluster.rule = ClusterChoiceConfig::Rule::kLargest;
    config.ground.method = GroundConfig::Method::kRansac;  // one plane per frame
    config.dbscan.reference_depth = 0.0;                   // one min_samples for every frustum
    config.dbscan.reference_scan_points = 0;               // and every sensor
    config.split.eps_ratio = 0.0;                          // DBSCAN's clusters as they are
    config.features.blocks = {"esf", "statistics"};
    config.features.esf.samples = 20000;  // the original ESF's
    config.regression = BoxRegressorConfig::Paper();
    config.frame = ObjectFrame::kLidar;
    config.heading_snap.max_difference_deg = 0.0;
    config.front_choice.min_points = 0;
    config.axis_choice.min_points = 0;
    config.projection_fit.max_points = 0;
    config.box_fit.min_share = 0.0;
    return config;
}

bool KeepsOutlines(const DetectorConfig& config) {
    return config.front_choice.min_points > 0 || config.axis_choice.min_points > 0;
}

Transform ObjectFrameOf(const FrustumAxis& axis, const GroundPlane& plane) {
    const double bearing = std::atan2(axis.direction.y(), axis.direction.x());
    Transform T = Transform::Identity();
    T.linear() = Eigen::AngleAxisd(-bearing, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    // Minus the plane's height at the sensor: heights then count from the road, whatever the
    // sensor's mounting height.
    const double road_at_sensor = plane.HeightAt(0.0, 0.0);
    if (std::isfinite(road_at_sensor)) T.translation().z() = -road_at_sensor;
    return T;
}

Box3D TransformBox(const Transform& T, const Box3D& box) {
    Box3D out = box;
    out.center = T * box.center;
    out.yaw = TransformYaw(T.linear(), box.yaw);
    return out;
}

void StageTimes::Add(const StageTimes& other) {
    frustum_ms += other.frustum_ms;
    ground_ms += other.ground_ms;
    projection_ms += other.projection_ms;
    ground_fit_ms += other.ground_fit_ms;
    segmentation_ms += other.segmentation_ms;
    features_ms += other.features_ms;
    regression_ms += other.regression_ms;
    motion_ms += other.motion_ms;
    objects += other.objects;
    frames += other.frames;
}

Detector::Detector(DetectorConfig config)
    : config_(std::move(config)), features_(config_.features) {
    CheckGroundConfig(config_.ground);
    CheckClusterSplitConfig(config_.split);
    if (!(config_.anchor_length > 0.0 && config_.anchor_width > 0.0 &&
          std::isfinite(config_.anchor_length) && std::isfinite(config_.anchor_width))) {
        throw std::invalid_argument(
            "detector: anchor_length and anchor_width (the typical object size) must be finite "
            "and > 0");
    }
    const FrontChoiceConfig& check = config_.front_choice;
    if (check.jitter_copies < 0 || check.jitter_copies > kMaxJitterCopies ||
        !(check.jitter_along >= 0.0) || !std::isfinite(check.jitter_along) ||
        !(check.jitter_yaw >= 0.0) || !std::isfinite(check.jitter_yaw)) {
        throw std::invalid_argument("detector: front_choice jitter_copies must be in [0, " +
                                    std::to_string(kMaxJitterCopies) +
                                    "], jitter_along and jitter_yaw finite and >= 0");
    }
    CheckScanGrowthConfig(check.scan_growth);
    CheckAxisChoiceConfig(config_.axis_choice);
    CheckProjectionFitConfig(config_.projection_fit);
    // The checks' cues read heights above the ground and the heading against the frustum's
    // ray: in the LiDAR frame (the paper's) there is no check.
    if (config_.frame != ObjectFrame::kObject) {
        config_.front_choice.min_points = 0;
        config_.axis_choice.min_points = 0;
    }
    for (size_t k = 0; k < config_.classes.size(); ++k) {
        const std::string& name = config_.classes[k];
        if (name.empty() || std::find(config_.classes.begin(), config_.classes.begin() + long(k),
                                      name) != config_.classes.begin() + long(k)) {
            throw std::invalid_argument("detector: class list has an empty or repeated class '" +
                                        name + "'");
        }
        class_models_.emplace_back(ClassConfig(config_, name));
    }
}

Detector::Detector(DetectorConfig config, FeatureExtractor features, BoxRegressor regressor,
                   PriorBox prior, ClusterScorer scorer, ClusterScorer confidence,
                   FrontChooser front, AxisChooser axis)
    : config_(std::move(config)),
      features_(std::move(features)),
      regressor_(std::move(regressor)),
      prior_(prior),
      scorer_(std::move(scorer)),
      confidence_(std::move(confidence)),
      front_(std::move(front)),
      axis_(std::move(axis)) {
    CheckGroundConfig(config_.ground);  // a model file's, before any use
    CheckScanGrowthConfig(config_.front_choice.scan_growth);
    CheckAxisChoiceConfig(config_.axis_choice);
    if (regressor_.fitted() && features_.fitted() &&
        regressor_.NumFeatures() != features_.OutputSize()) {
        throw std::invalid_argument(
            "detector: the regressors expect " + std::to_string(regressor_.NumFeatures()) +
            " features but the feature extractor makes " + std::to_string(features_.OutputSize()));
    }
}

int Detector::Segment(const PointsView& points, const std::vector<int>& object,
                      const std::vector<int>& labels, const CueContext& cue_context,
                      ObjectObservation* observation, std::vector<int>* chosen) const {
    CollectCandidates(points, object, labels, observation->clusters, config_.scorer,
                      &observation->candidates);
    std::vector<ClusterCandidate>& candidates = observation->candidates;
    // Only the learned rule reads the cues (the fixed rules keep the candidates for the
    // right-cluster measure alone).
    const bool learned = config_.cluster.rule == ClusterChoiceConfig::Rule::kLearned;
    if (learned) ComputeClusterCues(cue_context, &candidates);
    const ClusterChoice choice =
        ChooseCluster(points, object, labels, observation->axis, config_.cluster, chosen);
    int label = choice.label;
    observation->chosen_candidate = -1;
    for (size_t k = 0; k < candidates.size(); ++k) {
        if (candidates[k].label == label) observation->chosen_candidate = int(k);
    }
    if (learned && candidates.size() > 1) {
        if (scorer_.fitted()) {
            const int k = scorer_.Choose(candidates);
            observation->chosen_candidate = k;
            label = candidates[size_t(k)].label;
            *chosen = candidates[size_t(k)].indices;
        } else {
            observation->choice_deferred = true;
        }
    }
    // A made choice needs the candidates' points only for the right-cluster measure: an even
    // subsample bounds the memory of observing a large dataset.
    if (!observation->choice_deferred) {
        for (ClusterCandidate& c : candidates) {
            const Eigen::Index n = c.points.cols();
            if (n <= kKeptCandidatePoints) continue;
            Points kept(3, kKeptCandidatePoints);
            for (Eigen::Index i = 0; i < kKeptCandidatePoints; ++i)
                kept.col(i) = c.points.col(i * n / kKeptCandidatePoints);
            c.points = std::move(kept);
        }
    }
    observation->cluster_points = int(chosen->size());
    observation->fallback = choice.fallback;
    observation->empty = choice.empty || chosen->empty();
    return label;
}

FeatureContext Detector::FeatureContextOf(const ObjectObservation& observation,
                                          const FrameContext& frame, const PinholeCamera& camera,
                                          const Box2D& box) const {
    const Transform& T = observation.T_object_lidar;
    FeatureContext context;
    context.axis.origin = T * observation.axis.origin;
    context.axis.direction = T.linear() * observation.axis.direction;
    const Eigen::Vector3d ray_ego = frame.T_ego_lidar.linear() * observation.axis.direction;
    context.ego_bearing = std::atan2(ray_ego.y(), ray_ego.x());
    const double fx = camera.K(0, 0), fy = camera.K(1, 1), cx = camera.K(0, 2), cy = camera.K(1, 2);
    context.box_angles = {std::atan((box.x1 - cx) / fx), std::atan((box.y1 - cy) / fy),
                          std::atan((box.x2 - cx) / fx), std::atan((box.y2 - cy) / fy)};
    const BorderCuts cut = BorderCutsOf(box, camera.width, camera.height);
    context.truncated_left = cut.left;
    context.truncated_top = cut.top;
    context.truncated_right = cut.right;
    context.truncated_bottom = cut.bottom;
    return context;
}

void Detector::Describe(Points* cluster, const Eigen::Vector3d& centroid,
                        const Transform& T_object_lidar, const FeatureContext& context,
                        FeatureWorkspace* workspace, Eigen::VectorXd* raw, BoxAnchor* anchor,
                        const ClusterCandidate* candidate) const {
    // Steps 3-4 see the object in its own frame (identity in the LiDAR frame).
    const Eigen::Matrix3f R = T_object_lidar.linear().cast<float>();
    const Eigen::Vector3f t = T_object_lidar.translation().cast<float>();
    if (config_.frame == ObjectFrame::kObject) {
        for (Eigen::Index i = 0; i < cluster->cols(); ++i)
            cluster->col(i) = R * cluster->col(i) + t;
    }
    raw->resize(features_.RawSize());
    features_.RawFeatures(*cluster, workspace, *raw, context);
    *anchor = BoxAnchor{};
    anchor->centre = centroid;
    if (config_.box_fit.min_share > 0.0) FootprintOf(*cluster, &anchor->footprint);
    if (KeepsOutlines(config_)) {
        if (candidate != nullptr && candidate->grown.cols() > 0) {
            // The object frame, as the cluster's (GrowCandidates keeps at most the cap).
            OutlinePoints grown(3,
                                std::min<Eigen::Index>(candidate->grown.cols(), kMaxOutlinePoints));
            for (Eigen::Index i = 0; i < grown.cols(); ++i)
                grown.col(i) = R * candidate->grown.col(i) + t;
            OutlineOf(*cluster, context.ego_bearing, &anchor->outline, &grown);
        } else {
            OutlineOf(*cluster, context.ego_bearing, &anchor->outline);
        }
        const Box2D& a = context.box_angles;
        anchor->outline.box_angles = {a.x1, a.y1, a.x2, a.y2};
        anchor->outline.truncated = context.truncated_left || context.truncated_right ||
                                    context.truncated_top || context.truncated_bottom;
    }
    const bool amodal = config_.regression.centre == BoxRegressorConfig::Centre::kAmodalOffset;
    const bool snap = config_.heading_snap.max_difference_deg > 0.0 &&
                      cluster->cols() >= config_.heading_snap.min_points;
    if (!amodal && !snap) return;
    const BevRectangle rect = FitLShape(*cluster);
    anchor->lshape_valid = snap && rect.valid;
    anchor->lshape_heading = rect.heading;
    if (amodal) {
        Eigen::Vector3d in_frame = T_object_lidar * centroid;
        in_frame.head<2>() = AmodalCentre(rect, context.axis.origin.head<2>(),
                                          config_.anchor_length, config_.anchor_width);
        anchor->centre = T_object_lidar.inverse(Eigen::Isometry) * in_frame;
    }
}

double SnapHeading(double learned, const BoxAnchor& anchor, const HeadingSnapConfig& config) {
    if (!anchor.lshape_valid || config.max_difference_deg <= 0.0) return learned;
    constexpr double kQuarter = 0.5 * std::numbers::pi;
    // The L-shape direction nearest to the learned heading, among the four a + k pi/2.
    const double offset = WrapAngle(learned - anchor.lshape_heading);
    const double nearest = anchor.lshape_heading + kQuarter * std::round(offset / kQuarter);
    const double difference = std::abs(WrapAngle(learned - nearest));
    return difference <= config.max_difference_deg * std::numbers::pi / 180.0 ? WrapAngle(nearest)
                                                                              : learned;
}

struct Detector::ObserveBuffers {
    std::vector<int> frustum, object, labels, chosen;
    std::vector<double> depths;
    DbscanWorkspace dbscan;
    ClusterSplitWorkspace split;
    FeatureWorkspace features;
    Points cluster;
    const PointBlocks* blocks = nullptr;  ///< the frame's, for the scan growth
    std::vector<int> grown;
};

void Detector::GrowCandidates(const PointsView& points, const GroundPlane& plane,
                              bool every_candidate, ObjectObservation* observation,
                              ObserveBuffers* buffers) const {
    ObserveBuffers& b = *buffers;
    // Per thread, so that the buffers keep their capacity from frame to frame.
    thread_local ScanGrowthWorkspace workspace;
    std::vector<ClusterCandidate>& candidates = observation->candidates;
    for (size_t k = 0; k < candidates.size(); ++k) {
        const bool may_be_described =
            every_candidate || (int(k) == observation->chosen_candidate && !observation->fallback);
        if (!may_be_described ||
            int(candidates[k].indices.size()) < config_.front_choice.min_points)
            continue;
        GrowThroughScan(points, plane, config_.ground, candidates[k].indices,
                        config_.front_choice.scan_growth, &workspace, &b.grown, b.blocks);
        ClusterCandidate& c = candidates[k];
        const size_t n = b.grown.size();
        const size_t kept = std::min<size_t>(n, kMaxOutlinePoints);
        c.grown.resize(3, Eigen::Index(kept));
        for (size_t i = 0; i < kept; ++i)
            c.grown.col(Eigen::Index(i)) = points.col(b.grown[i * n / kept]);
    }
}

std::vector<ObjectObservation> Detector::Observe(const PointsView& points,
                                                 const std::vector<PinholeCamera>& cameras,
                                                 const std::vector<Proposal2D>& proposals,
                                                 StageTimes* times,
                                                 std::vector<ObjectTrace>* traces,
                                                 const FrameContext& frame) const {
    StageTimes local;
    if (traces != nullptr) traces->assign(proposals.size(), ObjectTrace{});
    local.frames = 1;
    local.objects = int(proposals.size());
    std::vector<ObjectObservation> observations(proposals.size());
    // Each proposal's model, before any work: a class without one is an error of the caller.
    std::vector<int> models(proposals.size(), -1);
    for (size_t p = 0; p < proposals.size(); ++p) {
        if (per_class()) models[p] = ClassModelIndex(proposals[p].detection_class);
    }

    // Step 2 needs the ground plane of the whole frame: fitted once, used by every frustum (the
    // class models share the frame-level settings).
    Stopwatch watch;
    thread_local GroundMap ground;  // its buffers keep their capacity from frame to frame
    ground.Fit(points, FitGroundPlane(points, config_.ground), config_.ground);
    local.ground_fit_ms = watch.Milliseconds();
    local.ground_ms += local.ground_fit_ms;

    // Step 1: each camera's projection once, then one crop per proposal.
    watch.Restart();
    // Per thread, so that the index buffers keep their capacity from frame to frame.
    thread_local std::vector<ProjectedPoints> projected;
    if (projected.size() < cameras.size()) projected.resize(cameras.size());
    std::vector<bool> needed(cameras.size(), false);
    for (const Proposal2D& proposal : proposals) {
        if (proposal.camera < 0 || size_t(proposal.camera) >= cameras.size()) {
            throw std::invalid_argument("proposal camera index " + std::to_string(proposal.camera) +
                                        " out of range");
        }
        needed[proposal.camera] = true;
    }
    PointBlocks blocks;
    ComputePointBlocks(points, &blocks);
    for (size_t c = 0; c < cameras.size(); ++c) {
        if (needed[c]) {
            ProjectPoints(points, cameras[c], &projected[c],
                          CropWindowMargin(cameras[c], config_.frustum), &blocks);
        }
    }
    local.projection_ms = watch.Milliseconds();
    local.frustum_ms += local.projection_ms;

    ObserveBuffers buffers;
    buffers.blocks = &blocks;
    for (size_t p = 0; p < proposals.size(); ++p) {
        const Proposal2D& proposal = proposals[p];
        ObjectObservation& observation = observations[p];
        const Detector& model = models[p] >= 0 ? class_models_[size_t(models[p])] : *this;
        model.ObserveProposal(points, cameras[proposal.camera], projected[proposal.camera], ground,
                              proposal, frame, &buffers, &observation,
                              traces != nullptr ? &(*traces)[p] : nullptr);
        observation.class_model = models[p];
        local.frustum_ms += observation.times.frustum_ms;
        local.ground_ms += observation.times.ground_ms;
        local.segmentation_ms += observation.times.segmentation_ms;
        local.features_ms += observation.times.features_ms;
    }
    if (times != nullptr) times->Add(local);
    return observations;
}

void Detector::ObserveProposal(const PointsView& points, const PinholeCamera& camera,
                               const ProjectedPoints& projected, const GroundMap& ground,
                               const Proposal2D& proposal, const FrameContext& frame,
                               ObserveBuffers* buffers, ObjectObservation* observation_out,
                               ObjectTrace* trace) const {
    ObjectObservation& observation = *observation_out;
    ObserveBuffers& b = *buffers;
    Stopwatch watch;
    CropFrustum(projected, CropRegionOf(proposal.box, camera.width, camera.height, config_.frustum),
                config_.frustum, &b.frustum);
    observation.frustum_points = int(b.frustum.size());
    observation.times.frustum_ms = float(watch.Milliseconds());

    watch.Restart();
    RemoveGround(points, b.frustum, ground, config_.ground, &b.object);
    observation.object_points = int(b.object.size());
    observation.axis = FrustumAxisOf(camera, proposal.box);
    const bool local_ground = ground.fitted_cells() > 0;
    const DbscanConfig sensor = config_.dbscan.AtScanPoints(points.cols());
    const double depth = sensor.reference_depth > 0.0 || local_ground
                             ? MedianDepth(points, b.object, observation.axis, &b.depths)
                             : 0.0;
    // With local ground, heights count from the ground at the frustum's median depth.
    const Eigen::Vector3d place = observation.axis.origin + depth * observation.axis.direction;
    const GroundPlane plane = ground.PlaneAt(place.x(), place.y());
    observation.times.ground_ms = float(watch.Milliseconds());

    watch.Restart();
    // The sensor's density first (the scan's point count), then the frustum's depth.
    const DbscanConfig dbscan = sensor.reference_depth > 0.0 ? sensor.AtDepth(depth) : sensor;
    observation.clusters = Dbscan(points, b.object, dbscan, &b.labels, &b.dbscan, nullptr);
    observation.clusters =
        SplitOversizedClusters(points, b.object, dbscan, config_.split, config_.anchor_length,
                               config_.anchor_width, observation.clusters, &b.labels, &b.split);
    if (config_.frame == ObjectFrame::kObject) {
        observation.T_object_lidar = ObjectFrameOf(observation.axis, plane);
    }
    // Only the 2D-3D constraint reads the view (off by default): not made for nothing.
    if (config_.projection_fit.max_points > 0) {
        observation.proposal_view =
            ProposalViewOf(camera, proposal.box, observation.T_object_lidar);
    }
    const int chosen_label = Segment(points, b.object, b.labels,
                                     {&camera, proposal.box, observation.axis, plane, &projected},
                                     &observation, &b.chosen);
    observation.times.segmentation_ms = float(watch.Milliseconds());
    if (trace != nullptr)
        *trace = ObjectTrace{b.frustum, b.object, b.labels, b.chosen, chosen_label};

    if (!observation.empty) {
        watch.Restart();
        observation.feature_context = FeatureContextOf(observation, frame, camera, proposal.box);
        b.cluster.resize(3, Eigen::Index(b.chosen.size()));
        for (size_t i = 0; i < b.chosen.size(); ++i)
            b.cluster.col(Eigen::Index(i)) = points.col(b.chosen[i]);
        observation.centroid = b.cluster.cast<double>().rowwise().mean();
        const ScanGrowthConfig& growth = config_.front_choice.scan_growth;
        const FeatureContext& context = observation.feature_context;
        const bool cut = context.truncated_left || context.truncated_right ||
                         context.truncated_top || context.truncated_bottom;
        if (config_.front_choice.min_points > 0 && growth.enabled() &&
            (cut || !growth.truncated_only)) {
            // Training's Sample may describe another candidate than the chosen one (the right
            // one, or each while the choice waits for the scorer); detecting reads the chosen.
            const bool others =
                config_.cluster.rule == ClusterChoiceConfig::Rule::kLearned &&
                (observation.choice_deferred || config_.scorer.fit_on_right_cluster);
            const bool training = frame.every_candidate_outline || !regressor_.fitted();
            GrowCandidates(points, plane, others && training, &observation, &b);
        }
        const ClusterCandidate* candidate =
            observation.chosen_candidate >= 0 && !observation.fallback
                ? &observation.candidates[size_t(observation.chosen_candidate)]
                : nullptr;
        Describe(&b.cluster, observation.centroid, observation.T_object_lidar,
                 observation.feature_context, &b.features, &observation.raw_features,
                 &observation.anchor, candidate);
        observation.times.features_ms = float(watch.Milliseconds());
    }
    for (ClusterCandidate& c : observation.candidates) c.indices = {};  // of this frame only
}

void Detector::Fit(const std::vector<const ObjectObservation*>& observations,
                   const std::vector<Box3D>& boxes, double* features_seconds,
                   double* regression_seconds) {
    if (observations.size() != boxes.size()) {
        throw std::invalid_argument("detector fit: observations and boxes differ in count");
    }
    std::vector<TrainingSample> samples;
    samples.reserve(observations.size());
    for (size_t i = 0; i < observations.size(); ++i) {
        samples.push_back(Sample(*observations[i], boxes[i]));
    }
    Fit(samples, features_seconds, regression_seconds);
}

TrainingSample Detector::Sample(const ObjectObservation& o, const Box3D& truth) const {
    if (per_class()) {
        TrainingSample sample = ModelOf(o).Sample(o, truth);
        sample.detection_class = config_.classes[size_t(o.class_model)];
        return sample;
    }
    TrainingSample sample;
    sample.truth = truth;
    sample.truth_depth = (truth.center - o.axis.origin).dot(o.axis.direction);
    sample.empty = o.empty;
    sample.choice_deferred = o.choice_deferred;
    sample.chosen_candidate = o.chosen_candidate;
    sample.T_object_lidar = o.T_object_lidar;
    if (o.empty) return sample;
    const bool learned = config_.cluster.rule == ClusterChoiceConfig::Rule::kLearned;
    sample.right_candidate = RightCandidate(o.candidates, truth);
    if (learned) {
        sample.cues.resize(Eigen::Index(o.candidates.size()), kNumClusterCues);
        for (size_t k = 0; k < o.candidates.size(); ++k) {
            sample.cues.row(Eigen::Index(k)) = o.candidates[k].cues.transpose();
        }
    }
    if (learned && config_.scorer.fit_on_right_cluster && sample.right_candidate >= 0) {
        sample.described = {sample.right_candidate};
    } else if (learned && o.choice_deferred && !o.candidates.empty()) {
        for (size_t k = 0; k < o.candidates.size(); ++k) sample.described.push_back(int(k));
    } else {
        sample.described = {ChosenCandidate(o)};
    }
    sample.raw_features.resize(Eigen::Index(sample.described.size()), features_.RawSize());
    for (size_t d = 0; d < sample.described.size(); ++d) {
        const ChosenCluster c = Candidate(o, sample.described[d]);
        sample.raw_features.row(Eigen::Index(d)) = c.raw_features->transpose();
        sample.anchors.push_back(c.anchor->centre);
        if (KeepsOutlines(config_)) sample.outlines.push_back(c.anchor->outline);
    }
    return sample;
}

void Detector::Fit(const std::vector<TrainingSample>& samples, double* features_seconds,
                   double* regression_seconds) {
    if (per_class()) {
        FitClassModels(samples, features_seconds, regression_seconds);
        return;
    }
    std::vector<size_t> usable;
    std::vector<double> depths, ws, ls, hs;
    for (size_t i = 0; i < samples.size(); ++i) {
        const TrainingSample& s = samples[i];
        depths.push_back(s.truth_depth);
        ws.push_back(s.truth.w);
        ls.push_back(s.truth.l);
        hs.push_back(s.truth.h);
        if (s.empty) continue;
        if (s.raw_features.rows() != Eigen::Index(s.described.size()) ||
            s.anchors.size() != s.described.size() ||
            s.raw_features.cols() != features_.RawSize()) {
            throw std::invalid_argument("detector fit: training sample " + std::to_string(i) +
                                        " has features of another size or no anchor");
        }
        usable.push_back(i);
    }
    if (usable.empty()) throw std::invalid_argument("detector fit: no training object has points");
    FitScorer(samples);
    FitConfidence(samples);
    prior_.depth = MedianInPlace(depths, prior_.depth);
    prior_.w = MedianInPlace(ws, prior_.w);
    prior_.l = MedianInPlace(ls, prior_.l);
    prior_.h = MedianInPlace(hs, prior_.h);

    const bool learned = config_.cluster.rule == ClusterChoiceConfig::Rule::kLearned;
    Eigen::MatrixXd raw(Eigen::Index(usable.size()), features_.RawSize());
    std::vector<Box3D> targets;
    std::vector<Eigen::Vector3d> centroids;
    std::vector<std::pair<size_t, Eigen::Index>> rows;
    for (size_t r = 0; r < usable.size(); ++r) {
        const TrainingSample& s = samples[usable[r]];
        // Steps 3-4 learn from the object's own cluster where a candidate holds the true box's
        // points (the learned rule's training), else from the cluster the detector chooses.
        const int k = learned && config_.scorer.fit_on_right_cluster && s.right_candidate >= 0
                          ? s.right_candidate
                          : ChosenCandidate(s);
        const auto at = std::find(s.described.begin(), s.described.end(), k);
        if (at == s.described.end()) {
            throw std::invalid_argument("detector fit: training sample " +
                                        std::to_string(usable[r]) +
                                        " does not describe candidate " + std::to_string(k));
        }
        const Eigen::Index d = at - s.described.begin();
        raw.row(Eigen::Index(r)) = s.raw_features.row(d);
        // Targets in the frame the features describe.
        targets.push_back(TransformBox(s.T_object_lidar, s.truth));
        centroids.push_back(s.T_object_lidar * s.anchors[size_t(d)]);
        rows.emplace_back(usable[r], d);
    }
    Stopwatch watch;
    features_ = FeatureExtractor(config_.features);
    features_.Fit(raw);
    const Eigen::MatrixXd X = features_.Transform(raw);
    if (features_seconds != nullptr) *features_seconds = watch.Seconds();
    watch.Restart();
    regressor_.Fit(X, targets, centroids, config_.regression);
    // The checks read each training row's in-sample box: predicted once for both.
    std::vector<Box3D> in_sample;
    if (KeepsOutlines(config_)) {
        in_sample.reserve(rows.size());
        Eigen::VectorXd scratch;
        for (size_t r = 0; r < rows.size(); ++r) {
            in_sample.push_back(
                regressor_.Predict(X.row(Eigen::Index(r)).transpose(), centroids[r], &scratch));
        }
    }
    FitAxis(samples, rows, X, targets, in_sample);
    FitFront(samples, rows, targets, in_sample);
    if (regression_seconds != nullptr) *regression_seconds = watch.Seconds();
}

namespace {

// The training rows whose described candidate has an outline of a cluster of at least
// `min_points` points and at least `min_outline_points` outline points.
std::vector<size_t> RowsWithOutlines(const std::vector<TrainingSample>& samples,
                                     const std::vector<std::pair<size_t, Eigen::Index>>& rows,
                                     int min_points, Eigen::Index min_outline_points) {
    std::vector<size_t> kept;
    for (size_t r = 0; r < rows.size(); ++r) {
        const TrainingSample& s = samples[rows[r].first];
        const auto d = size_t(rows[r].second);
        if (d < s.outlines.size() && s.outlines[d].cluster_points >= min_points &&
            s.outlines[d].points.cols() >= min_outline_points) {
            kept.push_back(r);
        }
    }
    return kept;
}

}  // namespace

void Detector::FitFront(const std::vector<TrainingSample>& samples,
                        const std::vector<std::pair<size_t, Eigen::Index>>& rows,
                        const std::vector<Box3D>& boxes, const std::vector<Box3D>& in_sample) {
    front_ = FrontChooser();
    const int min_points = config_.front_choice.min_points;
    if (min_points <= 0) return;
    const std::vector<size_t> kept = RowsWithOutlines(samples, rows, min_points, 1);
    // Too few objects to learn from: the learned heading stays.
    if (kept.empty() || int(kept.size()) < config_.front_choice.min_objects) return;
    const FrontChoiceConfig& check = config_.front_choice;
    const Eigen::Index readings = 1 + check.jitter_copies;
    Eigen::MatrixXd cues(Eigen::Index(kept.size()) * readings * kNumFrontHypotheses, kNumFrontCues);
    Eigen::VectorXd errors(cues.rows());
    Eigen::Matrix<double, kNumFrontHypotheses, kNumFrontCues> block;
    SeededRng rng(check.jitter_seed);  // the same draws with every standard library
    Eigen::Index at = 0;
    for (const size_t r : kept) {
        const TrainingSample& s = samples[rows[r].first];
        const ClusterOutline& outline = s.outlines[size_t(rows[r].second)];
        // The learned heading of a training row is in-sample, near-perfect; since no cue says
        // which hypothesis it is, the check cannot learn to trust it from that.
        for (Eigen::Index copy = 0; copy < readings; ++copy, at += kNumFrontHypotheses) {
            Box3D learned = in_sample[r];
            if (copy > 0) {
                const double along = check.jitter_along * rng.Normal();
                const double across = 0.5 * check.jitter_along * rng.Normal();
                learned.center.head<2>() +=
                    Eigen::Rotation2Dd(learned.yaw) * Eigen::Vector2d(along, across);
                learned.yaw = WrapAngle(learned.yaw + check.jitter_yaw * rng.Normal());
            }
            const auto hypotheses = FrontHypotheses(learned.yaw);
            FrontCues(outline, learned, &block);
            cues.middleRows(at, kNumFrontHypotheses) = block;
            for (int h = 0; h < kNumFrontHypotheses; ++h) {
                errors[at + h] = std::abs(WrapAngle(hypotheses[size_t(h)] - boxes[r].yaw));
            }
        }
    }
    LearnerConfig learner = config_.front_choice.learner;
    learner.threads = config_.regression.threads;  // the box learners' are done by now
    front_.Fit(cues, errors, learner);
}

void Detector::FitAxis(const std::vector<TrainingSample>& samples,
                       const std::vector<std::pair<size_t, Eigen::Index>>& rows,
                       const Eigen::MatrixXd& X, const std::vector<Box3D>& boxes,
                       const std::vector<Box3D>& in_sample) {
    axis_ = AxisChooser();
    const AxisChoiceConfig& check = config_.axis_choice;
    if (check.min_points <= 0) return;
    const std::vector<size_t> kept = RowsWithOutlines(samples, rows, check.min_points, 2);
    if (kept.empty() || int(kept.size()) < check.min_objects) return;
    // The learned axis of each row from learners that did not see its fold: contiguous folds of
    // the rows, so that a parked car's neighbouring frames mostly fall in one fold.
    const auto n = Eigen::Index(rows.size());
    Eigen::VectorXd axis_sin(n), axis_cos(n), held_out_axis(n);
    for (Eigen::Index r = 0; r < n; ++r) {
        axis_sin[r] = std::sin(2.0 * boxes[size_t(r)].yaw);
        axis_cos[r] = std::cos(2.0 * boxes[size_t(r)].yaw);
    }
    LearnerConfig learner_config = config_.regression.learner;
    learner_config.threads = 1;
    const int folds = int(std::min<Eigen::Index>(check.folds, n));
    for (int f = 0; f < folds; ++f) {
        const Eigen::Index begin = n * f / folds, end = n * (f + 1) / folds;
        if (end - begin == n) continue;
        Eigen::MatrixXd train(n - (end - begin), X.cols());
        Eigen::VectorXd train_sin(train.rows()), train_cos(train.rows());
        train.topRows(begin) = X.topRows(begin);
        train.bottomRows(n - end) = X.bottomRows(n - end);
        train_sin << axis_sin.head(begin), axis_sin.tail(n - end);
        train_cos << axis_cos.head(begin), axis_cos.tail(n - end);
        std::unique_ptr<Learner> sin_learner = MakeLearner(learner_config);
        std::unique_ptr<Learner> cos_learner = MakeLearner(learner_config);
        ParallelFor(2, config_.regression.threads, [&](size_t t) {
            if (t == 0) {
                sin_learner->Fit(train, train_sin);
            } else {
                cos_learner->Fit(train, train_cos);
            }
        });
        for (Eigen::Index r = begin; r < end; ++r) {
            const Eigen::VectorXd x = X.row(r).transpose();
            held_out_axis[r] = 0.5 * std::atan2(sin_learner->Predict(x), cos_learner->Predict(x));
        }
    }
    Eigen::MatrixXd cues(Eigen::Index(kept.size()) * kNumAxisHypotheses, kNumAxisCues);
    Eigen::VectorXd errors(cues.rows());
    Eigen::Matrix<double, kNumAxisHypotheses, kNumAxisCues> block;
    Eigen::Index at = 0;
    for (const size_t r : kept) {
        const TrainingSample& s = samples[rows[r].first];
        const ClusterOutline& outline = s.outlines[size_t(rows[r].second)];
        const BevRectangle rect = FitLShapeXY(outline.points.topRows<2>(), check.lshape);
        if (!rect.valid) continue;
        // The in-sample box for its size and place, with the held-out axis.
        Box3D learned = in_sample[r];
        learned.yaw = HeadingOnAxis(held_out_axis[Eigen::Index(r)], learned.yaw);
        AxisCues(outline, rect, learned, &block);
        const auto axes = AxisHypotheses(learned.yaw, rect);
        cues.middleRows(at, kNumAxisHypotheses) = block;
        for (int h = 0; h < kNumAxisHypotheses; ++h) {
            errors[at + h] = HeadingDifferenceModPi(axes[size_t(h)], boxes[r].yaw);
        }
        at += kNumAxisHypotheses;
    }
    if (at == 0) return;
    LearnerConfig learner = check.learner;
    learner.threads = config_.regression.threads;
    axis_.Fit(cues.topRows(at), errors.head(at), learner);
}

void Detector::FitScorer(const std::vector<TrainingSample>& samples) {
    scorer_ = ClusterScorer();
    if (config_.cluster.rule != ClusterChoiceConfig::Rule::kLearned) return;
    Eigen::Index rows = 0;
    for (const TrainingSample& s : samples) {
        // Nothing to choose, or no candidate is the object: nothing to learn.
        if (s.cues.rows() >= 2 && s.right_candidate >= 0) rows += s.cues.rows();
    }
    // Too little to learn from (e.g. frustums with one cluster each): the choice stays the
    // nearest-to-axis rule.
    if (rows == 0) return;
    Eigen::MatrixXd cues(rows, kNumClusterCues);
    Eigen::VectorXd y(rows);
    Eigen::Index r = 0;
    for (const TrainingSample& s : samples) {
        if (s.cues.rows() < 2 || s.right_candidate < 0) continue;
        for (Eigen::Index k = 0; k < s.cues.rows(); ++k, ++r) {
            cues.row(r) = s.cues.row(k);
            y[r] = k == s.right_candidate ? 1.0 : 0.0;
        }
    }
    if (y.minCoeff() == y.maxCoeff()) return;
    scorer_.Fit(cues, y, config_.scorer.learner);
}

void Detector::FitConfidence(const std::vector<TrainingSample>& samples) {
    confidence_ = ClusterScorer();
    if (config_.cluster.rule != ClusterChoiceConfig::Rule::kLearned) return;
    Eigen::MatrixXd cues(Eigen::Index(samples.size()), kNumClusterCues);
    Eigen::VectorXd y(Eigen::Index(samples.size()));
    Eigen::Index r = 0;
    for (const TrainingSample& s : samples) {
        if (s.cues.rows() == 0) continue;
        const int k = ChosenCandidate(s);  // as inference would choose
        if (k < 0 || k >= s.cues.rows()) continue;
        cues.row(r) = s.cues.row(k);
        y[r++] = k == s.right_candidate ? 1.0 : 0.0;
    }
    // One kind of example only (every choice right, or none): no confidence to learn.
    if (r == 0 || y.head(r).minCoeff() == y.head(r).maxCoeff()) return;
    confidence_.Fit(cues.topRows(r), y.head(r), config_.scorer.learner);
}

int Detector::ChosenCandidate(const TrainingSample& sample) const {
    if (sample.choice_deferred && scorer_.fitted() && sample.cues.rows() > 0) {
        return scorer_.ChooseFromCues(sample.cues);
    }
    return sample.chosen_candidate;
}

int Detector::ChosenCandidate(const ObjectObservation& observation) const {
    if (per_class()) return ModelOf(observation).ChosenCandidate(observation);
    if (observation.choice_deferred && scorer_.fitted() && !observation.candidates.empty()) {
        return scorer_.Choose(observation.candidates);
    }
    return observation.chosen_candidate;
}

Detector::ChosenCluster Detector::Chosen(const ObjectObservation& o) const {
    return Candidate(o, ChosenCandidate(o));
}

Detector::ChosenCluster Detector::Candidate(const ObjectObservation& o, int k) const {
    if (k >= 0 && k != o.chosen_candidate) {
        // Not the candidate Observe described: describe it now (step 3), into this thread's
        // buffers (valid until the thread's next call).
        const ClusterCandidate& c = o.candidates[size_t(k)];
        thread_local Points cluster;
        thread_local FeatureWorkspace workspace;
        thread_local Eigen::VectorXd raw;
        thread_local BoxAnchor anchor;
        cluster = c.points;
        Describe(&cluster, c.centroid, o.T_object_lidar, o.feature_context, &workspace, &raw,
                 &anchor, &c);
        return {k, int(c.points.cols()), &anchor, &raw};
    }
    return {k, o.cluster_points, &o.anchor, &o.raw_features};
}

double DetectionScore(double score_2d, const ObjectObservation& observation, int cluster_points,
                      double confidence) {
    if (observation.empty) return 0.01 * score_2d * confidence;
    const double n = cluster_points >= 0 ? double(cluster_points) : observation.cluster_points;
    // More points make a more trustworthy box; a fallback cluster is less trustworthy.
    const double quality = n / (n + 10.0);
    return score_2d * quality * confidence * (observation.fallback ? 0.5 : 1.0);
}

double Detector::Confidence(const ObjectObservation& observation, int candidate) const {
    if (!confidence_.fitted()) return 1.0;
    // The prior box stays below every box made from points; a box without a cluster (or without
    // cues) has nothing to judge: even odds.
    if (observation.empty) return kMinConfidence;
    if (candidate < 0 || candidate >= int(observation.candidates.size())) return 0.5;
    const Eigen::VectorXd& cues = observation.candidates[size_t(candidate)].cues;
    if (cues.size() != kNumClusterCues) return 0.5;
    // A regression on 0/1 labels: clamped into a probability-like factor, never quite zero so
    // that the 2D score and the point count still order the doubtful boxes.
    return std::clamp(confidence_.Score(cues), kMinConfidence, 1.0);
}

Detection Detector::Regress(const ObjectObservation& observation, double score_2d,
                            StageTimes* times) const {
    if (per_class()) return ModelOf(observation).Regress(observation, score_2d, times);
    if (!fitted()) throw std::logic_error("detector: Regress called before Fit or loading a model");
    Detection detection;
    detection.times = observation.times;
    detection.fallback = observation.fallback;
    detection.empty = observation.empty;
    if (observation.empty) {
        // No point to describe: the typical training object placed on the frustum axis.
        const FrustumAxis& axis = observation.axis;
        detection.box.center = axis.origin + prior_.depth * axis.direction;
        detection.box.w = prior_.w;
        detection.box.l = prior_.l;
        detection.box.h = prior_.h;
        detection.box.yaw = std::atan2(axis.direction.y(), axis.direction.x());
        detection.heading_source = HeadingSource::kPrior;
        detection.score = DetectionScore(score_2d, observation, -1, Confidence(observation, -1));
        return detection;
    }
    Stopwatch watch;
    const ChosenCluster chosen = Chosen(observation);
    detection.candidate = chosen.candidate;
    detection.cluster_points = chosen.points;
    thread_local Eigen::VectorXd features, targets;
    features.resize(features_.OutputSize());
    features_.Transform(*chosen.raw_features, features);
    const double features_ms = watch.Milliseconds();
    watch.Restart();
    const Transform& T = observation.T_object_lidar;
    Box3D in_frame = regressor_.Predict(features, T * chosen.anchor->centre, &targets);
    in_frame.yaw = SnapHeading(in_frame.yaw, *chosen.anchor, config_.heading_snap);
    const AxisChoice axis = axis_.Choose(in_frame, chosen.anchor->outline, config_.axis_choice);
    in_frame.yaw = axis.heading;
    detection.heading_source = axis.source;
    // The fit first: the front check reads the cabin's setbacks against the box's ends (turning
    // the box end for end moves no edge of its footprint).
    if (chosen.points < config_.projection_fit.max_points) {
        in_frame = FitBoxToProposal(in_frame, observation.proposal_view, config_.projection_fit);
    }
    in_frame = FitBoxToFootprint(in_frame, chosen.anchor->footprint, config_.box_fit);
    const FrontChoice heading =
        front_.Choose(in_frame, chosen.anchor->outline, config_.front_choice.min_points);
    in_frame.yaw = heading.heading;
    detection.front_margin = heading.margin;
    detection.box = TransformBox(T.inverse(Eigen::Isometry), in_frame);
    detection.score = DetectionScore(score_2d, observation, chosen.points,
                                     Confidence(observation, chosen.candidate));
    const double regression_ms = watch.Milliseconds();
    detection.times.features_ms += float(features_ms);
    detection.times.regression_ms = float(regression_ms);
    if (times != nullptr) {
        times->features_ms += features_ms;
        times->regression_ms += regression_ms;
    }
    return detection;
}

std::vector<Detection> Detector::Detect(const PointsView& points,
                                        const std::vector<PinholeCamera>& cameras,
                                        const std::vector<Proposal2D>& proposals, StageTimes* times,
                                        const FrameContext& frame) const {
    const std::vector<ObjectObservation> observations =
        Observe(points, cameras, proposals, times, nullptr, frame);
    std::vector<Detection> detections;
    detections.reserve(observations.size());
    for (size_t i = 0; i < observations.size(); ++i) {
        detections.push_back(Regress(observations[i], proposals[i].score, times));
    }
    return detections;
}

}  // namespace frustum3d
