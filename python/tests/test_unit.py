"""The frustum3d module on synthetic data (`frustum3d synth` and `frustum3d fixture` of the same
build, written to a temporary folder): the same models, boxes, metrics and scores as the CLI, the
array conventions, and clear exceptions for bad input."""

import threading

import numpy as np
import pytest

import frustum3d
from f3d_testing import (cli, cli_error, compare_with_eval, detect_frame, load_json,
                         metrics_without_timing, model_without_timing, points_in_boxes)

SYNTH = ("--dataset", "nuscenes", "--version", "v1.0-synth")
CLASSES = ["car", "bus", "pedestrian"]  # the 2 x 3 synthetic samples have 6 buses: skipped


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("unit")


@pytest.fixture(scope="module")
def synth_root(work):
    root = work / "synth"
    cli("synth", "--out", root, "--scenes", 2, "--samples-per-scene", 3, "--seed", 1, "--no-images")
    return root


@pytest.fixture(scope="module")
def dataset(synth_root):
    return frustum3d.open_dataset("nuscenes", synth_root, version="v1.0-synth", classes=CLASSES)


@pytest.fixture(scope="module")
def cli_model(work, synth_root):
    path = work / "cli_model.json"
    cli("train", *SYNTH, "--dataroot", synth_root, "--classes", ",".join(CLASSES), "--out", path)
    return path


@pytest.fixture(scope="module")
def detector(cli_model):
    return frustum3d.Detector.load(cli_model)


@pytest.fixture(scope="module")
def frame(dataset):
    return dataset[0]


def test_module_surface():
    assert frustum3d.__version__
    config = frustum3d.default_config()
    assert {"frustum", "dbscan", "features", "regression", "classes"} <= set(config)
    assert frustum3d.default_config(paper=True)["cluster"]["rule"] == "largest"
    assert issubclass(frustum3d.DatasetError, RuntimeError)
    assert issubclass(frustum3d.MissingFileError, FileNotFoundError)
    assert issubclass(frustum3d.MissingFileError, frustum3d.DatasetError)


def test_training_gives_the_cli_model(work, synth_root, cli_model):
    trained = frustum3d.Detector.train(
        frustum3d.open_dataset("nuscenes", str(synth_root), version="v1.0-synth"), CLASSES)
    assert trained.per_class and trained.classes == CLASSES
    assert trained.skipped == {"bus": 6}
    assert trained.serves("car") and not trained.serves("bus")
    trained.save(work / "binding_model.json")
    assert model_without_timing(work / "binding_model.json") == model_without_timing(cli_model)


def test_config_overlay_and_errors(dataset):
    shared = frustum3d.Detector.train(dataset, ["car"], shared_model=True,
                                      config={"dbscan": {"eps": 0.5}, "min_class_objects": 5})
    assert not shared.per_class and shared.config["dbscan"]["eps"] == 0.5
    with pytest.raises(ValueError, match="config: no field 'dbscan.epz'"):
        frustum3d.Detector.train(dataset, ["car"], config={"dbscan": {"epz": 0.5}})
    with pytest.raises(ValueError, match="classes="):
        frustum3d.Detector.train(dataset, config={"classes": ["car"]})
    with pytest.raises(ValueError, match="unknown option value 'biggest'"):
        frustum3d.Detector.train(dataset, ["car"], config={"cluster": {"rule": "biggest"}})


