#pragma once
// Gradient-boosted regression trees: XGBoost (tree_method "hist") fits them, with early stopping on
// a seeded validation fold; the fitted trees are then copied into flat node arrays, so prediction
// is a few hundred branch walks with no allocation, no XGBoost call and no XGBoost at load time.
// For prediction the trees are also laid out as perfect binary trees (shallower leaves repeated),
// so each tree is `depth` branch-free steps, and eight trees are walked side by side to overlap
// their memory loads.
// SVR training grows about as n^2.5; this grows about as n, which is what 10^5-10^6 objects need.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "frustum3d/core/base/types.hpp"
#include "frustum3d/core/learners/gbdt_config.hpp"
#include "frustum3d/core/learners/parameters.hpp"

namespace frustum3d {

/// A fitted forest: f(x) = base + sum of one leaf value per tree.
class GbdtForest {
  public:
    GbdtForest() = default;

    /// Fits on rows of X (samples x features) and targets y with up to `threads` XGBoost threads
    /// (0 = all cores), one per 20 000 rows at most. Throws std::invalid_argument for mismatched
    /// sizes, no samples or non-finite input, std::runtime_error with XGBoost's message when it
    /// fails.
    static GbdtForest Fit(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                          const GbdtConfig& config, int threads);

    /// Prediction for one feature vector (no allocation).
    double Predict(const Eigen::Ref<const Eigen::VectorXd>& x) const;

    int NumFeatures() const { return features_; }
    int NumTrees() const { return int(roots_.size()); }
    int NumNodes() const { return int(nodes_.size()); }
    /// Depth of the deepest tree (0 when every tree is a single leaf).
    int Depth() const { return depth_; }

    /// The nodes as named vectors, for model files; FromParameters checks and rebuilds them.
    Parameters Save() const;
    /// Throws std::invalid_argument for missing, inconsistent or out-of-range nodes.
    static GbdtForest FromParameters(const Parameters& parameters);

    struct Node;
    /// A forest from its nodes (all trees, each tree's nodes contiguous, children after their
    /// parent) and each tree's root. Throws std::invalid_argument for out-of-range nodes.
    static GbdtForest FromNodes(std::vector<Node> nodes, std::vector<int32_t> roots, double base,
                                int features);
    /// The first `trees` trees of an XGBoost JSON model (Booster.save_raw("json") of XGBoost 1.7)
    /// as a forest of `features` inputs. Throws std::invalid_argument for a model that is not
    /// such JSON, has fewer trees, or splits on a feature out of range.
    static GbdtForest FromXGBoostJson(const std::string& model, int trees, double base,
                                      int features);

    /// One node; a leaf has feature -1 and its value in `value`.
    struct Node {
        int32_t feature = -1;
        float threshold = 0.0f;  ///< go left when float(x[feature]) < threshold (XGBoost's rule)
        int32_t left = -1;       ///< absolute node indices
        int32_t right = -1;
        float value = 0.0f;
        bool default_left = true;  ///< where a NaN feature goes
    };
    const std::vector<Node>& nodes() const { return nodes_; }

  private:
    /// Deepest trees that get the perfect layout (2^depth leaves each); deeper forests walk nodes.
    static constexpr int kMaxPerfectDepth = 10;
    double PredictByNodes(const double* x) const;
    double PredictPerfect(const double* x) const;
    void BuildPerfectLayout();

    std::vector<Node> nodes_;     // all trees, each tree's nodes contiguous
    std::vector<int32_t> roots_;  // the root node of each tree
    double base_ = 0.0;
    int features_ = 0;
    int depth_ = 0;
    // The perfect layout: per tree 2^depth_ - 1 splits (breadth-first) and 2^depth_ leaves; empty
    // when depth_ > kMaxPerfectDepth.
    std::vector<int32_t> split_feature_;
    std::vector<float> split_threshold_;
    std::vector<float> leaf_value_;
};

/// Fits one forest as GbdtForest::Fit(X, y, config, threads) does, elsewhere (the Python module's
/// frustum3d.distributed boosts through XGBoost's Dask backend). Called from training threads,
/// possibly several at once.
using GbdtFitHook = std::function<GbdtForest(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                                             const GbdtConfig& config, int threads)>;

/// Sends the fit of every "gbdt" learner (learner.hpp) in this process to `hook`; an empty hook
/// restores GbdtForest::Fit. Returns the hook it replaces. Thread-safe.
GbdtFitHook SetGbdtFitHook(GbdtFitHook hook);

}  // namespace frustum3d
