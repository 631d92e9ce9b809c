"""frustum3d.distributed on PandaSet (../shared), the issue's check: the time split's training
part observed on a LocalCluster of 2 workers in 4 shards merges into `frustum3d observe`'s store
array by array, and a model trained on it through xgboost.dask (--learner gbdt) scores within 0.01
mean 3D IoU of `frustum3d train --learner gbdt` on the test part. PandaSet has one scene, so shard
0 holds every object and shards 1-3 are empty stores (which merge too). Skipped when
../shared/data/nuscenes-pandaset, Dask or XGBoost's Python package is absent."""

import pytest

from f3d_distributed import assert_same_store, requires_dask
from f3d_testing import PANDASET, cli, load_json

pytestmark = [requires_dask,
              pytest.mark.skipif(not (PANDASET / "v1.0-pandaset").is_dir(),
                                 reason=f"no PandaSet at {PANDASET} (../shared is absent)")]

DATA = ("--dataset", "nuscenes", "--dataroot", PANDASET, "--version", "v1.0-pandaset")


def test_pandaset_on_two_workers(tmp_path):
    from frustum3d import distributed

    cli_store = tmp_path / "cli_store"
    cli("observe", *DATA, "--time-part", "train", "--out", cli_store)
    cluster = distributed.connect("local:2", threads_per_worker=1)
    try:
        spec = distributed.DatasetSpec("nuscenes", str(PANDASET),
                                       {"version": "v1.0-pandaset", "time_part": "train",
                                        "classes": ["car"]}, {"classes": ["car"]})
        store = tmp_path / "dask_store"
        result = distributed.observe(cluster, spec, 4, str(store))
        assert [result["shards"][k]["objects"] > 0 for k in range(4)] == [True] + [False] * 3
        assert_same_store(store, cli_store)
        model = tmp_path / "dask_model.json"
        distributed.train(cluster, [str(store)], str(model), settings=["regression/learner/kind=gbdt"])
    finally:
        cluster.close()
    reference = tmp_path / "cli_model.json"
    cli("train", *DATA, "--time-part", "train", "--learner", "gbdt", "--out", reference)
    scores = {}
    for name, path in (("dask", model), ("cli", reference)):
        metrics = tmp_path / f"{name}.json"
        cli("eval", *DATA, "--time-part", "test", "--model", path, "--out", metrics)
        scores[name] = load_json(metrics)["iou3d_mean"]
    print(f"PandaSet time split, test IoU: dask {scores['dask']:.4f}, "
          f"train --learner gbdt {scores['cli']:.4f}")
    assert abs(scores["dask"] - scores["cli"]) <= 0.01
