// XGBoost through its C API for the fit; the trees leave XGBoost as its JSON model (parsed in
// memory, no file) and are evaluated by our own flat walk.

#include "frustum3d/core/learners/gbdt.hpp"

#include <xgboost/c_api.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <numeric>
#include <stdexcept>
#include <string>
#include <thread>

#include "checked_cast.hpp"
#include "frustum3d/core/base/random.hpp"

namespace frustum3d {
namespace {

void Check(int status, const char* what) {
    if (status != 0) {
        throw std::runtime_error(std::string("xgboost: ") + what + ": " + XGBGetLastError());
    }
}

/// Owns a DMatrix of selected rows of X (row-major float, as XGBoost wants it).
class Matrix {
  public:
    Matrix(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const std::vector<int>& rows) {
        std::vector<float> data(rows.size() * size_t(X.cols()));
        std::vector<float> labels(rows.size());
        for (size_t r = 0; r < rows.size(); ++r) {
            for (Eigen::Index c = 0; c < X.cols(); ++c) {
                data[r * size_t(X.cols()) + size_t(c)] = float(X(rows[r], c));
            }
            labels[r] = float(y(rows[r]));
        }
        Check(XGDMatrixCreateFromMat(data.data(), bst_ulong(rows.size()), bst_ulong(X.cols()),
                                     std::numeric_limits<float>::quiet_NaN(), &handle_),
              "DMatrix");
        Check(XGDMatrixSetFloatInfo(handle_, "label", labels.data(), bst_ulong(labels.size())),
              "labels");
    }
    ~Matrix() { XGDMatrixFree(handle_); }
    Matrix(const Matrix&) = delete;
    Matrix& operator=(const Matrix&) = delete;
    DMatrixHandle get() const { return handle_; }

  private:
    DMatrixHandle handle_ = nullptr;
};

class Booster {
  public:
    Booster(const Matrix& train, const GbdtConfig& config, int threads, double base_score) {
        DMatrixHandle cache[] = {train.get()};
        Check(XGBoosterCreate(cache, 1, &handle_), "booster");
        auto set = [&](const char* name, const std::string& value) {
            Check(XGBoosterSetParam(handle_, name, value.c_str()), name);
        };
        set("verbosity", "0");
        set("objective", "reg:squarederror");
        set("tree_method", "hist");
        set("nthread", std::to_string(threads));
        set("eta", std::to_string(config.learning_rate));
        set("max_depth", std::to_string(config.max_depth));
        set("min_child_weight", std::to_string(config.min_child_weight));
        set("subsample", std::to_string(config.subsample));
        set("colsample_bytree", std::to_string(config.colsample_bytree));
        set("lambda", std::to_string(config.lambda));
        set("max_bin", std::to_string(config.max_bin));
        set("seed", std::to_string(config.seed % 2147483647u));
        set("base_score", std::to_string(base_score));
        set("eval_metric", "rmse");
    }
    ~Booster() { XGBoosterFree(handle_); }
    Booster(const Booster&) = delete;
    Booster& operator=(const Booster&) = delete;

    void Round(int iteration, const Matrix& train) {
        Check(XGBoosterUpdateOneIter(handle_, iteration, train.get()), "boosting round");
    }
    /// The RMSE on `fold` after `iteration`.
    double Rmse(int iteration, const Matrix& fold) {
        DMatrixHandle matrices[] = {fold.get()};
        const char* names[] = {"fold"};
        const char* text = nullptr;
        Check(XGBoosterEvalOneIter(handle_, iteration, matrices, names, 1, &text), "evaluation");
        const std::string result = text;
        const size_t at = result.find("fold-rmse:");
        if (at == std::string::npos) throw std::runtime_error("xgboost: no RMSE in " + result);
        return std::stod(result.substr(at + 10));
    }
    nlohmann::json Model() const {
        bst_ulong length = 0;
        const char* bytes = nullptr;
        Check(XGBoosterSaveModelToBuffer(handle_, R"({"format": "json"})", &length, &bytes),
              "model");
        return nlohmann::json::parse(bytes, bytes + length);
    }
    /// Predictions of the first `trees` trees.
    std::vector<float> PredictRows(const Matrix& rows, int trees) const {
        bst_ulong length = 0;
        const float* values = nullptr;
        Check(XGBoosterPredict(handle_, rows.get(), 0, unsigned(trees), 0, &length, &values),
              "prediction");
        return std::vector<float>(values, values + length);
    }

