#include "frustum3d/core/detector/model_trainer.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

#include "frustum3d/core/base/median.hpp"
#include "frustum3d/core/base/parallel.hpp"
#include "frustum3d/core/base/random.hpp"
#include "frustum3d/core/base/timer.hpp"
#include "frustum3d/core/geometry/lshape.hpp"
#include "frustum3d/core/geometry/object_frame.hpp"
#include "frustum3d/core/geometry/transform.hpp"

namespace frustum3d {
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

// The parts of one model, learned in order: the cluster scorer and the confidence (step 2), the
// prior box, the feature scalers / PCA and the box learners (steps 3-4), then the axis and front
// checks, which read the box learners' in-sample boxes.
class ModelTrainer {
  public:
    explicit ModelTrainer(const DetectorConfig& config) : config_(config) {
        parts_.features = FeatureExtractor(config.features);
    }
    void Fit(const std::vector<TrainingSample>& samples, double* features_seconds,
             double* regression_seconds);
    ClassModel Model() && { return ClassModel(config_, std::move(parts_)); }

  private:
    void FitScorer(const std::vector<TrainingSample>& samples);
    // After FitScorer: the confidence, on the chosen candidate of every training frustum with
    // cues (1 when it is the right one, 0 when not or when no candidate holds the object).
    void FitConfidence(const std::vector<TrainingSample>& samples);
    // After the box learners: the axis check, on the training rows' described candidates (as
    // FitFront), with the learned axis of each row read out of fold (refitted on X's folds).
    void FitAxis(const std::vector<TrainingSample>& samples,
                 const std::vector<std::pair<size_t, Eigen::Index>>& rows, const Eigen::MatrixXd& X,
                 const std::vector<Box3D>& boxes, const std::vector<Box3D>& in_sample);
    // After the box learners: the front check, on both readings of the training objects'
    // described candidates (rows[r] = (sample, described index) of the learners' row r of X).
    // `boxes` and `in_sample` are the rows' true and in-sample learned boxes in the object frame.
    void FitFront(const std::vector<TrainingSample>& samples,
                  const std::vector<std::pair<size_t, Eigen::Index>>& rows,
                  const std::vector<Box3D>& boxes, const std::vector<Box3D>& in_sample);
    // The candidate a training sample's box would be made from: the scorer's pick for a deferred
    // choice, else the sample's own chosen_candidate (as ClassModel::ChosenCandidate).
    int ChosenCandidate(const TrainingSample& sample) const;

    DetectorConfig config_;
    ModelParts parts_;
};

void ModelTrainer::Fit(const std::vector<TrainingSample>& samples, double* features_seconds,
                       double* regression_seconds) {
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
            s.raw_features.cols() != parts_.features.RawSize()) {
            throw std::invalid_argument("detector fit: training sample " + std::to_string(i) +
                                        " has features of another size or no anchor");
        }
        usable.push_back(i);
    }
    if (usable.empty()) throw std::invalid_argument("detector fit: no training object has points");
    FitScorer(samples);
    FitConfidence(samples);
    parts_.prior.depth = MedianInPlace(depths, parts_.prior.depth);
    parts_.prior.w = MedianInPlace(ws, parts_.prior.w);
    parts_.prior.l = MedianInPlace(ls, parts_.prior.l);
    parts_.prior.h = MedianInPlace(hs, parts_.prior.h);

    const bool learned = config_.cluster.rule == ClusterChoiceConfig::Rule::kLearned;
    Eigen::MatrixXd raw(Eigen::Index(usable.size()), parts_.features.RawSize());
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
    parts_.features = FeatureExtractor(config_.features);
    parts_.features.Fit(raw);
    const Eigen::MatrixXd X = parts_.features.Transform(raw);
    if (features_seconds != nullptr) *features_seconds = watch.Seconds();
    watch.Restart();
    parts_.regressor.Fit(X, targets, centroids, config_.regression);
    // The checks read each training row's in-sample box: predicted once for both.
    std::vector<Box3D> in_sample;
    if (KeepsOutlines(config_)) {
        in_sample.reserve(rows.size());
        Eigen::VectorXd scratch;
        for (size_t r = 0; r < rows.size(); ++r) {
            in_sample.push_back(parts_.regressor.Predict(X.row(Eigen::Index(r)).transpose(),
                                                         centroids[r], &scratch));
        }
    }
    FitAxis(samples, rows, X, targets, in_sample);
    FitFront(samples, rows, targets, in_sample);
    if (regression_seconds != nullptr) *regression_seconds = watch.Seconds();
}

void ModelTrainer::FitFront(const std::vector<TrainingSample>& samples,
                            const std::vector<std::pair<size_t, Eigen::Index>>& rows,
                            const std::vector<Box3D>& boxes, const std::vector<Box3D>& in_sample) {
    parts_.front = FrontChooser();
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
    parts_.front.Fit(cues, errors, learner);
}

void ModelTrainer::FitAxis(const std::vector<TrainingSample>& samples,
                           const std::vector<std::pair<size_t, Eigen::Index>>& rows,
                           const Eigen::MatrixXd& X, const std::vector<Box3D>& boxes,
                           const std::vector<Box3D>& in_sample) {
    parts_.axis = AxisChooser();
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
    parts_.axis.Fit(cues.topRows(at), errors.head(at), learner);
}

void ModelTrainer::FitScorer(const std::vector<TrainingSample>& samples) {
    parts_.scorer = ClusterScorer();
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
    parts_.scorer.Fit(cues, y, config_.scorer.learner);
}

void ModelTrainer::FitConfidence(const std::vector<TrainingSample>& samples) {
    parts_.confidence = ClusterScorer();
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
    parts_.confidence.Fit(cues.topRows(r), y.head(r), config_.scorer.learner);
}

int ModelTrainer::ChosenCandidate(const TrainingSample& sample) const {
    if (sample.choice_deferred && parts_.scorer.fitted() && sample.cues.rows() > 0) {
        return parts_.scorer.ChooseFromCues(sample.cues);
    }
    return sample.chosen_candidate;
}

}  // namespace

ClassModel TrainModel(const DetectorConfig& config, const std::vector<TrainingSample>& samples,
                      double* features_seconds, double* regression_seconds) {
    CheckDetectorConfig(config);
    ModelTrainer trainer(config);
    trainer.Fit(samples, features_seconds, regression_seconds);
    return std::move(trainer).Model();
}

}  // namespace frustum3d
