// What frustum3d.distributed drives: a scene shard observed into a store, shards merged, and a
// detector trained on stores with its boosted-tree fits sent to a Python function (XGBoost's Dask
// backend). The rows, targets, folds and order of every fit stay the library's (gbdt_seam.hpp);
// the function only boosts.

#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <numeric>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "binding.hpp"
#include "frustum3d/core/base/random.hpp"
#include "frustum3d/io/config_json.hpp"
#include "gbdt_seam.hpp"

namespace frustum3d::python {
namespace {

// ------------------------------------------------------------------ external boosted-tree fits

/// Rows `rows` of X as a row-major float32 array (what XGBoost reads), and of y.
py::array_t<float> RowsOf(const Eigen::MatrixXd& X, const std::vector<int>& rows) {
    py::array_t<float> out({py::ssize_t(rows.size()), py::ssize_t(X.cols())});
    auto view = out.mutable_unchecked<2>();
    for (size_t r = 0; r < rows.size(); ++r) {
        for (Eigen::Index c = 0; c < X.cols(); ++c) view(py::ssize_t(r), c) = float(X(rows[r], c));
    }
    return out;
}

py::array_t<float> ValuesOf(const Eigen::VectorXd& y, const std::vector<int>& rows) {
    py::array_t<float> out(py::ssize_t(rows.size()));
    auto view = out.mutable_unchecked<1>();
    for (size_t r = 0; r < rows.size(); ++r) view(py::ssize_t(r)) = float(y(rows[r]));
    return out;
}

/// GbdtForest::Fit's booster parameters (src/core/learners/gbdt.cpp), as the strings it sets.
py::dict BoosterParameters(const GbdtConfig& config, int threads, double base_score) {
    py::dict p;
    p["verbosity"] = "0";
    p["objective"] = "reg:squarederror";
    p["tree_method"] = "hist";
    p["nthread"] = std::to_string(threads);
    p["eta"] = std::to_string(config.learning_rate);
    p["max_depth"] = std::to_string(config.max_depth);
    p["min_child_weight"] = std::to_string(config.min_child_weight);
    p["subsample"] = std::to_string(config.subsample);
    p["colsample_bytree"] = std::to_string(config.colsample_bytree);
    p["lambda"] = std::to_string(config.lambda);
    p["max_bin"] = std::to_string(config.max_bin);
    p["seed"] = std::to_string(config.seed % 2147483647u);
    p["base_score"] = std::to_string(base_score);
    p["eval_metric"] = "rmse";
    return p;
}

/// A GbdtFitHook that boosts through `fit` (a Python callable), with GbdtForest::Fit's rows: the
/// same seeded shuffle, the same held-out fold for early stopping, the same base score.
///
/// fit(X, y, X_fold, y_fold, params, rounds, early_stopping_rounds) -> (model_json, trees,
/// predictions): X (n, f) float32 and y (n,) the rows to boost on; X_fold / y_fold the fold whose
/// RMSE stops the boosting (None: boost `rounds` rounds); params XGBoost's; model_json the
/// booster's JSON (bytes or str), trees how many of its trees to keep (the best round count),
/// predictions its predictions of the first rows of X (at most 64) with those trees, which the
/// copied trees are checked against.
class PythonFit {
  public:
    explicit PythonFit(py::object fit) : fit_(std::move(fit)) {}

    GbdtForest operator()(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                          const GbdtConfig& config, int threads) {
        if (X.rows() == 0 || X.rows() != y.size() || X.cols() == 0) {
            throw std::invalid_argument("gbdt: no samples or mismatched sizes");
        }
        if (!X.allFinite() || !y.allFinite()) throw std::invalid_argument("gbdt: non-finite input");
        if (config.max_rounds < 1 || config.max_depth < 1 || config.learning_rate <= 0.0) {
            throw std::invalid_argument(
                "gbdt: max_rounds, max_depth and learning_rate must be > 0");
        }
        // GbdtForest::Fit's thread rule: one per 20 000 rows.
        const int cores =
            threads > 0 ? threads : std::max(1, int(std::thread::hardware_concurrency()));
        threads = int(std::clamp<Eigen::Index>(X.rows() / 20000, 1, cores));
        std::vector<int> order(size_t(X.rows()));
        std::iota(order.begin(), order.end(), 0);
        SeededRng rng(config.seed);
        for (size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.Next() % i]);
        const double base = y.mean();
        const int held_out = int(std::lround(config.validation_fraction * double(order.size())));
        const bool stops = config.early_stopping_rounds > 0 && held_out >= 10 &&
                           int(order.size()) - held_out >= 10;
        std::vector<int> rows = order, fold;
        if (stops) {
            fold.assign(order.end() - held_out, order.end());
            rows.assign(order.begin(), order.end() - held_out);
        }
        // One fit at a time: a Dask training takes every worker, and XGBoost's collective is one
        // per worker process.
        const std::lock_guard lock(mutex_);
        auto [model, trees] = Boost(X, y, rows, fold, config, threads, base, config.max_rounds,
                                    stops ? config.early_stopping_rounds : 0);
        if (stops && config.refit_on_all) {
            std::tie(model, trees) = Boost(X, y, order, {}, config, threads, base, trees, 0);
            rows = order;
        }
        (void)rows;
        return GbdtForest::FromXGBoostJson(model, trees, base, int(X.cols()));
    }