  private:
    BoosterHandle handle_ = nullptr;
};

/// Appends one XGBoost JSON tree to `nodes`; returns its root index.
int32_t AppendTree(const nlohmann::json& tree, int features, std::vector<GbdtForest::Node>* nodes) {
    const auto& left = tree.at("left_children");
    const auto& right = tree.at("right_children");
    const auto& feature = tree.at("split_indices");
    const auto& condition = tree.at("split_conditions");
    const auto& default_left = tree.at("default_left");
    const size_t count = left.size();
    const int32_t offset = int32_t(nodes->size());
    for (size_t i = 0; i < count; ++i) {
        GbdtForest::Node node;
        const int child = left.at(i).get<int>();
        if (child < 0) {
            node.value = condition.at(i).get<float>();
        } else {
            node.feature = feature.at(i).get<int32_t>();
            node.threshold = condition.at(i).get<float>();
            node.left = offset + child;
            node.right = offset + right.at(i).get<int32_t>();
            node.default_left = default_left.at(i).get<int>() != 0;
            if (node.feature < 0 || node.feature >= features) {
                throw std::runtime_error("xgboost: split on feature out of range");
            }
        }
        nodes->push_back(node);
    }
    return offset;
}

/// The first `trees` trees of a booster as a forest, checked against XGBoost's own predictions
/// of `matrix` (rows `rows` of X).
GbdtForest ForestOf(const Booster& booster, const Matrix& matrix, const Eigen::MatrixXd& X,
                    const std::vector<int>& rows, int trees, double base) {
    std::vector<GbdtForest::Node> nodes;
    std::vector<int32_t> roots;
    const nlohmann::json model = booster.Model();
    const auto& all_trees = model.at("learner").at("gradient_booster").at("model").at("trees");
    for (size_t t = 0; t < all_trees.size() && int(t) < trees; ++t) {
        roots.push_back(AppendTree(all_trees[t], int(X.cols()), &nodes));
    }
    const GbdtForest forest =
        GbdtForest::FromNodes(std::move(nodes), std::move(roots), base, int(X.cols()));
    // The flat walk must give XGBoost's own predictions: check on the first rows.
    const std::vector<float> expected = booster.PredictRows(matrix, trees);
    for (size_t r = 0; r < std::min<size_t>(expected.size(), 64); ++r) {
        const double ours = forest.Predict(X.row(rows[r]).transpose());
        if (std::abs(ours - expected[r]) > 1e-3 * (1.0 + std::abs(expected[r]))) {
            throw std::runtime_error("gbdt: the copied trees disagree with XGBoost's prediction");
        }
    }
    return forest;
}

// XGBoost's threads meet at OpenMP barriers many times per round, and libgomp spins while it
// waits. Below this many rows per thread a round is so short that the barriers cost more than the
// split work: idle, 2 threads save under 0.1 s on 10^4 rows, and on a busy machine (other fits,
// ctest -j) the spinning threads starve each other, 5-50x slower. Small fits use one thread.
constexpr Eigen::Index kRowsPerThread = 20000;

int FitThreads(Eigen::Index rows, int requested) {
    const int cores =
        requested > 0 ? requested : std::max(1, int(std::thread::hardware_concurrency()));
    return int(std::clamp<Eigen::Index>(rows / kRowsPerThread, 1, cores));
}

void RequireFinite(const Eigen::MatrixXd& X, const Eigen::VectorXd& y) {
    if (X.rows() == 0 || X.rows() != y.size() || X.cols() == 0) {
        throw std::invalid_argument("gbdt: no samples or mismatched sizes");
    }
    if (!X.allFinite() || !y.allFinite()) throw std::invalid_argument("gbdt: non-finite input");
}

}  // namespace

GbdtForest GbdtForest::Fit(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                           const GbdtConfig& config, int threads) {
    RequireFinite(X, y);
    threads = FitThreads(X.rows(), threads);
    if (config.max_rounds < 1 || config.max_depth < 1 || config.learning_rate <= 0.0) {
        throw std::invalid_argument("gbdt: max_rounds, max_depth and learning_rate must be > 0");
    }
    std::vector<int> order(size_t(X.rows()));
    std::iota(order.begin(), order.end(), 0);
    SeededRng rng(config.seed);
    for (size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.Next() % i]);
    const double base = y.mean();