def test_named_options_are_the_clis(work, synth_root):
    table = {row["name"]: row for row in frustum3d.detector_options()}
    assert table["eps"]["path"] == "dbscan/eps" and table["eps"]["kind"] == "FLOAT:>0"
    assert table["cluster-rule"]["choices"] == ["largest", "nearest-to-axis", "learned"]
    assert table["grid-search"]["kind"] == "flag"
    assert table["features"]["default"] == ",".join(frustum3d.default_config()["features"]["blocks"])
    path = work / "cli_options_model.json"
    cli("train", *SYNTH, "--dataroot", synth_root, "--classes", "car", "--eps", "1.5",
        "--features", "grid,statistics", "--front-check-grow-all", "--out", path)
    unfiltered = frustum3d.open_dataset("nuscenes", str(synth_root), version="v1.0-synth")
    trained = frustum3d.Detector.train(unfiltered, ["car"], options={
        "eps": 1.5, "features": ["grid", "statistics"], "front-check-grow-all": True})
    assert trained.config["front_choice"]["scan_growth"]["truncated_only"] is False
    trained.save(work / "binding_options_model.json")
    assert model_without_timing(work / "binding_options_model.json") == model_without_timing(path)
    with pytest.raises(ValueError, match="--eps -1: expected more than 0"):
        frustum3d.Detector.train(unfiltered, ["car"], options={"eps": -1})
    with pytest.raises(ValueError, match="no detector option 'epz'"):
        frustum3d.Detector.train(unfiltered, ["car"], options={"epz": 1})
    with pytest.raises(ValueError, match="is a flag"):
        frustum3d.Detector.train(unfiltered, ["car"], options={"grid-search": 1})


def test_detect_gives_the_boxes_of_cli_eval(work, synth_root, cli_model, detector, dataset):
    metrics = work / "metrics.json"
    cli("eval", *SYNTH, "--dataroot", synth_root, "--classes", ",".join(CLASSES), "--model",
        cli_model, "--out", metrics)
    compared, largest = compare_with_eval(detector, dataset, work / "metrics.objects.json")
    print(f"synthetic: {compared} objects, largest difference {largest:.3g}")
    assert compared > 200 and largest <= 1e-9
    # evaluate() is eval's metrics JSON (the wall times aside).
    ours, objects = detector.evaluate(dataset, return_objects=True)
    assert metrics_without_timing(ours) == metrics_without_timing(load_json(metrics))
    assert len(objects) == compared


def test_frame_arrays_are_views(frame):
    points = frame.points
    assert points.dtype == np.float32 and points.shape[1] == 3 and len(points) > 1000
    assert points.base is frame and not points.flags.writeable
    assert frame.intensity.shape == (len(points),) and frame.intensity.base is frame
    with pytest.raises(ValueError):
        points[0, 0] = 1.0
    assert len(frame.cameras) == 6 and frame.cameras[0].K.shape == (3, 3)
    assert frame.T_ego_lidar.shape == (4, 4) and frame.T_global_lidar.shape == (4, 4)


def test_layouts_give_the_same_boxes(detector, frame):
    p, reference = detect_frame(detector, frame)
    n = len(frame.points)
    wide = np.zeros((n, 5), np.float32)
    wide[:, :3] = frame.points
    wide[:, 3] = frame.intensity
    layouts = {
        "copy": frame.points.copy(),
        "with intensity (N, 4)": np.ascontiguousarray(wide[:, :4]),
        "strided view of (N, 5)": wide[:, :3],
        "Fortran order": np.asfortranarray(frame.points),
        "reversed then re-reversed": frame.points[::-1][::-1],
    }
    for name, points in layouts.items():
        out = detector.detect(points, frame.cameras, p["boxes2d"], p["camera_ids"], p["scores"],
                              p["classes"], T_ego_lidar=frame.T_ego_lidar)
        for key in ("boxes_3d", "scores", "cluster_points"):
            np.testing.assert_array_equal(out[key], reference[key], err_msg=name)


def test_points_are_read_in_place_where_the_layout_allows(frame):
    n = len(frame.points)
    wide = np.zeros((n, 5), np.float32)
    in_place = {
        "frame points": frame.points,
        "C-contiguous (N, 3)": frame.points.copy(),
        "C-contiguous (N, 4)": np.zeros((n, 4), np.float32),
        "first 3 columns of (N, 5)": wide[:, :3],
        "every other row": wide[::2],
    }
    copied = {
        "Fortran order": np.asfortranarray(frame.points),
        "reversed rows": frame.points[::-1],
        "columns reversed": wide[:, 2::-1],
    }
    for name, points in in_place.items():
        assert frustum3d._points_in_place(points), name
    for name, points in copied.items():
        assert not frustum3d._points_in_place(points), name