    int fits() const { return fits_; }

  private:
    std::pair<std::string, int> Boost(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                                      const std::vector<int>& rows, const std::vector<int>& fold,
                                      const GbdtConfig& config, int threads, double base,
                                      int rounds, int early_stopping) {
        py::gil_scoped_acquire gil;
        ++fits_;
        try {
            py::object X_fold = py::none(), y_fold = py::none();
            if (!fold.empty()) {
                X_fold = RowsOf(X, fold);
                y_fold = ValuesOf(y, fold);
            }
            const py::tuple out =
                fit_(RowsOf(X, rows), ValuesOf(y, rows), X_fold, y_fold,
                     BoosterParameters(config, threads, base), rounds, early_stopping);
            if (out.size() != 3)
                throw std::runtime_error("expected (model_json, trees, predictions)");
            const std::string model = py::isinstance<py::bytes>(out[0])
                                          ? std::string(out[0].cast<py::bytes>())
                                          : out[0].cast<std::string>();
            const int trees = out[1].cast<int>();
            const auto predictions = out[2].cast<py::array_t<double, py::array::forcecast>>();
            // The copied trees must predict what the booster predicted (as GbdtForest::Fit checks).
            const GbdtForest forest =
                GbdtForest::FromXGBoostJson(model, trees, base, int(X.cols()));
            const auto p = predictions.unchecked<1>();
            for (py::ssize_t r = 0; r < std::min<py::ssize_t>(p.shape(0), py::ssize_t(rows.size()));
                 ++r) {
                const double ours = forest.Predict(X.row(rows[size_t(r)]).transpose());
                if (std::abs(ours - p(r)) > 1e-3 * (1.0 + std::abs(p(r)))) {
                    throw std::runtime_error(
                        "the copied trees disagree with the booster's prediction of row " +
                        std::to_string(r));
                }
            }
            return {model, trees};
        } catch (py::error_already_set& e) {
            throw std::runtime_error(std::string("gbdt (external fit): ") + e.what());
        } catch (const py::cast_error& e) {
            throw std::runtime_error(std::string("gbdt (external fit): bad result: ") + e.what());
        } catch (const std::runtime_error& e) {
            throw std::runtime_error(std::string("gbdt (external fit): ") + e.what());
        }
    }

    py::object fit_;
    std::mutex mutex_;
    int fits_ = 0;  // guarded by the GIL
};

// ------------------------------------------------------------------------------- the bindings

py::dict ObserveShardOf(const PyDataset& data, py::handle out, int shard, int shards,
                        py::handle classes, py::handle config, bool paper, bool shared_model,
                        bool class_settings, int min_class_objects,
                        const std::vector<std::string>& settings, bool paper_filters,
                        bool all_cameras, py::handle min_depth, py::handle near_plane, int threads,
                        py::handle observe_threads, py::object progress) {
    if (shards < 1 || shard < 0 || shard >= shards) {
        throw py::value_error("shard: " + std::to_string(shard) + "/" + std::to_string(shards) +
                              ": expected K/N with 0 <= K < N");
    }
    const std::vector<std::string> names = RunClasses(data, classes, {"car"});
    // The CLI's DetectorArgs::ToConfig(threads, classes).
    DetectorConfig c = WithSettings(ConfigOf(config, paper), settings);
    c.regression.threads = threads;
    if (!shared_model) c.classes = names;
    c.class_settings = class_settings;
    c.min_class_objects = min_class_objects;
    // The store records `threads` (the CLI's --threads) in its configuration; the frames may be
    // observed on another number (a Dask worker's).
    const int workers = observe_threads.is_none()
                            ? threads
                            : CastOf<int>(observe_threads, "observe_threads", "an integer");
    const Run r = RunOf(data, names, paper_filters, all_cameras, min_depth, near_plane, workers);
    const std::string dir = PathOf(out);
    // The library calls progress on its frame threads, where nothing may be thrown: an error of
    // the callback is kept, and raised once the frames are done, before anything is written.
    std::function<void(size_t, size_t)> report;
    std::string progress_error;
    std::mutex progress_mutex;
    if (!progress.is_none()) {
        report = [&](size_t done, size_t total) {
            const std::lock_guard lock(progress_mutex);
            if (!progress_error.empty()) return;
            py::gil_scoped_acquire gil;
            try {
                progress(done, total);
            } catch (py::error_already_set& e) {
                progress_error = e.what();
            }
        };
    }
    ShardObservation result;
    {
        py::gil_scoped_release release;
        result = ObserveShard(r.run, *r.owner, c, shard, shards, report);
        if (!progress_error.empty()) {
            throw std::runtime_error("observe: shard " + std::to_string(shard) + "/" +
                                     std::to_string(shards) + ": " + progress_error);
        }
        WriteObservationStore(dir, result.store);  // whole or not at all
    }
    py::dict d;
    d["objects"] = result.store.objects.size();
    d["frames"] = result.observed.frames;
    d["proposals"] = result.observed.proposals;
    d["seconds"] = result.observed.seconds;
    return d;
}

py::dict TrainOnStoresOf(const std::vector<py::object>& dirs, py::handle out,
                         const std::vector<std::string>& settings, int threads, py::object fit) {
    std::vector<std::string> folders;
    for (const py::object& dir : dirs) folders.push_back(PathOf(dir));
    const std::string model = PathOf(out);
    std::optional<StoreTraining> result;
    int fits = 0;
    const auto train = [&] {
        result.emplace(TrainOnStores(folders, settings, threads));
        SaveModel(model, result->detector, result->record);
    };
    if (fit.is_none()) {
        py::gil_scoped_release release;
        train();
    } else {
        auto hook = std::make_shared<PythonFit>(fit);
        {
            py::gil_scoped_release release;
            const GbdtFitHookGuard guard(
                [hook](const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const GbdtConfig& config,
                       int fit_threads) { return (*hook)(X, y, config, fit_threads); });
            train();
        }
        fits = hook->fits();
    }
    py::dict d;
    d["objects"] = result->objects;
    d["read_s"] = result->read_s;
    d["seconds"] = result->record.seconds;
    d["features_s"] = result->features_s;
    d["regression_s"] = result->regression_s;
    d["external_fits"] = fits;
    py::dict skipped;
    for (const SkippedClass& c : result->detector.skipped()) {
        skipped[py::str(c.detection_class)] = c.objects;
    }
    d["skipped"] = skipped;
    d["config"] = FromJson(DetectorConfigJson(result->detector.config()));
    return d;
}

}  // namespace