    // Early stopping: boost on all but a held-out fold while its RMSE improves.
    const int held_out = int(std::lround(config.validation_fraction * double(order.size())));
    if (config.early_stopping_rounds > 0 && held_out >= 10 && int(order.size()) - held_out >= 10) {
        const std::vector<int> fold(order.end() - held_out, order.end());
        const std::vector<int> fit_rows(order.begin(), order.end() - held_out);
        const Matrix fit(X, y, fit_rows), check(X, y, fold);
        Booster booster(fit, config, threads, base);
        double best = std::numeric_limits<double>::infinity();
        int best_rounds = 1;
        for (int i = 0; i < config.max_rounds; ++i) {
            booster.Round(i, fit);
            const double rmse = booster.Rmse(i, check);
            if (rmse < best) {
                best = rmse;
                best_rounds = i + 1;
            } else if (i + 1 - best_rounds >= config.early_stopping_rounds) {
                break;
            }
        }
        if (!config.refit_on_all) return ForestOf(booster, fit, X, fit_rows, best_rounds, base);
        const Matrix all(X, y, order);
        Booster refit(all, config, threads, base);
        for (int i = 0; i < best_rounds; ++i) refit.Round(i, all);
        return ForestOf(refit, all, X, order, best_rounds, base);
    }
    const Matrix all(X, y, order);
    Booster booster(all, config, threads, base);
    for (int i = 0; i < config.max_rounds; ++i) booster.Round(i, all);
    return ForestOf(booster, all, X, order, config.max_rounds, base);
}

double GbdtForest::Predict(const Eigen::Ref<const Eigen::VectorXd>& x) const {
    const double* values = x.data();
    if (depth_ > kMaxPerfectDepth) return PredictByNodes(values);
    // The branch-free walk sends NaN right; XGBoost sends it its learned default way.
    for (int f = 0; f < features_; ++f) {
        if (std::isnan(values[f])) return PredictByNodes(values);
    }
    return PredictPerfect(values);
}

double GbdtForest::PredictByNodes(const double* x) const {
    double sum = base_;
    const Node* nodes = nodes_.data();
    for (const int32_t root : roots_) {
        const Node* node = nodes + root;
        while (node->feature >= 0) {
            const float value = float(x[node->feature]);
            const bool left = std::isnan(value) ? node->default_left : value < node->threshold;
            node = nodes + (left ? node->left : node->right);
        }
        sum += node->value;
    }
    return sum;
}

double GbdtForest::PredictPerfect(const double* x) const {
    const size_t splits = (size_t(1) << depth_) - 1;
    const size_t leaves = splits + 1;
    const size_t trees = roots_.size();
    const int32_t* feature = split_feature_.data();
    const float* threshold = split_threshold_.data();
    const float* leaf = leaf_value_.data();
    double sum = base_;
    size_t t = 0;
    // Eight independent walks per step let the loads of one tree wait while others go on. The
    // leaves are added in tree order, as the node walk does, so both give the same sum.
    constexpr size_t kLanes = 8;
    for (; t + kLanes <= trees; t += kLanes) {
        size_t index[kLanes] = {};
        for (int level = 0; level < depth_; ++level) {
            for (size_t k = 0; k < kLanes; ++k) {
                const size_t split = (t + k) * splits + index[k];
                const bool right = !(float(x[feature[split]]) < threshold[split]);
                index[k] = 2 * index[k] + 1 + size_t(right);
            }
        }
        for (size_t k = 0; k < kLanes; ++k) sum += leaf[(t + k) * leaves + index[k] - splits];
    }
    for (; t < trees; ++t) {
        size_t index = 0;
        for (int level = 0; level < depth_; ++level) {
            const size_t split = t * splits + index;
            index = 2 * index + 1 + size_t(!(float(x[feature[split]]) < threshold[split]));
        }
        sum += leaf[t * leaves + index - splits];
    }
    return sum;
}

