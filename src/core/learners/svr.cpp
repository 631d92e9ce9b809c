#include "frustum3d/core/learners/svr.hpp"

#include <svm.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "frustum3d/core/base/parallel.hpp"

namespace frustum3d {
namespace {

void Silent(const char*) {}

// libsvm prints progress to stdout unless told otherwise; the core never prints.
void SilenceLibsvm() {
    static std::once_flag once;
    std::call_once(once, [] { svm_set_print_string_function(&Silent); });
}

// libsvm's sparse rows: every feature (dense), 1-based indices, terminated by index -1.
struct LibsvmProblem {
    std::vector<svm_node> nodes;
    std::vector<svm_node*> rows;
    std::vector<double> targets;
    svm_problem problem{};

    LibsvmProblem(const Eigen::MatrixXd& X, const Eigen::VectorXd& y) {
        const int n = int(X.rows());
        const int d = int(X.cols());
        nodes.resize(size_t(n) * (d + 1));
        rows.resize(n);
        targets.assign(y.data(), y.data() + n);
        for (int i = 0; i < n; ++i) {
            svm_node* row = &nodes[size_t(i) * (d + 1)];
            for (int j = 0; j < d; ++j) row[j] = {j + 1, X(i, j)};
            row[d] = {-1, 0.0};
            rows[i] = row;
        }
        problem.l = n;
        problem.y = targets.data();
        problem.x = rows.data();
    }
};

// A problem over an RbfGram's rows: the shared kernel with one target's values.
struct GramProblem {
    std::vector<svm_node*> rows;
    std::vector<double> targets;
    svm_problem problem{};
};

struct ModelDeleter {
    void operator()(svm_model* model) const { svm_free_and_destroy_model(&model); }
};

}  // namespace

// libsvm's precomputed-kernel rows: node 0 holds the row's 1-based sample number, nodes 1..n the
// kernel values (index j + 1 for sample j), then the terminator.
struct RbfGram::Rows {
    std::vector<svm_node> nodes;
    std::vector<svm_node*> rows;
};

RbfGram::~RbfGram() = default;

std::shared_ptr<const RbfGram> RbfGram::Of(const Eigen::MatrixXd& X, double gamma) {
    const Eigen::Index n = X.rows();
    if (n == 0 || n > kMaxSamples || !(gamma > 0.0)) return nullptr;
    // libsvm's own RBF arithmetic: exp(-gamma (|xi|^2 + |xj|^2 - 2 xi.xj)).
    const Eigen::VectorXd squared = X.rowwise().squaredNorm();
    const Eigen::MatrixXd dots = X * X.transpose();
    std::shared_ptr<RbfGram> gram(new RbfGram());
    gram->gamma_ = gamma;
    gram->samples_ = n;
    gram->rows_ = std::make_unique<Rows>();
    Rows& r = *gram->rows_;
    const size_t width = size_t(n) + 2;
    r.nodes.resize(size_t(n) * width);
    r.rows.resize(size_t(n));
    for (Eigen::Index i = 0; i < n; ++i) {
        svm_node* row = &r.nodes[size_t(i) * width];
        row[0] = {0, double(i + 1)};
        for (Eigen::Index j = 0; j < n; ++j) {
            row[j + 1] = {int(j + 1),
                          std::exp(-gamma * (squared[i] + squared[j] - 2.0 * dots(i, j)))};
        }
        row[n + 1] = {-1, 0.0};
        r.rows[size_t(i)] = row;
    }
    return gram;
}

double ScaleGamma(const Eigen::MatrixXd& X) {
    if (X.size() == 0) return 1.0;
    const double mean = X.mean();
    const double variance = (X.array() - mean).square().mean();
    return variance > 0.0 ? 1.0 / (double(X.cols()) * variance) : 1.0;
}

Svr Svr::Fit(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const SvrConfig& config,
             const RbfGram* gram) {
    if (X.rows() == 0 || X.cols() == 0) throw std::invalid_argument("SVR: no training samples");
    if (X.rows() != y.size()) {
        throw std::invalid_argument("SVR: " + std::to_string(X.rows()) + " samples but " +
                                    std::to_string(y.size()) + " targets");
    }
    if (!X.allFinite() || !y.allFinite()) throw std::invalid_argument("SVR: non-finite input");
    SilenceLibsvm();

    svm_parameter param{};
    param.svm_type = EPSILON_SVR;
    param.kernel_type = RBF;
    param.gamma = config.gamma > 0.0 ? config.gamma : ScaleGamma(X);
    const bool precomputed =
        gram != nullptr && gram->Samples() == X.rows() && gram->Gamma() == param.gamma;
    // The problem libsvm reads: dense feature rows, or the shared kernel rows with our targets.
    std::unique_ptr<LibsvmProblem> features;
    GramProblem kernel;
    const svm_problem* problem = nullptr;
    if (precomputed) {
        param.kernel_type = PRECOMPUTED;
        kernel.rows = gram->rows().rows;
        kernel.targets.assign(y.data(), y.data() + y.size());
        kernel.problem.l = int(X.rows());
        kernel.problem.y = kernel.targets.data();
        kernel.problem.x = kernel.rows.data();
        problem = &kernel.problem;
    } else {
        features = std::make_unique<LibsvmProblem>(X, y);
        problem = &features->problem;
    }
    param.C = config.C;
    param.p = config.epsilon;
    param.eps = config.tolerance;
    param.cache_size = config.cache_mb;
    param.shrinking = 1;
    param.probability = 0;
    if (const char* message = svm_check_parameter(problem, &param)) {
        throw std::invalid_argument(std::string("SVR: ") + message);
    }
    std::unique_ptr<svm_model, ModelDeleter> model(svm_train(problem, &param));

    Svr svr;
    svr.gamma_ = param.gamma;
    svr.rho_ = model->rho[0];
    const int n_sv = model->l;
    svr.support_vectors_.resize(X.cols(), n_sv);
    svr.coefficients_.resize(n_sv);
    for (int s = 0; s < n_sv; ++s) {
        // Copy the training row itself: libsvm's SV nodes point into our problem arrays.
        svr.support_vectors_.col(s) = X.row(model->sv_indices[s] - 1).transpose();
        svr.coefficients_[s] = model->sv_coef[0][s];
    }
    return svr;
}

Svr Svr::FromParameters(Eigen::MatrixXd support_vectors, Eigen::VectorXd coefficients, double rho,
                        double gamma) {
    if (support_vectors.cols() != coefficients.size()) {
        throw std::invalid_argument("SVR parameters: support vector and coefficient counts differ");
    }
    if (!(gamma > 0.0) || !std::isfinite(rho) || !support_vectors.allFinite() ||
        !coefficients.allFinite()) {
        throw std::invalid_argument("SVR parameters: non-finite values or gamma <= 0");
    }
    Svr svr;
    svr.support_vectors_ = std::move(support_vectors);
    svr.coefficients_ = std::move(coefficients);
    svr.rho_ = rho;
    svr.gamma_ = gamma;
    return svr;
}

double Svr::Predict(const Eigen::Ref<const Eigen::VectorXd>& x) const {
    double sum = 0.0;
    for (Eigen::Index s = 0; s < support_vectors_.cols(); ++s) {
        sum += coefficients_[s] * std::exp(-gamma_ * (support_vectors_.col(s) - x).squaredNorm());
    }
    return sum - rho_;
}

std::unique_ptr<SharedRbfKernel> SharedRbfKernel::Of(const std::vector<const Svr*>& models) {
    if (models.empty()) return nullptr;
    for (const Svr* model : models) {
        if (model == nullptr || model->Gamma() != models.front()->Gamma() ||
            model->NumFeatures() != models.front()->NumFeatures() ||
            model->SupportVectors().cols() == 0) {
            return nullptr;
        }
    }
    const Eigen::Index features = models.front()->NumFeatures();
    // The union: a support vector is identified by its exact bytes.
    std::unordered_map<std::string, Eigen::Index> column_of;
    std::vector<const double*> columns;
    std::vector<std::vector<std::pair<Eigen::Index, double>>> uses(models.size());
    for (size_t m = 0; m < models.size(); ++m) {
        const Eigen::MatrixXd& sv = models[m]->SupportVectors();
        for (Eigen::Index s = 0; s < sv.cols(); ++s) {
            const double* column = sv.col(s).data();
            const std::string key(reinterpret_cast<const char*>(column),
                                  size_t(features) * sizeof(double));
            const auto [at, added] = column_of.emplace(key, Eigen::Index(columns.size()));
            if (added) columns.push_back(column);
            uses[m].emplace_back(at->second, models[m]->Coefficients()[s]);
        }
    }
    auto kernel = std::make_unique<SharedRbfKernel>();
    const Eigen::Index n = Eigen::Index(columns.size());
    kernel->support_vectors_.resize(features, n);
    for (Eigen::Index c = 0; c < n; ++c) {
        kernel->support_vectors_.col(c) =
            Eigen::Map<const Eigen::VectorXd>(columns[size_t(c)], features);
    }
    kernel->squared_norms_ = kernel->support_vectors_.colwise().squaredNorm().transpose();
    kernel->coefficients_ = Eigen::MatrixXd::Zero(n, Eigen::Index(models.size()));
    kernel->rho_.resize(Eigen::Index(models.size()));
    for (size_t m = 0; m < models.size(); ++m) {
        for (const auto& [column, coefficient] : uses[m]) {
            kernel->coefficients_(column, Eigen::Index(m)) += coefficient;
        }
        kernel->rho_[Eigen::Index(m)] = models[m]->Rho();
    }
    kernel->gamma_ = models.front()->Gamma();
    return kernel;
}

void SharedRbfKernel::Predict(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::VectorXd* kernel,
                              Eigen::Ref<Eigen::VectorXd> out) const {
    if (x.size() != support_vectors_.rows() || out.size() != rho_.size()) {
        throw std::invalid_argument("shared RBF kernel: " + std::to_string(x.size()) +
                                    " features for " + std::to_string(support_vectors_.rows()));
    }
    if (kernel->size() != support_vectors_.cols()) kernel->resize(support_vectors_.cols());
    // |sv - x|^2 = |sv|^2 + |x|^2 - 2 sv.x (as libsvm computes it), clamped at 0 against rounding.
    kernel->noalias() = support_vectors_.transpose() * x;
    const double x_norm = x.squaredNorm();
    *kernel = (-gamma_ * ((squared_norms_.array() + x_norm - 2.0 * kernel->array()).max(0.0)))
                  .exp()
                  .matrix();
    out.noalias() = coefficients_.transpose() * *kernel;
    out -= rho_;
}

SvrGridSearchResult GridSearchSvr(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                                  const SvrConfig& base, const SvrGridSearchConfig& grid,
                                  int threads) {
    const int n = int(X.rows());
    const int folds = std::clamp(grid.folds, 2, std::max(2, n));
    if (n < 2) throw std::invalid_argument("SVR grid search: fewer than 2 samples");
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::mt19937_64 rng(grid.seed);
    std::shuffle(order.begin(), order.end(), rng);
    std::vector<int> fold_of(n);
    for (int i = 0; i < n; ++i) fold_of[order[i]] = int(int64_t(i) * folds / n);

    const double scale_gamma = ScaleGamma(X);
    std::vector<SvrConfig> combinations;
    for (double c : grid.C) {
        for (double e : grid.epsilon) {
            for (double g : grid.gamma_factor) {
                SvrConfig config = base;
                config.C = c;
                config.epsilon = e;
                config.gamma = g * scale_gamma;
                combinations.push_back(config);
            }
        }
    }
    if (combinations.empty()) throw std::invalid_argument("SVR grid search: empty grid");

    // Fold matrices are shared by all combinations.
    std::vector<Eigen::MatrixXd> train_X(folds), test_X(folds);
    std::vector<Eigen::VectorXd> train_y(folds), test_y(folds);
    for (int f = 0; f < folds; ++f) {
        const int test_count = int(std::count(fold_of.begin(), fold_of.end(), f));
        train_X[f].resize(n - test_count, X.cols());
        train_y[f].resize(n - test_count);
        test_X[f].resize(test_count, X.cols());
        test_y[f].resize(test_count);
        for (int i = 0, a = 0, b = 0; i < n; ++i) {
            if (fold_of[i] == f) {
                test_X[f].row(b) = X.row(i);
                test_y[f][b++] = y[i];
            } else {
                train_X[f].row(a) = X.row(i);
                train_y[f][a++] = y[i];
            }
        }
    }

    SvrGridSearchResult result;
    result.cv_mse.assign(combinations.size(), 0.0);
    std::mutex mse_mutex;
    ParallelFor(combinations.size() * folds, threads, [&](size_t job) {
        const size_t c = job / folds;
        const int f = int(job % folds);
        if (train_X[f].rows() == 0 || test_X[f].rows() == 0) return;
        const Svr model = Svr::Fit(train_X[f], train_y[f], combinations[c]);
        double squared = 0.0;
        for (Eigen::Index i = 0; i < test_X[f].rows(); ++i) {
            const double e = model.Predict(test_X[f].row(i).transpose()) - test_y[f][i];
            squared += e * e;
        }
        std::lock_guard lock(mse_mutex);
        result.cv_mse[c] += squared / n;
    });
    const size_t best = size_t(std::min_element(result.cv_mse.begin(), result.cv_mse.end()) -
                               result.cv_mse.begin());
    result.best = combinations[best];
    result.best_mse = result.cv_mse[best];
    return result;
}

}  // namespace frustum3d