void BindDistributed(py::module_& m) {
    m.def("observe_shard", &ObserveShardOf, py::arg("dataset"), py::arg("out"), py::kw_only(),
          py::arg("shard") = 0, py::arg("shards") = 1, py::arg("classes") = py::none(),
          py::arg("config") = py::none(), py::arg("paper") = false, py::arg("shared_model") = false,
          py::arg("class_settings") = true,
          py::arg("min_class_objects") = DetectorConfig{}.min_class_objects,
          py::arg("settings") = std::vector<std::string>{}, py::arg("paper_filters") = false,
          py::arg("all_cameras") = false, py::arg("min_depth") = py::none(),
          py::arg("near_plane") = py::none(), py::arg("threads") = 0,
          py::arg("observe_threads") = py::none(), py::arg("progress") = py::none(),
          "`frustum3d observe --shard shard/shards --out out` on a Dataset's ground-truth "
          "objects: steps 1-3 of the detector of config (a dict over default_config(paper)), "
          "settings ('path=value', the CLI's --set), classes (one model per class unless "
          "shared_model), written as an observation store that appears whole or not at all. "
          "observe_threads (default: threads) observe the frames; threads is what the store's "
          "configuration records. progress(done, total) follows the frames (an exception it "
          "raises fails the shard, and nothing is written). Returns {objects, frames, "
          "proposals, seconds}.");
    m.def(
        "merge_observation_stores",
        [](const std::vector<py::object>& dirs, py::handle out) {
            std::vector<std::string> folders;
            for (const py::object& dir : dirs) folders.push_back(PathOf(dir));
            const std::string target = PathOf(out);
            py::gil_scoped_release release;
            const ObservationStore merged = ReadStores(folders);
            WriteObservationStore(target, merged);
            return merged.objects.size();
        },
        py::arg("dirs"), py::arg("out"),
        "Merges observation stores (shards of one observation) into one at out, in dataset "
        "order, as train --observations merges them; returns its object count. DatasetError "
        "names the folders when they do not merge (other settings or datasets, an object twice).");
    m.def(
        "_store_training_config",
        [](py::dict config, const std::vector<std::string>& settings) {
            const DetectorConfig store = DetectorConfigFromJson(ToJson(config));
            return FromJson(DetectorConfigJson(StoreTrainingConfig(store, settings, 0)));
        },
        py::arg("config"), py::arg("settings"),
        "The configuration train_on_observations trains with: a store's (index.json's "
        "\"config\") with step 4's settings laid over");
    m.def("train_on_observations", &TrainOnStoresOf, py::arg("dirs"), py::arg("out"), py::kw_only(),
          py::arg("settings") = std::vector<std::string>{}, py::arg("threads") = 0,
          py::arg("fit_gbdt") = py::none(),
          "`frustum3d train --observations dirs --out out`: step 4's settings ('path=value': "
          "regression/..., scorer/learner/..., box_fit/..., min_class_objects=...) over the "
          "stores' configuration. fit_gbdt(X, y, X_fold, y_fold, params, rounds, "
          "early_stopping_rounds) -> (model_json, trees, predictions), when given, boosts every "
          "'gbdt' learner's trees (e.g. with xgboost.dask) on the rows the library chose. Returns "
          "{objects, read_s, seconds, features_s, regression_s, external_fits, skipped, config}.");
}

}  // namespace frustum3d::python
