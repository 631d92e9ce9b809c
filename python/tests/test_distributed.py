"""frustum3d.distributed on a Dask LocalCluster of 2 worker processes, on a synthetic dataset
(`frustum3d synth`, 4 scenes x 3 samples): 4 scene shards observed with one worker killed
mid-shard merge into `frustum3d observe`'s store array by array; a bad shard is named and nothing
is merged; the library's training with its boosted-tree fits handed to Python gives the CLI's model
bit for bit; trained through xgboost.dask it scores as `train --learner gbdt`. Also the package's
layout (frustum3d._core, the command line, cmake --install). Skipped when Dask or XGBoost's
Python package is not installed."""

import json
import os
import pathlib
import re
import subprocess
import sys

import cloudpickle
import pytest

import f3d_distributed
import frustum3d
from f3d_distributed import FailShard, KillOnce, assert_same_store, requires_dask
from f3d_testing import CLI, cli, load_json, model_without_timing

pytestmark = requires_dask

SYNTH = ("--dataset", "nuscenes", "--version", "v1.0-synth")
CLASSES = "car,pedestrian"
# The injected faults run on the workers: sent by value, whatever their sys.path.
cloudpickle.register_pickle_by_value(f3d_distributed)


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("distributed")


@pytest.fixture(scope="module")
def synth_root(work):
    root = work / "synth"
    cli("synth", "--out", root, "--scenes", 4, "--samples-per-scene", 3, "--seed", 1,
        "--no-images")
    return root


@pytest.fixture(scope="module")
def cli_store(work, synth_root):
    store = work / "cli_store"
    cli("observe", *SYNTH, "--dataroot", synth_root, "--classes", CLASSES, "--out", store)
    return store


@pytest.fixture(scope="module")
def cluster():
    from frustum3d import distributed

    c = distributed.connect("local:2", threads_per_worker=1)
    yield c
    c.close()


def spec_of(synth_root):
    from frustum3d.distributed import DatasetSpec

    classes = CLASSES.split(",")
    return DatasetSpec("nuscenes", str(synth_root), {"version": "v1.0-synth", "classes": classes},
                       {"classes": classes})


@pytest.fixture(scope="module")
def dask_store(work, synth_root, cluster):
    """4 shards on 2 workers; the worker observing shard 1 dies after its first frame."""
    from frustum3d import distributed

    marker = work / "killed"
    out = work / "dask_store"
    result = distributed.observe(cluster, spec_of(synth_root), 4, str(out),
                                 progress=KillOnce(1, marker))
    return out, result, marker


def test_package_layout():
    assert frustum3d._core.__name__ == "frustum3d._core"
    assert pathlib.Path(frustum3d.__file__).name == "__init__.py"
    assert frustum3d.Detector is frustum3d._core.Detector
    assert frustum3d.__version__ == frustum3d._core.__version__
    assert callable(frustum3d._points_in_place)
    out = subprocess.run([sys.executable, "-m", "frustum3d.distributed", "--help"],
                         capture_output=True, text=True, check=True).stdout
    assert "observe" in out and "train" in out and "merge" in out


def test_installed_package_imports(tmp_path):
    build = pathlib.Path(CLI).resolve().parent
    if not (build / "cmake_install.cmake").is_file():
        pytest.skip(f"{build} is not a build tree (FRUSTUM3D_CLI={CLI})")
    prefix = tmp_path / "prefix"
    folder = f"lib/python{sys.version_info.major}.{sys.version_info.minor}/site-packages"
    subprocess.run(["cmake", "--install", str(build), "--component", "python", "--prefix",
                    str(prefix)], check=True, capture_output=True)
    site = prefix / folder
    assert (site / "frustum3d" / "distributed.py").is_file()
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(site)
    out = subprocess.run([sys.executable, "-c", "import frustum3d, frustum3d.distributed; "
                          "print(frustum3d.__file__, frustum3d.Detector)"], env=env, cwd=tmp_path,
                         capture_output=True, text=True, check=True).stdout
    assert str(site) in out


def test_a_killed_worker_is_replaced_and_the_merged_store_is_observes(work, cli_store,
                                                                      dask_store, capfd):
    out, result, marker = dask_store
    # The worker died mid-shard (inside the library's observation of the shard's frames, before
    # its store was written), and its shard was observed again: 2 attempts, the first lost.
    assert marker.is_file(), "the fault was never injected"
    done, total = map(int, re.search(r"at frame (\d+) of (\d+)", marker.read_text()).groups())
    assert 1 <= done < total
    assert result["shards"][1]["attempts"] == 2
    assert all(result["shards"][k]["attempts"] == 1 for k in (0, 2, 3))
    assert sum(s["objects"] for s in result["shards"].values()) == result["objects"] > 0
    # Every array and the index equal the unsharded CLI's.
    arrays = assert_same_store(out, cli_store)
    assert "raw_features.npy" in arrays and "cues.npy" in arrays
    # No shard (whole or partial) is left beside the store.
    assert not pathlib.Path(result["parts"]).exists()
    assert not pathlib.Path(f"{out}.shards").exists()