void GbdtForest::BuildPerfectLayout() {
    // Depth of each tree; children come after their parent, so one backward pass finds it.
    std::vector<int> height(nodes_.size(), 0);
    for (size_t i = nodes_.size(); i-- > 0;) {
        const Node& node = nodes_[i];
        if (node.feature >= 0) {
            height[i] = 1 + std::max(height[size_t(node.left)], height[size_t(node.right)]);
        }
    }
    depth_ = 0;
    for (const int32_t root : roots_) depth_ = std::max(depth_, height[size_t(root)]);
    split_feature_.clear();
    split_threshold_.clear();
    leaf_value_.clear();
    if (depth_ > kMaxPerfectDepth) return;
    const size_t splits = (size_t(1) << depth_) - 1;
    const size_t leaves = splits + 1;
    split_feature_.assign(roots_.size() * splits, 0);
    split_threshold_.assign(roots_.size() * splits, 0.0f);
    leaf_value_.assign(roots_.size() * leaves, 0.0f);
    struct Visit {
        int32_t node;
        size_t position;  // breadth-first index in the perfect tree
        int level;
    };
    std::vector<Visit> stack;
    for (size_t t = 0; t < roots_.size(); ++t) {
        stack.push_back({roots_[t], 0, 0});
        while (!stack.empty()) {
            const Visit visit = stack.back();
            stack.pop_back();
            const Node& node = nodes_[size_t(visit.node)];
            if (node.feature >= 0) {
                split_feature_[t * splits + visit.position] = node.feature;
                split_threshold_[t * splits + visit.position] = node.threshold;
                stack.push_back({node.left, 2 * visit.position + 1, visit.level + 1});
                stack.push_back({node.right, 2 * visit.position + 2, visit.level + 1});
                continue;
            }
            // A leaf above the last level fills every leaf below its position; the splits in
            // between keep feature 0, threshold 0 and lead to the same value either way.
            const int below = depth_ - visit.level;
            const size_t first_leaf = ((visit.position + 1) << below) - 1 - splits;
            std::fill_n(leaf_value_.begin() + std::ptrdiff_t(t * leaves + first_leaf),
                        size_t(1) << below, node.value);
        }
    }
}

Parameters GbdtForest::Save() const {
    const Eigen::Index n = Eigen::Index(nodes_.size());
    Eigen::VectorXd feature(n), threshold(n), left(n), right(n), value(n), default_left(n);
    for (Eigen::Index i = 0; i < n; ++i) {
        const Node& node = nodes_[size_t(i)];
        feature[i] = node.feature;
        threshold[i] = node.threshold;
        left[i] = node.left;
        right[i] = node.right;
        value[i] = node.value;
        default_left[i] = node.default_left ? 1.0 : 0.0;
    }
    Parameters p;
    p.vectors["node_feature"] = feature;
    p.vectors["node_threshold"] = threshold;
    p.vectors["node_left"] = left;
    p.vectors["node_right"] = right;
    p.vectors["node_value"] = value;
    p.vectors["node_default_left"] = default_left;
    Eigen::VectorXd roots(Eigen::Index(roots_.size()));
    for (size_t t = 0; t < roots_.size(); ++t) roots[Eigen::Index(t)] = roots_[t];
    p.vectors["tree_roots"] = roots;
    p.scalars["base"] = base_;
    p.scalars["features"] = features_;
    return p;
}

