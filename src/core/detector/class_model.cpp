#include "frustum3d/core/detector/class_model.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "frustum3d/core/base/timer.hpp"
#include "frustum3d/core/geometry/object_frame.hpp"
#include "frustum3d/core/geometry/transform.hpp"

namespace frustum3d {
namespace {

// Points kept per candidate once the cluster choice is made (see Segment).
constexpr Eigen::Index kKeptCandidatePoints = 512;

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

// What step 3 knows of the proposal besides its points.
FeatureContext FeatureContextOf(const ObjectObservation& observation, const FrameContext& frame,
                                const PinholeCamera& camera, const Box2D& box) {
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

}  // namespace

struct ClassModel::Scratch {
    std::vector<int> frustum, object, labels, chosen;
    std::vector<double> depths;
    DbscanWorkspace dbscan;
    ClusterSplitWorkspace split;
    FeatureWorkspace features;
    Points cluster;
    std::vector<int> grown;
};

ClassModel::ClassModel(DetectorConfig config) : config_(std::move(config)) {
    CheckDetectorConfig(config_);
    if (!config_.classes.empty()) {
        throw std::invalid_argument("detector: a class model has classes (a router's setting)");
    }
    parts_.features = FeatureExtractor(config_.features);
}

ClassModel::ClassModel(DetectorConfig config, ModelParts parts)
    : config_(std::move(config)), parts_(std::move(parts)) {
    CheckDetectorConfig(config_);  // a model file's, before any use
    if (!config_.classes.empty()) {
        throw std::invalid_argument("detector: a class model has classes (a router's setting)");
    }
    const BoxRegressor& regressor = parts_.regressor;
    const FeatureExtractor& features = parts_.features;
    if (regressor.fitted() && features.fitted() &&
        regressor.NumFeatures() != features.OutputSize()) {
        throw std::invalid_argument(
            "detector: the regressors expect " + std::to_string(regressor.NumFeatures()) +
            " features but the feature extractor makes " + std::to_string(features.OutputSize()));
    }
}

int ClassModel::Segment(const PointsView& points, const std::vector<int>& object,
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
        if (parts_.scorer.fitted()) {
            const int k = parts_.scorer.Choose(candidates);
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

void ClassModel::Describe(Points* cluster, const Eigen::Vector3d& centroid,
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
    raw->resize(parts_.features.RawSize());
    parts_.features.RawFeatures(*cluster, workspace, *raw, context);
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
}

void ClassModel::GrowCandidates(const FrameView& frame, const GroundPlane& plane,
                                bool every_candidate, ObjectObservation* observation,
                                Scratch* scratch) const {
    Scratch& b = *scratch;
    const PointsView& points = *frame.points;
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
                        config_.front_choice.scan_growth, &workspace, &b.grown, frame.blocks);
        ClusterCandidate& c = candidates[k];
        const size_t n = b.grown.size();
        const size_t kept = std::min<size_t>(n, kMaxOutlinePoints);
        c.grown.resize(3, Eigen::Index(kept));
        for (size_t i = 0; i < kept; ++i)
            c.grown.col(Eigen::Index(i)) = points.col(b.grown[i * n / kept]);
    }
}

void ClassModel::Observe(const FrameView& frame, const Proposal2D& proposal,
                         ObjectObservation* observation_out, ObjectTrace* trace) const {
    ObjectObservation& observation = *observation_out;
    // Per thread, so that the buffers keep their capacity from proposal to proposal.
    thread_local Scratch scratch;
    Scratch& b = scratch;
    const PointsView& points = *frame.points;
    const PinholeCamera& camera = *frame.camera;
    const ProjectedPoints& projected = *frame.projected;
    const GroundMap& ground = *frame.ground;
    Stopwatch watch;
    CropFrustum(projected, proposal.box, config_.frustum, &b.frustum);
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
        observation.feature_context =
            FeatureContextOf(observation, frame.context, camera, proposal.box);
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
            const bool training =
                frame.context.every_candidate_outline || !parts_.regressor.fitted();
            GrowCandidates(frame, plane, others && training, &observation, &b);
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

TrainingSample ClassModel::Sample(const ObjectObservation& o, const Box3D& truth) const {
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
    sample.raw_features.resize(Eigen::Index(sample.described.size()), parts_.features.RawSize());
    for (size_t d = 0; d < sample.described.size(); ++d) {
        const ChosenCluster c = Candidate(o, sample.described[d]);
        sample.raw_features.row(Eigen::Index(d)) = c.raw_features->transpose();
        sample.anchors.push_back(c.anchor->centre);
        if (KeepsOutlines(config_)) sample.outlines.push_back(c.anchor->outline);
    }
    return sample;
}
int ClassModel::ChosenCandidate(const ObjectObservation& observation) const {
    if (observation.choice_deferred && parts_.scorer.fitted() && !observation.candidates.empty()) {
        return parts_.scorer.Choose(observation.candidates);
    }
    return observation.chosen_candidate;
}

ClassModel::ChosenCluster ClassModel::Chosen(const ObjectObservation& o) const {
    return Candidate(o, ChosenCandidate(o));
}

ClassModel::ChosenCluster ClassModel::Candidate(const ObjectObservation& o, int k) const {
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

double ClassModel::Confidence(const ObjectObservation& observation, int candidate) const {
    if (!parts_.confidence.fitted()) return 1.0;
    // The prior box stays below every box made from points; a box without a cluster (or without
    // cues) has nothing to judge: even odds.
    if (observation.empty) return kMinConfidence;
    if (candidate < 0 || candidate >= int(observation.candidates.size())) return 0.5;
    const Eigen::VectorXd& cues = observation.candidates[size_t(candidate)].cues;
    if (cues.size() != kNumClusterCues) return 0.5;
    // A regression on 0/1 labels: clamped into a probability-like factor, never quite zero so
    // that the 2D score and the point count still order the doubtful boxes.
    return std::clamp(parts_.confidence.Score(cues), kMinConfidence, 1.0);
}

Detection ClassModel::Regress(const ObjectObservation& observation, double score_2d,
                              StageTimes* times) const {
    if (!fitted()) throw std::logic_error("detector: Regress called before Fit or loading a model");
    Detection detection;
    detection.times = observation.times;
    detection.fallback = observation.fallback;
    detection.empty = observation.empty;
    if (observation.empty) {
        // No point to describe: the typical training object placed on the frustum axis.
        const FrustumAxis& axis = observation.axis;
        detection.box.center = axis.origin + parts_.prior.depth * axis.direction;
        detection.box.w = parts_.prior.w;
        detection.box.l = parts_.prior.l;
        detection.box.h = parts_.prior.h;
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
    features.resize(parts_.features.OutputSize());
    parts_.features.Transform(*chosen.raw_features, features);
    const double features_ms = watch.Milliseconds();
    watch.Restart();
    const Transform& T = observation.T_object_lidar;
    Box3D in_frame = parts_.regressor.Predict(features, T * chosen.anchor->centre, &targets);
    const AxisChoice axis =
        parts_.axis.Choose(in_frame, chosen.anchor->outline, config_.axis_choice);
    in_frame.yaw = axis.heading;
    detection.heading_source = axis.source;
    // The fit first: the front check reads the cabin's setbacks against the box's ends (turning
    // the box end for end moves no edge of its footprint).
    if (chosen.points < config_.projection_fit.max_points) {
        in_frame = FitBoxToProposal(in_frame, observation.proposal_view, config_.projection_fit);
    }
    in_frame = FitBoxToFootprint(in_frame, chosen.anchor->footprint, config_.box_fit);
    const FrontChoice heading =
        parts_.front.Choose(in_frame, chosen.anchor->outline, config_.front_choice.min_points);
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
}  // namespace frustum3d