def test_a_bad_shard_is_named_and_nothing_is_merged(work, synth_root, cluster):
    from frustum3d import distributed

    out = work / "bad_store"
    with pytest.raises(distributed.ShardsFailed) as failure:
        distributed.observe(cluster, spec_of(synth_root), 4, str(out), retries=0,
                            progress=FailShard(2))
    message = str(failure.value)
    assert "shard 2/4" in message and "injected failure" in message and "nothing was merged" \
        in message
    assert "shard 0/4" not in message.split("\n", 1)[1]
    assert not out.exists()


def test_the_library_trains_with_external_fits(work, cli_store):
    """The seam: train_on_observations with every boosted-tree fit handed to Python (XGBoost's
    Python API in this process) writes the CLI's model file, so the rows, folds and parameters
    each fit gets are the library's."""
    from frustum3d import distributed

    expected = work / "cli_gbdt_model.json"
    cli("train", "--observations", cli_store, "--learner", "gbdt", "--out", expected)
    model = work / "seam_model.json"
    result = distributed.train(None, [str(cli_store)], str(model),
                               settings=["regression/learner/kind=gbdt"],
                               fit_gbdt=distributed.local_xgboost_fit)
    assert result["external_fits"] > 10
    assert model_without_timing(model) == model_without_timing(expected)
    # Without a hook: the library's own fit, the same model.
    plain = work / "plain_model.json"
    distributed.train(None, [str(cli_store)], str(plain), settings=["regression/learner/kind=gbdt"])
    assert model_without_timing(plain) == model_without_timing(expected)


def iou_of(work, synth_root, model, name):
    metrics = work / f"{name}.metrics.json"
    cli("eval", *SYNTH, "--dataroot", synth_root, "--classes", "car", "--model", model,
        "--out", metrics)
    return load_json(metrics)["iou3d_mean"]


def test_training_on_dask(work, synth_root, cli_store, dask_store, cluster, capfd):
    from frustum3d import distributed

    out, _, _ = dask_store
    model = work / "dask_model.json"
    result = distributed.train(cluster, [str(out)], str(model),
                               settings=["regression/learner/kind=gbdt"])
    assert result["external_fits"] > 10
    log = capfd.readouterr().err
    assert "xgboost.dask on a local cluster of 2 workers" in log
    expected = work / "cli_gbdt_model.json"
    if not expected.is_file():
        cli("train", "--observations", cli_store, "--learner", "gbdt", "--out", expected)
    dask_iou = iou_of(work, synth_root, model, "dask")
    cli_iou = iou_of(work, synth_root, expected, "cli")
    print(f"synthetic, in-sample IoU: dask {dask_iou:.4f}, train --learner gbdt {cli_iou:.4f}")
    # A smoke check on 470 objects (in-sample); the 0.01 is PandaSet's test split
    # (test_distributed_pandaset.py).
    assert abs(dask_iou - cli_iou) <= 0.06
    # With the default SVR box learners the command says that they train here.
    svr_model = work / "dask_svr_model.json"
    distributed.train(cluster, [str(out)], str(svr_model))
    log = capfd.readouterr().err
    assert "box targets: svr, trained on this machine (svr does not distribute)" in log
    assert "cluster scorer and confidence: boosted trees (gbdt), boosted by xgboost.dask" in log


def test_the_command_line(work, synth_root, cli_store):
    env = dict(os.environ)
    out = work / "cmd_store"
    run = subprocess.run([sys.executable, "-m", "frustum3d.distributed", "observe",
                          "--scheduler", "local:2", "--threads-per-worker", "1", "--shards", "3",
                          *SYNTH, "--dataroot", str(synth_root), "--classes", CLASSES,
                          "--out", str(out)], capture_output=True, text=True, env=env)
    assert run.returncode == 0, run.stderr
    assert "shard 2/3:" in run.stderr and "merged 3 shard(s)" in run.stderr
    assert_same_store(out, cli_store)
    merged = work / "cmd_merged"
    shards = []
    for k in range(2):
        shard = work / f"cli_shard_{k}"
        cli("observe", *SYNTH, "--dataroot", synth_root, "--classes", CLASSES, "--shard",
            f"{k}/2", "--out", shard)
        shards.append(str(shard))
    run = subprocess.run([sys.executable, "-m", "frustum3d.distributed", "merge", "--out",
                          str(merged), *shards], capture_output=True, text=True, env=env)
    assert run.returncode == 0, run.stderr
    index = json.loads((merged / "index.json").read_text())
    assert index["shards"] == 1 if "shards" in index else True
    assert_same_store(merged, cli_store)
    bad = subprocess.run([sys.executable, "-m", "frustum3d.distributed", "observe",
                          "--scheduler", "local:0", "--shards", "2", *SYNTH, "--dataroot",
                          str(synth_root), "--out", str(work / "never")],
                         capture_output=True, text=True, env=env)
    assert bad.returncode != 0 and "local:N with N >= 1" in bad.stderr
