"""The frustum3d module on the real KITTI frames of ../shared: the model `frustum3d train` writes,
the boxes of `frustum3d eval`, and the summary of `frustum3d evaluate --format kitti`. Skipped
when ../shared/data/kitti is absent."""

import pytest

import frustum3d
from f3d_testing import (KITTI, cli, compare_with_eval, load_json, metrics_without_timing,
                         model_without_timing)

pytestmark = pytest.mark.skipif(not (KITTI / "training").is_dir(),
                                reason=f"no KITTI frames at {KITTI} (../shared is absent)")

DATA = ("--dataset", "kitti", "--dataroot", KITTI)
# KITTI's 12 frames hold 37 cars, 23 pedestrians and 13 cyclists with points: a per-class model
# of all three needs a lower minimum than the default 30.
CLASSES = "car,pedestrian,bicycle"


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("kitti")


@pytest.fixture(scope="module")
def cli_model(work):
    path = work / "model.json"
    cli("train", *DATA, "--classes", CLASSES, "--min-class-objects", 5, "--out", path)
    return path


def test_training_gives_the_cli_model(work, cli_model):
    dataset = frustum3d.open_dataset("kitti", KITTI)
    detector = frustum3d.Detector.train(dataset, CLASSES.split(","),
                                        config={"min_class_objects": 5})
    assert detector.classes == CLASSES.split(",") and detector.skipped == {}
    detector.save(work / "binding_model.json")
    assert model_without_timing(work / "binding_model.json") == model_without_timing(cli_model)


@pytest.mark.parametrize("paper", [False, True])
def test_detect_gives_the_boxes_of_cli_eval(work, paper):
    # The default (per-class, learned cluster choice, object frame) and the paper's method (one
    # shared model, largest cluster, LiDAR frame, absolute centre).
    model = work / f"eval_model_{paper}.json"
    options = ("--paper", "--shared-model") if paper else ("--min-class-objects", 5)
    cli("train", *DATA, "--classes", CLASSES, *options, "--out", model)
    metrics = work / f"metrics_{paper}.json"
    cli("eval", *DATA, "--classes", CLASSES, "--model", model, "--out", metrics)
    detector = frustum3d.Detector.load(model)
    assert detector.per_class != paper
    dataset = frustum3d.open_dataset("kitti", KITTI, classes=CLASSES.split(","))
    compared, largest = compare_with_eval(detector, dataset, work / f"metrics_{paper}.objects.json")
    print(f"KITTI paper={paper}: {compared} objects, largest difference {largest:.3g}")
    assert compared == load_json(metrics)["instances"] > 60 and largest <= 1e-6
    ours = detector.evaluate(dataset)
    assert metrics_without_timing(ours) == metrics_without_timing(load_json(metrics))


def test_evaluate_kitti_gives_the_cli_summary(work, cli_model):
    results, summary = work / "results", work / "summary.json"
    cli("detect", *DATA, "--classes", CLASSES, "--model", cli_model, "--format", "kitti", "--out",
        results)
    cli("evaluate", *DATA, "--results", results, "--out", summary)
    ours = frustum3d.evaluate_kitti(KITTI, results)
    assert ours == load_json(summary)
    assert ours["frames"] == 12 and ours["R40"]["Car"]["3d"]["moderate"] is not None
    assert frustum3d.evaluate_kitti(frustum3d.open_dataset("kitti", KITTI), results) == ours
    with pytest.raises(frustum3d.DatasetError, match="no_such_folder"):
        frustum3d.evaluate_kitti(KITTI, work / "no_such_folder")
