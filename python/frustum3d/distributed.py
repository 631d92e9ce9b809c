"""frustum3d on a Dask cluster: observe a dataset's scene shards on the workers, and train the
boosted-tree learners with XGBoost's own Dask backend (xgboost.dask).

    python3 -m frustum3d.distributed observe --scheduler ADDRESS|local:N --shards S \\
        --dataset nuscenes --dataroot DIR [DATASET-OPTIONS] [DETECTOR-OPTIONS] --out STORE
    python3 -m frustum3d.distributed train --scheduler ADDRESS|local:N|none \\
        --observations STORE [STORE...] [LEARNER-OPTIONS] --out MODEL
    python3 -m frustum3d.distributed merge --out STORE SHARD [SHARD...]

observe: each worker calls the library (frustum3d._core.observe_shard, not a subprocess) on one
scene shard (`frustum3d observe --shard K/S`'s rule: scene i by sorted name is in shard i mod S)
and writes that shard's store; the shards are then merged into one store at --out, in dataset
order, which equals `frustum3d observe`'s array by array. A shard's store appears whole or not at
all (the library stages it), only shards whose task finished are merged, and a worker lost
mid-shard is replaced and its shard observed again.

train: the library trains (frustum3d._core.train_on_observations: the same code as `frustum3d
train --observations`), and every boosted-tree ("gbdt") fit it makes, on the rows, targets and
held-out fold it chose, is boosted by xgboost.dask on the cluster's workers. Learners that do not
distribute (libsvm's SVR) are trained on this machine, and the command says which.

The stores' folders must be visible to every worker at the same path (a shared file system, or
one machine). See docs/DISTRIBUTED.md.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import socket
import sys
import time
import uuid
from dataclasses import dataclass, field
from typing import Any, Callable, Iterator, Optional, Sequence

import numpy as np

from . import _core

# ----------------------------------------------------------------------------------- clusters


@dataclass
class Cluster:
    """A Dask client, and the LocalCluster it owns for `local:N`."""

    client: Any
    local: Any = None
    description: str = ""

    def workers(self) -> list[str]:
        return sorted(self.client.scheduler_info()["workers"])

    def close(self) -> None:
        self.client.close()
        if self.local is not None:
            self.local.close()


def connect(scheduler: str, threads_per_worker: int = 0) -> Cluster:
    """`local:N` starts a LocalCluster of N worker processes on this machine (each with
    threads_per_worker threads; 0 = the cores shared out); anything else is a scheduler address
    (tcp://host:8786) or a scheduler file (a path ending in .json)."""
    import distributed

    if scheduler.startswith("local:"):
        try:
            n = int(scheduler[len("local:"):])
        except ValueError:
            n = 0
        if n < 1:
            raise SystemExit(f"--scheduler {scheduler}: expected local:N with N >= 1 workers")
        threads = threads_per_worker or max(1, (os.cpu_count() or 1) // n)
        # Processes, each under a nanny that restarts it when it dies: a lost worker's tasks
        # are given to another.
        local = distributed.LocalCluster(n_workers=n, threads_per_worker=threads,
                                         processes=True, dashboard_address=None,
                                         host="127.0.0.1")
        client = distributed.Client(local)
        return Cluster(client, local, f"a local cluster of {n} workers x {threads} threads")
    if scheduler.endswith(".json"):
        client = distributed.Client(scheduler_file=scheduler)
    else:
        client = distributed.Client(scheduler)
    return Cluster(client, None, f"the scheduler {scheduler}")


def log(message: str) -> None:
    print(f"frustum3d.distributed: {message}", file=sys.stderr, flush=True)


# ------------------------------------------------------------------------------------ observe


@dataclass
class DatasetSpec:
    """What opens the dataset on a worker (open_dataset's arguments) and what observes it
    (observe_shard's)."""

    name: str
    root: str
    open_options: dict = field(default_factory=dict)
    observe_options: dict = field(default_factory=dict)


def shard_name(shard: int, shards: int) -> str:
    return f"shard-{shard:04d}-of-{shards:04d}"


def _attempt_marker(parts: str, shard: int, shards: int, worker: str) -> str:
    """Records that `worker` began observing the shard; returns the marker's path."""
    folder = os.path.join(parts, "attempts")
    os.makedirs(folder, exist_ok=True)
    path = os.path.join(folder, f"{shard_name(shard, shards)}.{uuid.uuid4().hex}")
    with open(path, "w") as f:
        json.dump({"worker": worker, "host": socket.gethostname(), "pid": os.getpid(),
                   "started": time.time()}, f)
    return path


def attempts_of(parts: str, shard: int, shards: int) -> list[dict]:
    """The attempts at a shard so far, oldest first."""
    folder = os.path.join(parts, "attempts")
    prefix = shard_name(shard, shards) + "."
    found = []
    for name in os.listdir(folder) if os.path.isdir(folder) else []:
        if name.startswith(prefix):
            try:
                with open(os.path.join(folder, name)) as f:
                    found.append(json.load(f))
            except (OSError, ValueError):
                continue
    return sorted(found, key=lambda a: a["started"])


def observe_shard_task(spec: DatasetSpec, shard: int, shards: int, parts: str,
                       progress: Optional[Callable[[int, int, int], None]] = None) -> dict:
    """One shard on a Dask worker: opens the dataset, runs the library's steps 1-3 on the shard's
    scenes with the worker's threads, and writes the shard's store into `parts`. `progress(shard,
    done, total)` follows the frames."""
    try:
        import distributed

        worker = distributed.get_worker()
        address, threads = worker.address, worker.state.nthreads
    except (ImportError, ValueError):
        address, threads = f"pid {os.getpid()}", 0
    _attempt_marker(parts, shard, shards, address)
    start = time.time()
    dataset = _core.open_dataset(spec.name, spec.root, **spec.open_options)
    options = dict(spec.observe_options)
    options.setdefault("observe_threads", options.get("threads") or threads)
    report = None
    if progress is not None:
        def report(done: int, total: int) -> None:
            progress(shard, done, total)
    out = os.path.join(parts, shard_name(shard, shards))
    result = _core.observe_shard(dataset, out, shard=shard, shards=shards, progress=report,
                                 **options)
    result.update(shard=shard, store=out, worker=address, host=socket.gethostname(),
                  seconds=time.time() - start)
    return result


def store_objects(store: str) -> int:
    """The object count of a store's index.json (without reading its arrays)."""
    with open(os.path.join(store, "index.json")) as f:
        return len(json.load(f)["objects"])


class ShardsFailed(RuntimeError):
    """Some shards could not be observed; the message names them."""


def observe(cluster: Cluster, spec: DatasetSpec, shards: int, out: str, *, retries: int = 1,
            keep_shards: bool = False,
            progress: Optional[Callable[[int, int, int], None]] = None) -> dict:
    """Maps the shards over the cluster's workers and merges them into the store `out`.

    A worker that dies mid-shard is replaced (the nanny restarts it) and the scheduler gives the
    shard to a worker again (up to distributed's allowed-failures); a shard whose task raises is
    tried `retries` more times. Any shard that still fails is reported by name with its error and
    worker, and nothing is merged (ShardsFailed). The shards are written under `out`.shards/
    (removed after the merge unless keep_shards)."""
    import distributed

    if shards < 1:
        raise ValueError(f"shards: {shards}: expected at least 1")
    parts = os.path.join(f"{os.path.normpath(out)}.shards", uuid.uuid4().hex[:12])
    os.makedirs(parts)
    log(f"observing {shards} shard(s) of {spec.root} on {cluster.description} "
        f"({len(cluster.workers())} workers); shards in {parts}")
    start = time.time()
    futures = {}
    for k in range(shards):
        key = f"observe-{shard_name(k, shards)}-{os.path.basename(parts)}"
        futures[cluster.client.submit(observe_shard_task, spec, k, shards, parts, progress,
                                      key=key, retries=retries, pure=False)] = k
    results: dict[int, dict] = {}
    failed: dict[int, str] = {}
    for future in distributed.as_completed(futures):
        k = futures[future]
        name = f"shard {k}/{shards}"
        attempts = attempts_of(parts, k, shards)
        try:
            result = future.result()
        except distributed.KilledWorker as e:
            lost = ", ".join(a["worker"] for a in attempts) or "unknown"
            failed[k] = f"its workers died {len(attempts)} time(s) ({lost}): {e}"
            log(f"{name}: FAILED: {failed[k]}")
            continue
        except Exception as e:  # the library's error, named with the shard and worker
            where = attempts[-1]["worker"] if attempts else "unknown worker"
            failed[k] = f"{type(e).__name__} on {where}: {e}"
            log(f"{name}: FAILED: {failed[k]}")
            continue
        result["attempts"] = len(attempts)
        results[k] = result
        lost = [a["worker"] for a in attempts[:-1]]
        retried = f"; {len(lost)} earlier attempt(s) lost (on {', '.join(lost)})" if lost else ""
        log(f"{name}: {result['objects']} objects of {result['frames']} frames in "
            f"{result['seconds']:.1f} s on {result['worker']} ({result['host']}){retried}")
    if failed:
        names = ", ".join(f"shard {k}/{shards}" for k in sorted(failed))
        raise ShardsFailed(f"{len(failed)} of {shards} shard(s) failed ({names}); nothing was "
                           f"merged; the finished shards are in {parts}:\n" +
                           "\n".join(f"  shard {k}/{shards}: {failed[k]}" for k in sorted(failed)))
    observe_s = time.time() - start
    # Only the stores the finished tasks wrote, each checked whole against its task's count.
    stores = []
    for k in range(shards):
        store = results[k]["store"]
        found = store_objects(store) if os.path.isfile(os.path.join(store, "index.json")) else -1
        if found != results[k]["objects"]:
            raise ShardsFailed(f"shard {k}/{shards}: {store} holds {found} objects, its task "
                               f"reported {results[k]['objects']}: not merged")
        stores.append(store)
    merge_start = time.time()
    objects = _core.merge_observation_stores(stores, out)
    merge_s = time.time() - merge_start
    if not keep_shards:
        shutil.rmtree(parts, ignore_errors=True)
        try:
            os.rmdir(os.path.dirname(parts))
        except OSError:
            pass  # another run's shards are there too
    log(f"merged {shards} shard(s): {objects} objects in {out} (observe {observe_s:.1f} s, "
        f"merge {merge_s:.1f} s)")
    return {"objects": objects, "shards": results, "observe_s": observe_s, "merge_s": merge_s,
            "parts": parts}


# -------------------------------------------------------------------------------------- train


def local_xgboost_fit(X, y, X_fold, y_fold, params, rounds, early_stopping_rounds):
    """A fit_gbdt for train_on_observations that boosts in this process through XGBoost's Python
    API (xgboost.train): the library's own fit, for checking the seam (same trees bit for bit)."""
    import xgboost

    train = xgboost.DMatrix(X, label=y, missing=np.nan)
    evals = [(xgboost.DMatrix(X_fold, label=y_fold, missing=np.nan), "fold")] \
        if X_fold is not None else []
    booster = xgboost.train(dict(params), train, num_boost_round=rounds, evals=evals,
                            early_stopping_rounds=early_stopping_rounds or None,
                            verbose_eval=False)
    return _fitted(booster, X, rounds, early_stopping_rounds)


def _fitted(booster, X, rounds: int, early_stopping_rounds: int):
    import xgboost

    trees = booster.best_iteration + 1 if early_stopping_rounds else rounds
    check = xgboost.DMatrix(X[:64], missing=np.nan)
    predictions = booster.predict(check, iteration_range=(0, trees))
    return bytes(booster.save_raw("json")), trees, np.asarray(predictions, dtype=np.float64)


class DaskFit:
    """A fit_gbdt that boosts with xgboost.dask.train on the cluster: the rows are cut into one
    partition per worker, the held-out fold too, and the booster's JSON comes back."""

    def __init__(self, cluster: Cluster):
        self.cluster = cluster
        self.fits = 0
        self.seconds = 0.0

    def _matrix(self, X: np.ndarray, y: np.ndarray):
        import dask.array as da
        import xgboost.dask

        parts = max(1, min(len(self.cluster.workers()), len(X)))
        rows = math.ceil(len(X) / parts)
        dX = da.from_array(X, chunks=(rows, X.shape[1]))
        dy = da.from_array(y, chunks=(rows,))
        dX, dy = self.cluster.client.persist([dX, dy])
        return xgboost.dask.DaskDMatrix(self.cluster.client, dX, dy, missing=np.nan)

    def __call__(self, X, y, X_fold, y_fold, params, rounds, early_stopping_rounds):
        import xgboost.dask

        start = time.time()
        params = dict(params)
        params.pop("nthread", None)  # each worker boosts with its own threads
        train = self._matrix(X, y)
        evals = [(self._matrix(X_fold, y_fold), "fold")] if X_fold is not None else None
        out = xgboost.dask.train(self.cluster.client, params, train, num_boost_round=rounds,
                                 evals=evals, early_stopping_rounds=early_stopping_rounds or None,
                                 verbose_eval=False)
        fitted = _fitted(out["booster"], X, rounds, early_stopping_rounds)
        self.fits += 1
        self.seconds += time.time() - start
        return fitted


def learners_of(config: dict) -> list[tuple[str, str]]:
    """(learner kind, what it learns) of every learner a detector of `config` trains."""
    found = [(config["regression"]["learner"]["kind"], "box targets")]
    if config["cluster"]["rule"] == "learned":
        found.append((config["scorer"]["learner"]["kind"], "cluster scorer and confidence"))
    if config["axis_choice"]["min_points"] > 0:
        found.append((config["axis_choice"]["learner"]["kind"], "axis check"))
        found.append((config["regression"]["learner"]["kind"], "axis check's held-out axes"))
    if config["front_choice"]["min_points"] > 0:
        found.append((config["front_choice"]["learner"]["kind"], "front check"))
    return found


def train(cluster: Optional[Cluster], observations: Sequence[str], out: str, *,
          settings: Sequence[str] = (), threads: int = 0,
          fit_gbdt: Optional[Callable] = None) -> dict:
    """Trains on the stores: the library's training, with its boosted-tree fits on the cluster
    (cluster None: in this process, exactly `frustum3d train --observations`)."""
    with open(os.path.join(observations[0], "index.json")) as f:
        config = _core._store_training_config(json.load(f)["config"], list(settings))
    where = "this process" if cluster is None else cluster.description
    for kind, what in learners_of(config):
        if kind == "gbdt":
            log(f"{what}: boosted trees (gbdt), boosted by "
                f"{'XGBoost in ' + where if cluster is None else 'xgboost.dask on ' + where}")
        else:
            log(f"{what}: {kind}, trained on this machine ({kind} does not distribute)")
    if fit_gbdt is None and cluster is not None:
        fit_gbdt = DaskFit(cluster)
    start = time.time()
    result = _core.train_on_observations(list(observations), out, settings=list(settings),
                                         threads=threads, fit_gbdt=fit_gbdt)
    result["wall_s"] = time.time() - start
    for name, objects in result["skipped"].items():
        log(f"skipped class {name}: {objects} training objects with points (fewer than "
            f"min_class_objects {result['config']['min_class_objects']}); its proposals get "
            f"no box")
    boosted = f", {result['external_fits']} boosted-tree fits on {where}" \
        if fit_gbdt is not None else ""
    log(f"trained on {result['objects']} objects in {result['seconds']:.1f} s (features "
        f"{result['features_s']:.1f} s, learners {result['regression_s']:.1f} s{boosted}); "
        f"wrote {out}")
    return result


# ------------------------------------------------------------------------------ command line


def _classes(text: str) -> list[str]:
    return [c for c in text.split(",") if c]


def _add_scheduler(p: argparse.ArgumentParser, allow_none: bool = False) -> None:
    p.add_argument("--scheduler", required=True, metavar="ADDRESS|local:N" +
                   ("|none" if allow_none else ""),
                   help="a Dask scheduler (tcp://host:8786, or a scheduler file *.json), or "
                        "local:N for N worker processes on this machine" +
                        ("; none: boost in this process (= frustum3d train --observations)"
                         if allow_none else ""))
    p.add_argument("--threads-per-worker", type=int, default=0, metavar="T",
                   help="local:N: threads of each worker (default: the cores shared out)")


def _step4_settings(args: argparse.Namespace) -> list[str]:
    """The learner options as the CLI's --set assignments (the same fields of the config)."""
    settings = []
    named = [("learner", "regression/learner/kind"), ("scorer_learner", "scorer/learner/kind"),
             ("C", "regression/learner/svr/C"), ("epsilon", "regression/learner/svr/epsilon"),
             ("gamma", "regression/learner/svr/gamma"),
             ("gbdt_rounds", "regression/learner/gbdt/max_rounds"),
             ("gbdt_depth", "regression/learner/gbdt/max_depth"),
             ("gbdt_eta", "regression/learner/gbdt/learning_rate"),
             ("yaw", "regression/yaw"), ("min_class_objects", "min_class_objects"),
             ("box_fit", "box_fit/min_share"), ("box_fit_margin", "box_fit/margin"),
             ("axis_check_points", "axis_choice/min_points"),
             ("axis_check_criterion", "axis_choice/lshape/criterion"),
             ("projection_fit_points", "projection_fit/max_points")]
    for attribute, path in named:
        value = getattr(args, attribute, None)
        if value is not None:
            settings.append(f"{path}={value}")
    if getattr(args, "grid_search", False):
        settings.append("regression/learner/grid_search=true")
    return settings + list(args.set or [])


def _add_learner_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("learner options (train --observations' options of the CLI)")
    g.add_argument("--learner", choices=["svr", "gbdt", "mean"],
                   help="learner of every box target (default: the store's, svr)")
    g.add_argument("--scorer-learner", choices=["svr", "gbdt", "mean"],
                   help="learner of the cluster scorer (default: gbdt)")
    g.add_argument("--C", type=float, help="SVR penalty")
    g.add_argument("--epsilon", type=float, help="SVR tube half-width")
    g.add_argument("--gamma", type=float, help="RBF gamma (0 = 'scale')")
    g.add_argument("--grid-search", action="store_true",
                   help="SVR: choose C, epsilon, gamma per target by 5-fold CV")
    g.add_argument("--gbdt-rounds", type=int, help="GBDT: boosting rounds at most")
    g.add_argument("--gbdt-depth", type=int, help="GBDT: tree depth")
    g.add_argument("--gbdt-eta", type=float, help="GBDT: learning rate")
    g.add_argument("--yaw", choices=["raw", "sin-cos", "axis"], help="yaw encoding")
    g.add_argument("--min-class-objects", type=int,
                   help="per-class models: a class with fewer training objects is skipped")
    g.add_argument("--box-fit", type=float, help="share of the cluster the box must hold")
    g.add_argument("--box-fit-margin", type=float, help="growth of the box for --box-fit [m]")
    g.add_argument("--axis-check-points", type=int, help="the axis check's smallest cluster")
    g.add_argument("--axis-check-criterion", choices=["area", "closeness", "variance"],
                   help="the axis check's rectangle fit criterion")
    g.add_argument("--projection-fit-points", type=int,
                   help="the 2D-3D box constraint's largest cluster")
    g.add_argument("--set", action="append", metavar="PATH=VALUE",
                   help="a step-4 setting by its path in the model file's config, as the CLI's "
                        "--set (regression/..., scorer/learner/..., box_fit/..., "
                        "min_class_objects=N); repeatable")


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python3 -m frustum3d.distributed",
        description="frustum3d on a Dask cluster: observe scene shards on the workers and merge "
                    "them into one observation store; train the boosted-tree learners with "
                    "xgboost.dask (docs/DISTRIBUTED.md).")
    sub = parser.add_subparsers(dest="command", required=True)

    o = sub.add_parser("observe", help="observe S scene shards on the workers, merge them",
                       description="frustum3d observe --shard K/S for every K on the cluster's "
                                   "workers (through the library, not a subprocess), merged into "
                                   "one store equal to frustum3d observe's.")
    _add_scheduler(o)
    o.add_argument("--shards", type=int, required=True, metavar="S",
                   help="scene shards (scene i by sorted name is in shard i mod S)")
    o.add_argument("--out", required=True, metavar="DIR", help="the merged store to write")
    o.add_argument("--retries", type=int, default=1,
                   help="more tries of a shard whose task raised (default 1); a lost worker's "
                        "shard is always given to another")
    o.add_argument("--keep-shards", action="store_true",
                   help="keep the shards' stores (DIR.shards/RUN/) after the merge")
    d = o.add_argument_group("dataset options (as frustum3d observe's)")
    d.add_argument("--dataset", required=True, choices=["kitti", "nuscenes"])
    d.add_argument("--dataroot", required=True)
    d.add_argument("--version", default="v1.0-mini")
    d.add_argument("--split", default="")
    d.add_argument("--scenes", type=_classes, default=[], help="scene names, comma separated")
    d.add_argument("--time-part", default="", choices=["", "train", "test", "val-train",
                                                        "val-test"])
    d.add_argument("--classes", type=_classes, default=["car"], help="e.g. car,pedestrian")
    d.add_argument("--min-visibility", type=int, default=0)
    d.add_argument("--min-lidar-points", type=int, default=0)
    d.add_argument("--max-distance", type=float, default=None)
    d.add_argument("--min-depth", type=float, default=None)
    d.add_argument("--near-plane", type=float, default=None)
    d.add_argument("--all-cameras", action="store_true")
    d.add_argument("--paper-filters", action="store_true")
    d.add_argument("--threads", type=int, default=0,
                   help="library threads per shard (0 = the worker's threads)")
    m = o.add_argument_group("detector options (steps 1-3; the rest by --set)")
    m.add_argument("--paper", action="store_true", help="the paper's method exactly")
    m.add_argument("--shared-model", action="store_true",
                   help="one model for every class (the paper) instead of one per class")
    m.add_argument("--no-class-settings", action="store_true",
                   help="per-class models: every class with the same segmentation settings")
    m.add_argument("--min-class-objects", type=int, default=None)
    m.add_argument("--set", action="append", metavar="PATH=VALUE",
                   help="any detector setting by its path in the model file's config, as the "
                        "CLI's --set (e.g. dbscan/eps=1.5, regression/learner/kind=gbdt)")

    t = sub.add_parser("train", help="train on stores, boosting on the workers",
                       description="frustum3d train --observations, with every boosted-tree fit "
                                   "boosted by xgboost.dask on the cluster; SVR learners train "
                                   "on this machine.")
    _add_scheduler(t, allow_none=True)
    t.add_argument("--observations", nargs="+", required=True, metavar="DIR",
                   help="observation stores (shards merge)")
    t.add_argument("--out", required=True, metavar="MODEL", help="the model file to write")
    t.add_argument("--threads", type=int, default=0,
                   help="this machine's training threads (0 = all cores)")
    _add_learner_options(t)

    g = sub.add_parser("merge", help="merge shard stores into one (no cluster)",
                       description="Merge observation stores (e.g. a Slurm array's shards) into "
                                   "one, in dataset order.")
    g.add_argument("--out", required=True, metavar="DIR")
    g.add_argument("stores", nargs="+", metavar="SHARD")
    return parser


def _observe_spec(args: argparse.Namespace) -> DatasetSpec:
    open_options = {"version": args.version, "split": args.split, "scenes": args.scenes,
                    "time_part": args.time_part, "classes": args.classes,
                    "min_visibility": args.min_visibility,
                    "min_lidar_points": args.min_lidar_points, "max_distance": args.max_distance}
    observe_options: dict[str, Any] = {
        "classes": args.classes, "paper": args.paper, "shared_model": args.shared_model,
        "class_settings": not args.no_class_settings, "settings": list(args.set or []),
        "paper_filters": args.paper_filters, "all_cameras": args.all_cameras,
        "min_depth": args.min_depth, "near_plane": args.near_plane}
    if args.min_class_objects is not None:
        observe_options["min_class_objects"] = args.min_class_objects
    if args.threads:
        observe_options["threads"] = args.threads
    return DatasetSpec(args.dataset, args.dataroot, open_options, observe_options)


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command == "merge":
            objects = _core.merge_observation_stores(args.stores, args.out)
            log(f"merged {len(args.stores)} store(s): {objects} objects in {args.out}")
            return 0
        if args.command == "train" and args.scheduler == "none":
            train(None, args.observations, args.out, settings=_step4_settings(args),
                  threads=args.threads)
            return 0
        cluster = connect(args.scheduler, args.threads_per_worker)
        try:
            if args.command == "observe":
                observe(cluster, _observe_spec(args), args.shards, args.out,
                        retries=args.retries, keep_shards=args.keep_shards)
            else:
                train(cluster, args.observations, args.out, settings=_step4_settings(args),
                      threads=args.threads)
        finally:
            cluster.close()
    except ShardsFailed as e:
        log(f"error: {e}")
        return 1
    except (RuntimeError, ValueError, OSError) as e:
        log(f"error: {e}")
        return 1
    return 0


if __name__ == "__main__":
    # The tasks sent to the workers must be frustum3d.distributed's (importable there), not
    # this __main__'s.
    from frustum3d.distributed import main as _main

    sys.exit(_main())
