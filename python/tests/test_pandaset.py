"""The frustum3d module on PandaSet in the nuScenes schema (../shared): per-class models with
skipped classes, the boxes of `frustum3d eval` (with the frames' LiDAR -> ego transform), the
summary of `frustum3d evaluate`, and the box layout against the annotated point counts. Skipped
when ../shared/data/nuscenes-pandaset is absent."""

import numpy as np
import pytest

import frustum3d
from f3d_testing import (PANDASET, cli, compare_with_eval, detect_frame, load_json,
                         model_without_timing, points_in_boxes)

pytestmark = pytest.mark.skipif(not (PANDASET / "v1.0-pandaset").is_dir(),
                                reason=f"no PandaSet at {PANDASET} (../shared is absent)")

# The time protocol's test part (5 samples, 402 objects) keeps the tests short; with these classes
# car and pedestrian train and construction_vehicle (20) and truck (13) are skipped.
DATA = ("--dataset", "nuscenes", "--dataroot", PANDASET, "--version", "v1.0-pandaset",
        "--time-part", "test")
CLASSES = ["car", "pedestrian", "construction_vehicle", "truck"]


def open_pandaset(**options):
    return frustum3d.open_dataset("nuscenes", PANDASET, version="v1.0-pandaset",
                                  time_part="test", **options)


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("pandaset")


@pytest.fixture(scope="module")
def cli_model(work):
    path = work / "model.json"
    cli("train", *DATA, "--classes", ",".join(CLASSES), "--out", path)
    return path


def test_training_gives_the_cli_model(work, cli_model):
    detector = frustum3d.Detector.train(open_pandaset(), CLASSES)
    assert detector.skipped == {"construction_vehicle": 20, "truck": 13}
    detector.save(work / "binding_model.json")
    assert model_without_timing(work / "binding_model.json") == model_without_timing(cli_model)


def test_detect_gives_the_boxes_of_cli_eval(work, cli_model):
    metrics = work / "metrics.json"
    cli("eval", *DATA, "--classes", ",".join(CLASSES), "--model", cli_model, "--out", metrics)
    detector = frustum3d.Detector.load(cli_model)
    dataset = open_pandaset(classes=CLASSES)
    compared, largest = compare_with_eval(detector, dataset, work / "metrics.objects.json")
    print(f"PandaSet: {compared} objects, largest difference {largest:.3g}")
    assert compared == load_json(metrics)["instances"] > 300 and largest <= 1e-6
    # The ray feature counts bearings from the ego's forward axis (PandaSet's LiDAR looks along
    # +y): without T_ego_lidar the boxes differ.
    frame = dataset[0]
    p, with_ego = detect_frame(detector, frame)
    without = detector.detect(frame.points, frame.cameras, p["boxes2d"], p["camera_ids"],
                              p["scores"], p["classes"])
    served = with_ego["served"]
    assert not served.all() and served.any()  # construction vehicles and trucks are skipped
    assert not np.allclose(without["boxes_3d"][served], with_ego["boxes_3d"][served])


def test_box_layout_matches_the_annotated_point_counts():
    # PandaSet's num_lidar_pts counts each box's points (from the world-frame points: boundary
    # points may fall either way here); counting them in numpy with dx along the heading checks the
    # layout of boxes_3d, and swapping dx and dy breaks the agreement.
    frame = open_pandaset()[0]
    boxes = frame.boxes
    annotated = boxes["num_lidar_pts"]

    def agreement(layout):
        counts = points_in_boxes(frame.points, layout)
        return np.mean(np.abs(counts - annotated) <= np.maximum(2, 0.05 * annotated))

    swapped = boxes["boxes_3d"][:, [0, 1, 2, 4, 3, 5, 6]]
    assert agreement(boxes["boxes_3d"]) >= 0.95 and agreement(swapped) < 0.5


def test_evaluate_nuscenes_gives_the_cli_summary(work, cli_model):
    submission, summary = work / "submission.json", work / "summary.json"
    cli("detect", *DATA, "--classes", ",".join(CLASSES), "--model", cli_model, "--out", submission)
    cli("evaluate", *DATA, "--results", submission, "--out", summary)
    ours = frustum3d.evaluate_nuscenes(PANDASET, submission, version="v1.0-pandaset",
                                       time_part="test")
    theirs = load_json(summary)
    ours.pop("eval_time")
    theirs.pop("eval_time")
    assert ours == theirs and ours["label_aps"]["car"]["2.0"] > 0.3