def test_cameras_as_dicts_and_one_camera(detector, frame):
    p, reference = detect_frame(detector, frame)
    dicts = [{"K": c.K, "T_cam_lidar": c.T_cam_lidar, "width": c.width, "height": c.height}
             for c in frame.cameras]
    dicts[1] = {"K": dicts[1]["K"].tolist(), "T_cam_lidar": dicts[1]["T_cam_lidar"],
                "image_size": frame.cameras[1].image_size}
    out = detector.detect(frame.points, dicts, p["boxes2d"], p["camera_ids"], p["scores"],
                          p["classes"], T_ego_lidar=frame.T_ego_lidar)
    np.testing.assert_array_equal(out["boxes_3d"], reference["boxes_3d"])
    # One camera: camera_ids may be left out; scores default to 1, a class name may be shared.
    c = p["camera_ids"][0]
    mine = np.flatnonzero((p["camera_ids"] == c) & (np.array(p["classes"]) == "car"))
    cam = frustum3d.Camera(frame.cameras[c].K, frame.cameras[c].T_cam_lidar,
                           frame.cameras[c].width, frame.cameras[c].height, name="mine")
    out = detector.detect(frame.points, cam, p["boxes2d"][mine], classes="car",
                          T_ego_lidar=frame.T_ego_lidar)
    np.testing.assert_array_equal(out["boxes_3d"], reference["boxes_3d"][mine])
    empty = detector.detect(frame.points, cam, np.zeros((0, 4)), classes="car")
    assert empty["boxes_3d"].shape == (0, 7) and empty["scores"].shape == (0,)
    # The front check's evidence for the end it kept: never negative (it keeps the end of the
    # lesser estimated error), and 0 where it did not run.
    assert reference["front_margins"].shape == reference["scores"].shape
    assert np.isfinite(reference["front_margins"]).all()
    assert (reference["front_margins"] >= 0).all()
    assert len(reference["heading_sources"]) == len(reference["scores"])
    assert set(reference["heading_sources"]) <= {"learned", "shape-long", "shape-short", "prior", None}


def test_clusters_and_frustums(detector, frame):
    p, out = detect_frame(detector, frame, return_clusters=True)
    n = len(frame.points)
    for i, (cluster, frustum) in enumerate(zip(out["clusters"], out["frustums"])):
        assert cluster.dtype == np.int32 and len(cluster) == out["cluster_points"][i]
        assert len(frustum) == out["frustum_points"][i]
        assert np.isin(cluster, frustum).all() and (frustum < n).all()
        if not out["served"][i] or len(frustum) == 0:
            continue
        # The frustum's points project into the 2D box (the cameras' conventions).
        camera = frame.cameras[p["camera_ids"][i]]
        xyz1 = np.c_[frame.points[frustum].astype(np.float64), np.ones(len(frustum))]
        uvw = camera.K @ (camera.T_cam_lidar @ xyz1.T)[:3]
        u, v = uvw[0] / uvw[2], uvw[1] / uvw[2]
        x1, y1, x2, y2 = p["boxes2d"][i]
        slack = 1e-3
        assert (uvw[2] > 0).all()
        assert ((u >= x1 - slack) & (u <= x2 + slack) & (v >= y1 - slack) & (v <= y2 + slack)).all()


def test_skipped_class_gets_no_box(detector, dataset):
    for frame in dataset:
        p, out = detect_frame(detector, frame)
        buses = np.array(p["classes"]) == "bus"
        if buses.any():
            break
    assert buses.any()
    assert not out["served"][buses].any() and np.isnan(out["boxes_3d"][buses]).all()
    assert (out["scores"][buses] == 0).all()
    assert out["served"][~buses].all() and np.isfinite(out["boxes_3d"][~buses]).all()