GbdtForest GbdtForest::FromParameters(const Parameters& p) {
    const Eigen::VectorXd& feature = p.Vector("node_feature");
    const Eigen::VectorXd& threshold = p.Vector("node_threshold");
    const Eigen::VectorXd& left = p.Vector("node_left");
    const Eigen::VectorXd& right = p.Vector("node_right");
    const Eigen::VectorXd& value = p.Vector("node_value");
    const Eigen::VectorXd& default_left = p.Vector("node_default_left");
    const Eigen::Index n = feature.size();
    if (threshold.size() != n || left.size() != n || right.size() != n || value.size() != n ||
        default_left.size() != n) {
        throw std::invalid_argument("gbdt: node arrays of different lengths");
    }
    std::vector<Node> nodes(static_cast<size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) {
        Node& node = nodes[size_t(i)];
        node.feature =
            feature[i] >= 0.0 ? detail::CheckedInteger<int32_t>(feature[i], "gbdt feature") : -1;
        node.threshold = float(threshold[i]);
        node.left = detail::CheckedInteger<int32_t>(left[i], "gbdt node_left");
        node.right = detail::CheckedInteger<int32_t>(right[i], "gbdt node_right");
        node.value = float(value[i]);
        node.default_left = default_left[i] != 0.0;
    }
    const Eigen::VectorXd& roots = p.Vector("tree_roots");
    std::vector<int32_t> tree_roots;
    for (Eigen::Index t = 0; t < roots.size(); ++t) {
        tree_roots.push_back(detail::CheckedInteger<int32_t>(roots[t], "gbdt tree_roots"));
    }
    return FromNodes(std::move(nodes), std::move(tree_roots), p.Scalar("base"),
                     detail::CheckedInteger<int>(p.Scalar("features"), "gbdt features"));
}

GbdtForest GbdtForest::FromXGBoostJson(const std::string& model, int trees, double base,
                                       int features) {
    try {
        const nlohmann::json json = nlohmann::json::parse(model);
        const auto& all = json.at("learner").at("gradient_booster").at("model").at("trees");
        if (trees < 1 || size_t(trees) > all.size()) {
            throw std::invalid_argument(std::to_string(trees) + " trees asked of a model of " +
                                        std::to_string(all.size()));
        }
        std::vector<Node> nodes;
        std::vector<int32_t> roots;
        for (int t = 0; t < trees; ++t)
            roots.push_back(AppendTree(all[size_t(t)], features, &nodes));
        return FromNodes(std::move(nodes), std::move(roots), base, features);
    } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(std::string("gbdt: XGBoost JSON model: ") + e.what());
    } catch (const std::exception& e) {  // nlohmann's parse and type errors, a bad split
        throw std::invalid_argument(std::string("gbdt: XGBoost JSON model: ") + e.what());
    }
}

GbdtForest GbdtForest::FromNodes(std::vector<Node> nodes, std::vector<int32_t> roots, double base,
                                 int features) {
    const auto n = int32_t(nodes.size());
    if (features < 1 || !std::isfinite(base)) {
        throw std::invalid_argument("gbdt: no features or a non-finite base value");
    }
    // Children must point forward within the arrays, so every walk ends at a leaf.
    for (int32_t i = 0; i < n; ++i) {
        Node& node = nodes[size_t(i)];
        if (node.feature >= 0) {
            if (node.feature >= features || node.left <= i || node.right <= i || node.left >= n ||
                node.right >= n || !std::isfinite(node.threshold)) {
                throw std::invalid_argument("gbdt: node " + std::to_string(i) + " is invalid");
            }
            node.value = 0.0f;
        } else {
            node = Node{-1, 0.0f, -1, -1, node.value, true};
            if (!std::isfinite(node.value)) throw std::invalid_argument("gbdt: non-finite leaf");
        }
    }
    for (const int32_t root : roots) {
        if (root < 0 || root >= n) throw std::invalid_argument("gbdt: tree root out of range");
    }
    GbdtForest forest;
    forest.nodes_ = std::move(nodes);
    forest.roots_ = std::move(roots);
    forest.base_ = base;
    forest.features_ = features;
    forest.BuildPerfectLayout();
    return forest;
}

}  // namespace frustum3d
