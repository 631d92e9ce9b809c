"""Helpers of the frustum3d module's tests: the CLI of the same build, the shared data, and the
comparisons of the binding's answers with the CLI's files."""

import json
import os
import pathlib
import subprocess

import numpy as np

REPO = pathlib.Path(__file__).resolve().parents[2]
CLI = os.environ.get("FRUSTUM3D_CLI", str(REPO / "build" / "frustum3d"))
SHARED = pathlib.Path(os.environ.get("FRUSTUM3D_SHARED_DIR", REPO.parent / "shared"))
KITTI = SHARED / "data" / "kitti"
PANDASET = SHARED / "data" / "nuscenes-pandaset"


def cli(*args, check=True):
    """Runs `frustum3d ARGS`; returns the completed process (stdout, stderr as text)."""
    result = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True)
    if check and result.returncode != 0:
        raise AssertionError(f"frustum3d {' '.join(map(str, args))} failed:\n{result.stderr}")
    return result


def cli_error(*args):
    """The message of a failing CLI command (`frustum3d: error: MESSAGE`)."""
    result = cli(*args, check=False)
    assert result.returncode == 1, result.stdout + result.stderr
    prefix = "frustum3d: error: "
    line = next(l for l in result.stderr.splitlines() if l.startswith(prefix))
    return line[len(prefix):]


def load_json(path):
    with open(path) as f:
        return json.load(f)


def model_without_timing(path):
    """A model file's JSON without the training's wall time (the one field two runs differ in)."""
    model = load_json(path)
    model["training"].pop("seconds")
    return model


def box_of(record):
    """A box of METRICS.objects.json as [x, y, z, dx, dy, dz, yaw] (dx = l along the heading)."""
    return np.array([record[k] for k in ("x", "y", "z", "l", "w", "h", "yaw")])


def detect_frame(detector, frame, **options):
    """The binding's boxes for a frame's ground-truth proposals, with the proposals."""
    p = frame.gt_proposals()
    out = detector.detect(frame.points, frame.cameras, p["boxes2d"], p["camera_ids"],
                          p["scores"], p["classes"], T_ego_lidar=frame.T_ego_lidar, **options)
    return p, out


def compare_with_eval(detector, dataset, objects_json):
    """Runs the binding on every frame's ground-truth proposals and compares each object that
    `frustum3d eval` evaluated (METRICS.objects.json) with the binding's answer. Returns the
    number of objects compared and the largest absolute difference of box fields and scores."""
    objects = {(o["sample_token"], o["annotation_token"]): o
               for o in load_json(objects_json)["objects"]}
    compared, largest = 0, 0.0
    for frame in dataset:
        p, out = detect_frame(detector, frame)
        for i, token in enumerate(p["annotation_tokens"]):
            record = objects.get((frame.token, token))
            if record is None:
                continue  # eval leaves out objects without LiDAR points and of unserved classes
            assert out["served"][i]
            assert record["fallback"] == bool(out["fallback"][i])
            assert record["empty"] == bool(out["empty"][i])
            assert record["frustum_points"] == out["frustum_points"][i]
            assert record["cluster_points"] == out["cluster_points"][i]
            difference = np.abs(box_of(record["predicted"]) - out["boxes_3d"][i])
            difference[6] = abs(np.angle(np.exp(1j * difference[6])))  # wrapped yaw
            largest = max(largest, float(difference.max()), abs(record["score"] - out["scores"][i]))
            compared += 1
    assert compared == len(objects), f"{compared} of {len(objects)} eval objects found"
    return compared, largest


def metrics_without_timing(metrics):
    """An eval metrics dict without its wall times."""
    return {k: v for k, v in metrics.items() if not k.startswith("timing_ms")}


def points_in_boxes(points, boxes):
    """Points inside each box [x, y, z, dx, dy, dz, yaw] (dx along the heading), in numpy."""
    counts = []
    for x, y, z, dx, dy, dz, yaw in boxes:
        d = points[:, :3].astype(np.float64) - (x, y, z)
        c, s = np.cos(yaw), np.sin(yaw)
        along, across = c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]
        inside = ((np.abs(along) <= dx / 2) & (np.abs(across) <= dy / 2)
                  & (np.abs(d[:, 2]) <= dz / 2))
        counts.append(int(inside.sum()))
    return np.array(counts)