def test_box_layout_is_openpcdet(work):
    # The tiny fixture's num_lidar_pts is the count of its points in each box, so counting them in
    # numpy with dx along the heading checks the layout of boxes_3d.
    cli("fixture", "--out", work / "fixture")
    fixture = frustum3d.open_dataset("nuscenes", work / "fixture", version="v1.0-tiny")
    for frame in fixture:
        boxes = frame.boxes
        vehicles = boxes["boxes_3d"][np.isin(boxes["classes"], ["car", "truck"])]
        assert len(vehicles) and (vehicles[:, 3] > vehicles[:, 4]).all()
        np.testing.assert_array_equal(points_in_boxes(frame.points, boxes["boxes_3d"]),
                                      boxes["num_lidar_pts"])


def test_concurrent_calls_agree(detector, dataset):
    frames = [dataset[i] for i in range(len(dataset))]
    serial = [detect_frame(detector, f)[1]["boxes_3d"] for f in frames]
    results = [None] * len(frames)

    def work(k):
        results[k] = detect_frame(detector, frames[k])[1]["boxes_3d"]

    threads = [threading.Thread(target=work, args=(k,)) for k in range(len(frames))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(serial, results):
        np.testing.assert_array_equal(a, b)


def test_bad_points_raise(detector, frame):
    p = frame.gt_proposals()
    cams, boxes, ids = frame.cameras, p["boxes2d"], p["camera_ids"]

    def detect(points):
        return detector.detect(points, cams, boxes, ids, classes=p["classes"])

    with pytest.raises(TypeError, match=r"points: expected dtype float32, got float64"):
        detect(frame.points.astype(np.float64))
    with pytest.raises(TypeError, match=r"points: expected a numpy float32 array"):
        detect(frame.points.tolist())
    with pytest.raises(ValueError, match=r"points: expected shape \(N, 3\+\).*got \(\d+, 2\)"):
        detect(np.ascontiguousarray(frame.points[:, :2]))
    with pytest.raises(ValueError, match=r"got \(\d+,\)"):
        detect(np.ascontiguousarray(frame.points[:, 0]))
    bad = frame.points.copy()
    bad[7, 1] = np.nan
    with pytest.raises(ValueError, match="points: point 7 is not finite"):
        detect(bad)
    bad[7, 1] = np.inf
    with pytest.raises(ValueError, match="points: point 7 is not finite"):
        detect(bad)


def test_bad_proposals_and_cameras_raise(detector, frame):
    p = frame.gt_proposals()
    pts, cams, boxes, ids, classes = (frame.points, frame.cameras, p["boxes2d"], p["camera_ids"],
                                      p["classes"])
    n = len(boxes)
    with pytest.raises(ValueError, match=r"boxes2d: expected shape \(M, 4\), got \(\d+, 3\)"):
        detector.detect(pts, cams, boxes[:, :3], ids, classes=classes)
    nan_boxes = boxes.copy()
    nan_boxes[1, 2] = np.nan
    with pytest.raises(ValueError, match="boxes2d: row 1 is not finite"):
        detector.detect(pts, cams, nan_boxes, ids, classes=classes)
    with pytest.raises(TypeError, match="boxes2d: expected real numbers, got dtype <U"):
        detector.detect(pts, cams, np.full((n, 4), "a"), ids, classes=classes)
    with pytest.raises(TypeError, match="camera_ids: expected integers, got dtype float64"):
        detector.detect(pts, cams, boxes, ids.astype(np.float64), classes=classes)
    with pytest.raises(ValueError, match=r"camera_ids: box 0 has camera 6 of 6 cameras"):
        detector.detect(pts, cams, boxes, np.full(n, 6), classes=classes)
    with pytest.raises(ValueError, match="camera_ids: needed with 6 cameras"):
        detector.detect(pts, cams, boxes, classes=classes)
    with pytest.raises(ValueError, match=rf"scores: expected shape \({n},\)"):
        detector.detect(pts, cams, boxes, ids, np.ones(n + 1), classes)
    with pytest.raises(ValueError, match=f"classes: expected {n} names"):
        detector.detect(pts, cams, boxes, ids, classes=classes[:-1])
    with pytest.raises(ValueError, match=r"detector: no model for class 'truck' \(the model has "
                                         r"car, bus, pedestrian\)"):
        detector.detect(pts, cams, boxes, ids, classes="truck")
    camera = frame.cameras[0]
    with pytest.raises(ValueError, match=r"K: expected shape \(3, 3\), got \(3, 4\)"):
        frustum3d.Camera(np.zeros((3, 4)), camera.T_cam_lidar, 10, 10)
    with pytest.raises(ValueError, match="T_cam_lidar: the last row of a 4x4 transform"):
        frustum3d.Camera(camera.K, np.ones((4, 4)), 10, 10)
    with pytest.raises(ValueError, match="Camera"):  # ValidateCamera's message
        frustum3d.Camera(np.zeros((3, 3)), camera.T_cam_lidar, 10, 10)
    with pytest.raises(ValueError, match="cameras: no image size"):
        detector.detect(pts, {"K": camera.K, "T_cam_lidar": camera.T_cam_lidar}, boxes[:1],
                        classes="car")
    with pytest.raises(ValueError, match="T_ego_lidar: expected shape"):
        detector.detect(pts, cams, boxes, ids, classes=classes, T_ego_lidar=np.eye(3))


def test_file_errors_carry_the_cli_messages(work, synth_root):
    missing = work / "no_such_model.json"
    with pytest.raises(FileNotFoundError) as error:
        frustum3d.Detector.load(missing)
    assert isinstance(error.value, frustum3d.DatasetError)
    message = cli_error("eval", *SYNTH, "--dataroot", synth_root, "--model", missing)
    assert str(error.value) == message and str(missing) in message

    damaged = work / "damaged_model.json"
    damaged.write_text('{"format_version": 5, "config": ')
    with pytest.raises(frustum3d.DatasetError) as error:
        frustum3d.Detector.load(damaged)
    assert not isinstance(error.value, FileNotFoundError)
    assert str(error.value) == cli_error("eval", *SYNTH, "--dataroot", synth_root, "--model",
                                         damaged)

    with pytest.raises(FileNotFoundError, match="v1.0-nothing"):
        frustum3d.open_dataset("nuscenes", synth_root, version="v1.0-nothing")
    with pytest.raises(ValueError, match="unknown dataset"):
        frustum3d.open_dataset("waymo", synth_root)
    dataset = frustum3d.open_dataset("nuscenes", synth_root, version="v1.0-synth")
    with pytest.raises(IndexError):
        dataset[len(dataset)]
    assert dataset[-1].token == dataset[len(dataset) - 1].token


def test_evaluate_nuscenes_gives_the_cli_summary(work, synth_root, cli_model):
    submission, summary, details = (work / "submission.json", work / "summary.json",
                                    work / "details.json")
    cli("detect", *SYNTH, "--dataroot", synth_root, "--classes", ",".join(CLASSES), "--model",
        cli_model, "--out", submission)
    cli("evaluate", *SYNTH, "--dataroot", synth_root, "--results", submission, "--out", summary,
        "--details", details)
    ours, curves = frustum3d.evaluate_nuscenes(synth_root, submission, version="v1.0-synth",
                                               return_details=True)
    theirs = load_json(summary)
    assert ours.pop("eval_time") >= 0 and theirs.pop("eval_time") >= 0
    assert ours == theirs and ours["mean_ap"] > 0
    assert curves == load_json(details)
    opened = frustum3d.open_dataset("nuscenes", synth_root, version="v1.0-synth")
    again = frustum3d.evaluate_nuscenes(opened, submission)
    again.pop("eval_time")
    assert again == theirs
    filtered = frustum3d.open_dataset("nuscenes", synth_root, version="v1.0-synth",
                                      classes=["car"])
    with pytest.raises(ValueError, match="needs every annotation"):
        frustum3d.evaluate_nuscenes(filtered, submission)
    with pytest.raises(ValueError, match="apply to a dataset root"):
        frustum3d.evaluate_nuscenes(opened, submission, split="val")
    with pytest.raises(ValueError, match="needs a kitti dataset"):
        frustum3d.evaluate_kitti(opened, submission)
    with pytest.raises(FileNotFoundError):
        frustum3d.evaluate_nuscenes(opened, work / "no_such_submission.json")


def test_tracker_gives_the_velocities_and_ids_of_cli_detect(work, synth_root, cli_model, dataset):
    tracks_path = work / "tracks.json"
    # Without past scans: the file's velocities are then the tracks' alone, from the centres.
    cli("detect", *SYNTH, "--dataroot", synth_root, "--classes", ",".join(CLASSES), "--model",
        cli_model, "--out", work / "tracked_submission.json", "--tracks", tracks_path,
        "--past-scans", "0")
    written = load_json(tracks_path)["results"]
    frames = sorted((dataset.frame(i, with_points=False) for i in range(len(dataset))),
                    key=lambda f: (f.scene, f.timestamp))
    moving = 0
    for scene in sorted({f.scene for f in frames}):
        tracker, ids = frustum3d.Tracker(), {}
        for frame in (f for f in frames if f.scene == scene):
            boxes = written[frame.token]
            out = tracker.update(frame.timestamp * 1e-6,
                                 np.array([b["translation"] for b in boxes]).reshape(-1, 3),
                                 [b["tracking_name"] for b in boxes],
                                 [b["tracking_score"] for b in boxes])
            for k, box in enumerate(boxes):
                # The same association: one of our ids for each of the file's, and back.
                assert ids.setdefault(box["tracking_id"], out["track_ids"][k]) == \
                    out["track_ids"][k]
                np.testing.assert_allclose(out["velocities"][k], box["velocity"], atol=1e-6)
                moving += bool(np.linalg.norm(out["velocities"][k]) > 1.0)
        assert len(set(ids.values())) == len(ids)
    assert moving > 0  # the synthetic traffic moves: the comparison covers real velocities


def test_tracker_still_objects_and_bad_input():
    tracker = frustum3d.Tracker()
    assert tracker.num_tracks == 0
    rng = np.random.default_rng(1)
    for k in range(6):  # 2 Hz: a parked car whose centre jitters, a car passing at 8 m/s
        out = tracker.update(0.5 * k, [[10 + rng.normal(0, 0.3), 5 + rng.normal(0, 0.3)],
                                       [-30 + 4.0 * k, -4]], classes="car")
    assert list(out["track_ids"]) == [0, 1] and list(out["observations"]) == [6, 6]
    assert out["still"][0] and not out["still"][1]
    np.testing.assert_allclose(out["velocities"], [[0, 0], [8, 0]], atol=1e-9)
    unfiltered = frustum3d.Tracker(still_significance=0)
    for k, x in enumerate([10.0, 10.4, 10.6]):  # jitter that the fit reads as 0.6 m/s
        out = unfiltered.update(0.5 * k, [[x, 5]], classes="car")
    np.testing.assert_allclose(out["velocities"][0], [0.6, 0], atol=1e-9)
    # A skipped class's NaN box gets no track, as in detect; the other boxes are tracked.
    out = tracker.update(3.0, [[np.nan, np.nan, np.nan], [10, 5, 0]], classes="car")
    assert out["track_ids"][0] == -1 and out["track_ids"][1] >= 0
    assert len(tracker.update(4.0, [])["track_ids"]) == 0
    with pytest.raises(ValueError, match="does not follow"):
        tracker.update(4.0, [[0, 0]])
    with pytest.raises(ValueError, match=r"shape \(N, 2\)"):
        tracker.update(5.0, [0, 1])
    with pytest.raises(ValueError, match="names"):
        tracker.update(5.0, [[0, 0]], classes=["car", "car"])
    with pytest.raises(ValueError, match="max_gap"):
        frustum3d.Tracker(max_gap=0)
    with pytest.raises(ValueError, match="still_significance"):
        frustum3d.Tracker(still_significance=float("nan"))
    with pytest.raises(TypeError, match="real numbers"):
        tracker.update(6.0, [["a", "b"]])


def test_tracker_takes_measured_velocities():
    tracker = frustum3d.Tracker()
    # A measured velocity is the track's from its first frame; a NaN row is not measured.
    out = tracker.update(0.0, [[0, 0], [20, 0]], classes="car",
                         measured_velocities=[[7.5, 0.5], [np.nan, np.nan]])
    assert list(out["velocity_known"]) == [True, False]
    np.testing.assert_allclose(out["velocities"][0], [7.5, 0.5])
    # Under measured_still_speed (0.2 m/s) the box reads still, its velocity 0.
    out = tracker.update(0.5, [[3.75, 0.25], [20, 0]], classes="car",
                         measured_velocities=[[7.5, 0.5], [0.1, 0.0]])
    assert list(out["track_ids"]) == [0, 1] and list(out["still"]) == [False, True]
    np.testing.assert_allclose(out["velocities"], [[7.5, 0.5], [0, 0]])
    with pytest.raises(ValueError, match="measured_velocities"):
        tracker.update(1.0, [[0, 0]], classes="car", measured_velocities=[[1, 2, 3]])
    # A vehicle box of fewer than 5 points reads still; an unknown count (-1) leaves the slope.
    sparse = frustum3d.Tracker(still_significance=0)
    for k in range(3):
        out = sparse.update(0.5 * k, [[30 + k, 5], [-30 + k, 5]], classes="car", points=[3, -1])
    assert list(out["still"]) == [True, False]
    np.testing.assert_allclose(out["velocities"], [[0, 0], [2, 0]])
    with pytest.raises(ValueError, match="points"):
        sparse.update(2.0, [[0, 0]], classes="car", points=[1, 2])
    for bad in ([4.5], [-2], [np.nan], [1e12]):
        with pytest.raises(ValueError, match="points"):
            sparse.update(2.0, [[0, 0]], classes="car", points=bad)


def test_past_scans_and_scan_velocities(work):
    root = work / "synth_sweeps"
    cli("synth", "--out", root, "--scenes", 1, "--samples-per-scene", 2, "--sweeps", 3,
        "--seed", 3, "--no-images")
    ds = frustum3d.open_dataset("nuscenes", root, version="v1.0-synth", past_scans=5)
    frame = ds[1]
    scans = frame.past_scans
    # Three sweeps 0.05 s apart, the keyframe 0.5 s before and its newest sweep at 0.55 s.
    assert [frame.timestamp - s["timestamp"] for s in scans] == [50000, 100000, 150000, 500000,
                                                                 550000]
    assert all(s["points"].shape[1] == 3 and len(s["points"]) > 1000 for s in scans)
    assert scans[0]["T_global_lidar"].shape == (4, 4)
    assert frustum3d.open_dataset("nuscenes", root, version="v1.0-synth")[1].past_scans == []
    # The annotated cars' velocities from the sweeps agree with the annotations'.
    boxes = frame.boxes
    cars = [i for i, c in enumerate(boxes["classes"])
            if c == "car" and boxes["num_lidar_pts"][i] >= 100
            and np.isfinite(boxes["velocity_global"][i]).all()]
    assert len(cars) >= 3
    assert np.linalg.norm(boxes["velocity_global"][cars], axis=1).max() > 1  # some move
    out = frame.scan_velocities(boxes["boxes_3d"][cars], "car")
    assert out["velocities_global"].shape == (len(cars), 2)
    np.testing.assert_allclose(out["velocities_global"], boxes["velocity_global"][cars], atol=0.5)
    assert out["points"].shape == (len(cars),) and (out["points"] >= 10).all()
    # A static class is not measured; without past scans nothing is.
    static = frame.scan_velocities(boxes["boxes_3d"][cars], "traffic_cone")
    assert np.isnan(static["velocities_global"]).all() and (static["points"] == -1).all()
    assert np.isnan(ds[0].scan_velocities(np.zeros((0, 7)))["velocities_global"]).size == 0
    with pytest.raises(ValueError, match="boxes_3d"):
        frame.scan_velocities(np.zeros((2, 6)))
    with pytest.raises(ValueError, match="past_scans"):
        frustum3d.open_dataset("nuscenes", root, version="v1.0-synth", past_scans=-1)
