"""Fuzz test of the binding's conversions of numpy arrays and Python values (issue 41): for each
entry point, thousands of seeded random inputs (dtypes, shapes, layouts, strides, non-finite and
extreme values, Python values in place of arrays, mismatched lengths). Each call either returns
well-formed output, equal to that of the same values given in the canonical form (C-contiguous
float64 / float32 arrays), or raises the exception the docs and the checks promise (ValueError,
TypeError, frustum3d.DatasetError, MemoryError for a huge broadcast array that must be copied),
with a message. Each entry point's loop runs in its own interpreter (a crash or a hang is a
failure that names the entry point and the case); a case reproduces on its own with

    PYTHONPATH=build/python python3 python/tests/test_fuzz_arrays.py WORK ENTRY SEED CASE

where WORK is the folder the test prints (its synthetic data, model and submission)."""

import itertools
import json
import math
import os
import pathlib
import subprocess
import sys
import time
import traceback

import numpy as np
import pytest

import frustum3d
from f3d_testing import cli

SEED = int(os.environ.get("FRUSTUM3D_FUZZ_SEED", "41"))
CLASSES = ["car", "bus", "pedestrian"]  # bus: too few objects, skipped by training
ENTRIES = {  # entry point -> cases
    "detect_points": 2500,
    "detect_proposals": 3000,
    "detect_cameras": 1200,
    "camera": 3000,
    "tracker": 2500,
    "scan_velocities": 1000,
    "gt_proposals": 1500,
    "evaluate": 300,
    "open_dataset": 400,
    "regressions": 10,  # regression_cases
}
HUGE = 2 ** 40  # a leading dimension no copy can be made for (broadcast: no memory of its own)
EXPECTED = (ValueError, TypeError, frustum3d.DatasetError, MemoryError)


# ----------------------------------------------------------------------------------- values

def junk(rng):
    """A Python value or an odd array in place of an array or a number."""
    pool = [None, 0, -1, 1.5, float("nan"), True, 2 ** 70, 1j, "abc", "", b"xy", bytearray(b"12"),
            {}, {"a": 1}, [], [[]], (), [1, "a"], [[1, 2], [3]], object(), range(3), print,
            np.array(None), np.array("x"), np.float64(3), np.int8(-3), np.array([1 + 2j]),
            np.zeros((2, 2), dtype=[("a", "f4"), ("b", "i4")]),
            np.array(["2020-01-01"], dtype="datetime64[D]"), np.array([1], dtype="timedelta64[s]"),
            np.zeros((3, 4), dtype=object), np.ones((2, 3), dtype=bool), memoryview(b"abcd"),
            slice(1), Ellipsis, frozenset([1])]
    return pool[rng.integers(len(pool))]


def extreme(rng):
    return rng.choice([np.nan, np.inf, -np.inf, 1e308, -1e308, 1e38, 3.5e38, 5e-324, -0.0, 1e-310,
                       1e15, -1e15, 0.0, 2.0 ** 31, 65504.0])


def layout(rng, x):
    """x (an ndarray) with the same values in another memory layout, and its name."""
    x = np.asarray(x)
    k = rng.integers(9)
    if x.ndim == 0 or x.size == 0:
        k = rng.choice([0, 2, 4])
    if k == 0:
        return np.array(x, order="C"), "C copy"
    if k == 1:
        return np.asfortranarray(x), "Fortran order"
    if k == 2:
        y = np.array(x)
        y.setflags(write=False)
        return y, "read-only"
    if k == 3 and x.ndim == 1:
        big = np.zeros(len(x) * 3, x.dtype)
        big[::3] = x
        return big[::3], "strided view (step 3)"
    if k == 3:
        step = int(rng.integers(2, 4))
        extra = int(rng.integers(0, 3))
        big = np.zeros((x.shape[0] * step,) + x.shape[1:-1] + (x.shape[-1] + extra,), x.dtype)
        big[::step, ..., :x.shape[-1]] = x
        return big[::step, ..., :x.shape[-1]], f"strided view (step {step}, +{extra} columns)"
    if k == 4:
        y = np.array(x)[::-1].copy()[::-1]
        return y, "negative row stride"
    if k == 5:
        return np.array(x)[..., ::-1].copy()[..., ::-1], "negative column stride"
    if k == 6:  # a byte offset: the items are not aligned
        raw = np.zeros(x.nbytes + 1, np.uint8)
        y = np.frombuffer(raw.data, x.dtype, x.size, offset=1).reshape(x.shape)
        y[...] = x
        return y, "unaligned (byte offset 1)"
    if k == 7 and x.dtype.kind in "fiu" and x.dtype.itemsize > 1:
        return x.astype(x.dtype.newbyteorder()), "byte-swapped"
    if k == 8 and x.ndim == 2:
        # Each row twice, then every other row of that (stride 2 rows).
        return np.repeat(x, 2, axis=0)[::2], "every other row of a doubled array"
    return np.array(x), "C copy"


def real_dtype(rng):
    return rng.choice(["float16", "float32", "float64", "longdouble", "int8", "int16", "int32",
                       "int64", "uint8", "uint16", "uint32", "uint64"])


def any_dtype(rng):
    return rng.choice(["float16", "float32", "float64", "int8", "int32", "int64", "uint8", "uint64",
                       "bool", "object", "complex64", "complex128", "U3", "S3"])


def mutate(rng, base, ncols=None):
    """A variant of the valid float64 array `base` (M, C) or (C,): (value, description)."""
    base = np.asarray(base, np.float64)
    k = rng.integers(12)
    if k == 0:
        return layout(rng, base)
    if k == 1:
        d = real_dtype(rng)
        with np.errstate(all="ignore"):
            v = base.astype(d)
        return layout(rng, v)[0], f"dtype {d}"
    if k == 2:
        d = any_dtype(rng)
        try:
            with np.errstate(all="ignore"):
                return base.astype(d), f"dtype {d}"
        except (ValueError, TypeError, OverflowError):
            return base, "dtype unchanged"
    if k == 3 and base.size:
        v = base.copy()
        for _ in range(int(rng.integers(1, 4))):
            v.flat[rng.integers(v.size)] = extreme(rng)
        return layout(rng, v)[0], "extreme values"
    if k == 4:
        shape = list(base.shape) or [1]
        choice = rng.integers(6)
        if choice == 0:
            shape = []
        elif choice == 1:
            shape = shape + [1]
        elif choice == 2:
            shape[-1] = int(rng.integers(0, 9))
        elif choice == 3:
            shape[0] = 0
        elif choice == 4:
            shape = shape[:-1]
        else:
            shape = [int(rng.integers(0, 4)) for _ in range(rng.integers(0, 4))]
        return rng.normal(0, 10, size=shape), f"shape {tuple(shape)}"
    if k == 5:
        return base.tolist(), "list"
    if k == 6:
        return tuple(map(tuple, base)) if base.ndim == 2 else tuple(base), "tuple"
    if k == 7 and base.ndim >= 1 and base.shape[0]:
        rows = HUGE if rng.random() < 0.4 else int(rng.integers(2, 300))
        v = np.broadcast_to(base[rng.integers(len(base))], (rows,) + base.shape[1:])
        return v, f"broadcast of one row to {rows} rows"
    if k == 8:
        return junk(rng), "junk"
    if k == 9 and base.ndim >= 1 and len(base):
        n = len(base)
        keep = rng.integers(0, n + 3)
        idx = rng.integers(0, n, size=keep)
        return base[idx], f"{keep} rows instead of {n}"
    if k == 10:
        return base.astype(np.float32), "float32"
    if k == 11 and base.size:
        v = base.astype(object)
        v.flat[0] = "1.0" if rng.random() < 0.5 else None
        return v.tolist(), "list with a str or None"
    return base.copy(), "unchanged"


def describe(value):
    if isinstance(value, np.ndarray):
        return (f"ndarray{value.shape} {value.dtype} strides {value.strides} "
                f"C={value.flags.c_contiguous} F={value.flags.f_contiguous} "
                f"writeable={value.flags.writeable}")
    text = repr(value)
    return f"{type(value).__name__} {text[:80]}"


# --------------------------------------------------------------------------------- oracles

class Refused(Exception):
    """What a predicted refusal of a call must be: one of `kinds`."""

    def __init__(self, kinds, why):
        super().__init__(why)
        self.kinds = kinds


def as_real(value, what):
    """What MatrixOf / VectorOf read from `value` (np.asarray, a real dtype), or Refused."""
    try:
        with np.errstate(all="ignore"):
            a = np.asarray(value)
    except Exception as error:  # ragged lists and the like: numpy's own ValueError
        raise Refused((ValueError, TypeError), f"{what}: numpy refuses it ({error})")
    if a.dtype.kind not in "fiu":
        raise Refused((TypeError,), f"{what}: dtype {a.dtype}")
    return a


def huge(a):
    return isinstance(a, np.ndarray) and a.size > 10 ** 8


def matrix(value, rows, cols, what, finite=True):
    """MatrixOf's answer for `value`, predicted: a float64 (rows, cols) array, or Refused."""
    a = as_real(value, what)
    if rows < 0 and a.size == 0 and (a.ndim == 1 or (a.ndim == 2 and a.shape[1] == cols)):
        return np.zeros((0, cols))
    if a.ndim != 2 or (rows >= 0 and a.shape[0] != rows) or a.shape[1] != cols:
        raise Refused((ValueError,), f"{what}: shape {a.shape}")
    if huge(a):
        raise Refused((MemoryError,), f"{what}: {a.shape[0]} rows to copy")
    with np.errstate(all="ignore"):
        m = a.astype(np.float64)
    if finite and not np.isfinite(m).all():
        raise Refused((ValueError,), f"{what}: not finite")
    return m


def vector(value, n, what):
    a = as_real(value, what)
    if a.ndim != 1 or a.shape[0] != n:
        raise Refused((ValueError,), f"{what}: shape {a.shape}, expected ({n},)")
    with np.errstate(all="ignore"):
        v = a.astype(np.float64)
    if not np.isfinite(v).all():
        raise Refused((ValueError,), f"{what}: not finite")
    return v


def indices(value, n, what):
    try:
        a = np.asarray(value)
    except Exception as error:
        raise Refused((ValueError, TypeError), f"{what}: numpy refuses it ({error})")
    if a.dtype.kind not in "iu":
        raise Refused((TypeError,), f"{what}: dtype {a.dtype}")
    if a.ndim != 1 or a.shape[0] != n:
        raise Refused((ValueError,), f"{what}: shape {a.shape}")
    ints = a.astype(np.int64)
    if ((ints < 0) | (ints > 2 ** 30)).any():
        raise Refused((ValueError,), f"{what}: out of range")
    return ints


def names(value, n):
    if value is None:
        return [""] * n
    if isinstance(value, str):
        return [value] * n
    try:
        items = list(itertools.islice(iter(value), n + 1))
    except TypeError:
        raise Refused((TypeError,), "classes: not iterable")
    if not all(isinstance(c, str) for c in items):
        raise Refused((TypeError,), "classes: not strings")
    if len(items) != n:
        raise Refused((ValueError,), f"classes: {len(items)} names for {n} boxes")
    return [str(c) for c in items]


def integer(value, what, positive=False):
    """pybind11's int conversion: Python ints, bools and numpy integers, and numpy floats other
    than float64 (a Python float) through int()."""
    if isinstance(value, float):
        raise Refused((TypeError,), f"{what}: {type(value).__name__}")
    if isinstance(value, np.floating):
        value = int(value)
    elif not isinstance(value, (int, np.integer)):
        raise Refused((TypeError,), f"{what}: {type(value).__name__}")
    if not -2 ** 31 <= int(value) < 2 ** 31:
        raise Refused((TypeError,), f"{what}: {value} is not a 32-bit int")
    if positive and int(value) <= 0:
        raise Refused((ValueError,), f"{what}: {value} is not positive")
    return int(value)


def check_camera(K, T, width, height):
    """Camera's answer predicted: (K, T, width, height), or Refused with the kinds of every
    argument's refusal (which comes first is the binding's order)."""
    refusals = []

    def part(f):
        try:
            return f()
        except Refused as refused:
            refusals.append(refused)

    K = part(lambda: matrix(K, 3, 3, "K"))
    T = part(lambda: matrix(T, 4, 4, "T_cam_lidar"))
    width = part(lambda: integer(width, "width"))
    height = part(lambda: integer(height, "height"))
    if not refusals:
        with np.errstate(all="ignore"):
            if np.abs(T[3] - [0, 0, 0, 1]).max() > 1e-9:
                refusals.append(Refused((ValueError,), "T_cam_lidar: last row"))
            elif width <= 0 or height <= 0:
                refusals.append(Refused((ValueError,), "image size not positive"))
            elif not abs(np.linalg.det(K)) >= 1e-9 or K[2, 2] == 0 or \
                    not abs(np.linalg.det(T[:3, :3])) >= 1e-9:
                refusals.append(Refused((ValueError,), "singular K or T_cam_lidar"))
            elif np.abs(K).max() > 1e6:  # the library's kMaxIntrinsic
                refusals.append(Refused((ValueError,), "K entry beyond 1e6 px"))
    if refusals:
        raise Refused(tuple(k for r in refusals for k in r.kinds),
                      "; ".join(str(r) for r in refusals))
    return K, T, width, height


def same(a, b):
    """The same values (NaN equal to NaN), the same shape and dtype kind."""
    a, b = np.asarray(a), np.asarray(b)
    return a.shape == b.shape and a.dtype.kind == b.dtype.kind and \
        np.array_equal(a, b, equal_nan=a.dtype.kind == "f")


def assert_same_outputs(got, want, keys):
    for key in keys:
        if isinstance(want[key], list):
            assert len(got[key]) == len(want[key]), key
            for g, w in zip(got[key], want[key]):
                assert (same(g, w) if isinstance(w, np.ndarray) else g == w), key
        else:
            assert same(got[key], want[key]), f"{key}: {got[key]!r} != {want[key]!r}"


# ------------------------------------------------------------------------------- the world

class World:
    """The synthetic data every entry point runs on, opened once per interpreter."""

    def __init__(self, work):
        work = pathlib.Path(work)
        self.work = work
        self.root = work / "synth"
        self.submission = work / "submission.json"
        self.detector = frustum3d.Detector.load(work / "model.json")
        self.dataset = frustum3d.open_dataset("nuscenes", self.root, version="v1.0-synth",
                                              classes=CLASSES, past_scans=5)
        self.frame = self.dataset[1]  # with past scans
        self.points = np.ascontiguousarray(self.frame.points[::6])
        self.cameras = self.frame.cameras
        p = self.frame.gt_proposals()
        self.proposals = p
        self.boxes2d = p["boxes2d"]
        self.camera_ids = p["camera_ids"]
        self.classes = list(p["classes"])
        self.T_ego_lidar = self.frame.T_ego_lidar
        self.boxes_3d = self.frame.boxes["boxes_3d"]
        self.box_classes = list(self.frame.boxes["classes"])

    def detect(self, points, cameras, boxes2d, camera_ids=None, scores=None, classes=None,
               T_ego_lidar=None, return_clusters=False):
        return self.detector.detect(points, cameras, boxes2d, camera_ids, scores, classes,
                                    T_ego_lidar=T_ego_lidar, return_clusters=return_clusters)


DETECT_KEYS = ("boxes_3d", "scores", "front_margins", "heading_sources", "fallback", "empty",
               "served", "frustum_points", "cluster_points")


def check_detect_output(out, m, n_points, sane_cameras=True):
    """detect's documented output for m boxes on n_points points. With absurd cameras (K or
    T_cam_lidar entries beyond 1e6 or denormal, which ValidateCamera lets through) the boxes may
    not be finite: the library's, not the binding's, to refuse."""
    assert set(DETECT_KEYS) <= set(out)
    boxes, scores, served = out["boxes_3d"], out["scores"], out["served"]
    assert boxes.shape == (m, 7) and boxes.dtype == np.float64
    for key in ("scores", "front_margins", "fallback", "empty", "served", "frustum_points",
                "cluster_points"):
        assert out[key].shape == (m,), key
    assert len(out["heading_sources"]) == m
    assert served.dtype == bool and out["fallback"].dtype == bool
    if sane_cameras:
        assert np.isfinite(boxes[served]).all(), "a served box is not finite"
        assert np.isfinite(scores[served]).all() and np.isfinite(out["front_margins"]).all()
        assert (boxes[served][:, 3:6] > 0).all(), "a served box has a size <= 0"
    assert np.isnan(boxes[~served]).all() and (scores[~served] == 0).all()
    fp, cp = out["frustum_points"], out["cluster_points"]
    assert ((0 <= cp) & (cp <= fp) & (fp <= n_points)).all()
    if "clusters" in out:
        for i in range(m):
            c, f = out["clusters"][i], out["frustums"][i]
            assert len(c) == cp[i] and len(f) == fp[i]
            assert ((0 <= f) & (f < n_points)).all() and np.isin(c, f).all()


def served_mask(world, classes):
    return np.array([world.detector.serves(c) if c else True for c in classes], bool)


# ------------------------------------------------------------------------------ entry points

def case_detect_points(world, rng):
    """Detector.detect's points: any array or value, the proposals fixed and valid."""
    k = rng.integers(8)
    if k == 0:
        base = world.frame.points  # the frame's own view
    elif k == 1:
        base = np.zeros((0, 3), np.float32)
    elif k == 2:
        base = world.points[rng.integers(len(world.points))][None]
    elif k == 3:  # with intensity: 4 or 5 columns
        base = np.c_[world.points, rng.random((len(world.points), rng.integers(1, 3)))]
    elif k == 4:  # a point in a frustum, repeated (a broadcast or its copy)
        base = np.repeat(world.points[rng.integers(len(world.points))][None],
                         rng.integers(2, 400), 0)
    else:
        base = world.points
    base = np.asarray(base, np.float32)
    j = rng.integers(10)
    if j < 4:
        value, how = layout(rng, base)
    elif j == 4:
        value, how = mutate(rng, base)
    elif j == 5 and len(base):  # non-finite coordinates (or only in the ignored columns)
        value = np.array(base)
        column = rng.integers(value.shape[1])
        value[rng.integers(len(value)), column] = rng.choice([np.nan, np.inf, -np.inf])
        value, how = layout(rng, value)
        how = f"non-finite in column {column}, {how}"
    elif j == 6:
        rows = HUGE if rng.random() < 0.3 else int(rng.integers(2, 3000))
        value = np.broadcast_to(base[0, :3] if len(base) else np.float32([5, 0, 0]), (rows, 3))
        how = f"broadcast of one point to {rows} rows"
    elif j == 7:
        a = np.array(base)
        value = np.lib.stride_tricks.as_strided(a, shape=(max(len(a) - 1, 0), 3),
                                                strides=(a.strides[1], a.strides[1]))
        how = "overlapping rows (as_strided: row stride one float)"
    elif j == 8:
        value, how = base.astype(rng.choice(["float64", "float16", "int32", "object"])), "dtype"
    else:
        value, how = np.asarray(base, np.float32).reshape(-1), "flattened"
    # Prediction.
    want = None
    if not isinstance(value, np.ndarray):
        expect = Refused((TypeError,), "not an array")
    elif value.dtype != np.dtype(np.float32):
        expect = Refused((TypeError,), f"dtype {value.dtype}")
    elif value.ndim != 2 or value.shape[1] < 3:
        expect = Refused((ValueError,), f"shape {value.shape}")
    elif value.shape[0] > 2 ** 31 - 1:
        expect = Refused((ValueError,), "more points than int indices hold")
    elif not np.isfinite(value[:, :3]).all():
        expect = Refused((ValueError,), "non-finite point")
    else:
        expect = None
        want = np.ascontiguousarray(value[:, :3])
    n = len(world.boxes2d)
    pick = rng.choice(n, size=min(n, int(rng.integers(1, 12))), replace=False)
    boxes, ids = world.boxes2d[pick], world.camera_ids[pick]
    classes = [world.classes[i] for i in pick]
    clusters = bool(rng.random() < 0.3)

    def call():
        return world.detect(value, world.cameras, boxes, ids, None, classes,
                            T_ego_lidar=world.T_ego_lidar, return_clusters=clusters)

    def check(out):
        check_detect_output(out, len(pick), len(want))
        assert list(out["served"]) == list(served_mask(world, classes))
        ref = world.detect(want, world.cameras, boxes, ids, None, classes,
                           T_ego_lidar=world.T_ego_lidar, return_clusters=clusters)
        assert_same_outputs(out, ref, DETECT_KEYS + (("clusters", "frustums") if clusters else ()))

    return f"points {how}: {describe(value)}", call, expect, check


def case_detect_proposals(world, rng):
    """Detector.detect's boxes2d, camera_ids, scores and classes (points and cameras valid)."""
    n = len(world.boxes2d)
    m = int(rng.integers(0, 10))
    pick = rng.choice(n, size=m, replace=False)
    boxes = world.boxes2d[pick].copy()
    if m and rng.random() < 0.3:  # boxes inside, across or far outside the images, inverted
        boxes[rng.integers(m)] = rng.choice([-1e6, -10, 0, 5, 800, 1e4, 5e8, 1e9, 2e9, 1e12],
                                            size=4)
    ids = world.camera_ids[pick].astype(np.int64)
    scores = rng.random(m)
    classes = [world.classes[i] for i in pick]
    cams = world.cameras
    if rng.random() < 0.15:
        cams = world.cameras[int(rng.integers(len(cams)))]
        ids = None if rng.random() < 0.5 else np.zeros(m, np.int64)
    boxes_v, ids_v, scores_v, classes_v = boxes, ids, scores, classes
    hows = []
    if rng.random() < 0.6:
        boxes_v, how = mutate(rng, boxes)
        hows.append(f"boxes2d {how}: {describe(boxes_v)}")
    if rng.random() < 0.35:
        k = rng.integers(5)
        base = ids if ids is not None else np.zeros(m, np.int64)
        if k == 0:
            ids_v = None
        elif k == 1:
            ids_v = base.astype(rng.choice(["int8", "uint8", "uint64", "int32", "float64", "bool"]))
        elif k == 2 and m:
            ids_v = base.copy()
            ids_v[rng.integers(m)] = rng.choice([-1, 6, 7, 2 ** 31, -2 ** 40, 2 ** 62])
        elif k == 3:
            ids_v = layout(rng, base)[0]
        else:
            ids_v, _ = mutate(rng, base.astype(np.float64))
        hows.append(f"camera_ids {describe(ids_v)}")
    if rng.random() < 0.35:
        scores_v = None if rng.random() < 0.2 else mutate(rng, scores)[0]
        hows.append(f"scores {describe(scores_v)}")
    if rng.random() < 0.3:
        k = rng.integers(8)
        # Iterators are made afresh for the prediction and for the call.
        options = [None, "car", "pedestrian", "bus", "truck", classes[:-1], classes + ["car"],
                   np.array(classes, dtype=object), tuple(classes),
                   lambda: itertools.repeat("car"), lambda: iter(classes), [1] * m, b"car", 5,
                   lambda: ("car" for _ in range(m))]
        classes_v = options[k if k < 6 else int(rng.integers(6, len(options)))]
        hows.append(f"classes {describe(classes_v() if callable(classes_v) else classes_v)}")
    make_classes = classes_v if callable(classes_v) else (lambda: classes_v)
    # Prediction: the first of the arguments' refusals as the binding checks them.
    ncams = 1 if isinstance(cams, frustum3d.Camera) else len(cams)
    try:
        b = matrix(boxes_v, -1, 4, "boxes2d")
        if (np.abs(b) > 1e9).any():
            raise Refused((ValueError,), "boxes2d: a coordinate beyond 1e9 px")
        mm = len(b)
        if ids_v is None:
            if ncams != 1 and mm > 0:
                raise Refused((ValueError,), "camera_ids needed")
            i = np.zeros(mm, np.int64)
        else:
            i = indices(ids_v, mm, "camera_ids")
        s = np.ones(mm) if scores_v is None else vector(scores_v, mm, "scores")
        c = names(make_classes(), mm)
        if (i >= ncams).any():
            raise Refused((ValueError,), "camera id >= cameras")
        if any(x not in CLASSES for x in c):
            raise Refused((ValueError,), "a class the model has not")
        expect = None
    except Refused as refused:
        expect = refused

    def call():
        return world.detect(world.points, cams, boxes_v, ids_v, scores_v, make_classes())

    def check(out):
        check_detect_output(out, len(b), len(world.points))
        assert list(out["served"]) == list(served_mask(world, c))
        ref = world.detect(world.points, cams, np.ascontiguousarray(b), i, s, c)
        assert_same_outputs(out, ref, DETECT_KEYS)

    return "; ".join(hows) or "valid", call, expect, check


def camera_parts(world, rng):
    """Random K, T_cam_lidar, width and height (mostly a real camera's, mutated), and a label."""
    c = world.cameras[int(rng.integers(len(world.cameras)))]
    K, T, w, h = c.K, c.T_cam_lidar, c.width, c.height
    hows = []
    if rng.random() < 0.5:
        K, how = mutate(rng, K)
        hows.append(f"K {how}: {describe(K)}")
    elif rng.random() < 0.2:
        K = np.diag([rng.choice([1e-6, 1e3, 1e300, 0]), 1000.0, rng.choice([1.0, 0.0, 1e-300])])
        hows.append(f"K {describe(K)} {K.tolist()}")
    if rng.random() < 0.4:
        T, how = mutate(rng, T)
        hows.append(f"T_cam_lidar {how}: {describe(T)}")
    elif rng.random() < 0.2:
        T = np.array(T)
        T[rng.integers(3), rng.integers(4)] = rng.choice([0.0, 1e300, 1e-300, 2.0])
        hows.append(f"T_cam_lidar {T.tolist()}")
    sizes = [w, h, 0, -5, 1, 2 ** 31, 2 ** 31 - 1, 640.0, np.int64(640), np.float32(640), "640",
             None, True, np.uint8(200), 2 ** 64]
    if rng.random() < 0.3:
        w = sizes[int(rng.integers(len(sizes)))]
        hows.append(f"width {w!r}")
    if rng.random() < 0.3:
        h = sizes[int(rng.integers(len(sizes)))]
        hows.append(f"height {h!r}")
    return (K, T, w, h), "; ".join(hows) or "valid"


def camera_matches(camera, K, T, w, h):
    assert isinstance(camera, frustum3d.Camera)
    assert same(camera.K, K) and same(camera.T_cam_lidar, T)
    assert camera.width == w and camera.height == h and camera.image_size == (w, h)


def case_camera(world, rng):
    """frustum3d.Camera(K, T_cam_lidar, width, height, name)."""
    (K, T, w, h), how = camera_parts(world, rng)
    name = "front" if rng.random() < 0.9 else junk(rng)
    try:
        want = check_camera(K, T, w, h)
        expect = None
    except Refused as refused:
        expect = refused
    if not isinstance(name, (str, bytes, bytearray)):  # pybind11 takes bytes for a std::string
        expect = Refused((TypeError,) + (expect.kinds if expect else ()), "name")

    def call():
        return frustum3d.Camera(K, T, w, h, name=name)

    def check(camera):
        camera_matches(camera, *want)
        assert camera.name == (name if isinstance(name, str) else bytes(name).decode())

    return f"{how}; name {name!r}", call, expect, check


def case_detect_cameras(world, rng):
    """Detector.detect's cameras (Camera objects, dicts, lists of either) and T_ego_lidar."""
    (K, T, w, h), how = camera_parts(world, rng)
    n = len(world.boxes2d)
    pick = rng.choice(n, size=min(n, int(rng.integers(1, 6))), replace=False)
    boxes, classes = world.boxes2d[pick], [world.classes[i] for i in pick]
    k = rng.integers(5)
    entry = {"K": K, "T_cam_lidar": T}
    if k == 0:
        sizes = [(w, h), [w, h], (w,), (w, h, 3), "ab", None, np.array([w, h])]
        entry["image_size"] = sizes[int(rng.integers(len(sizes)))] if rng.random() < 0.5 \
            else (w, h)
    else:
        entry["width"], entry["height"] = w, h
    if rng.random() < 0.1:
        entry.pop(rng.choice(list(entry)))
    if rng.random() < 0.1:
        entry["extra"] = 1
    form = rng.integers(5)
    T_ego = world.T_ego_lidar
    if rng.random() < 0.3:
        T_ego, t_how = mutate(rng, world.T_ego_lidar)
        how += f"; T_ego_lidar {t_how}: {describe(T_ego)}"
    try:
        size = entry.get("image_size")
        if "K" not in entry or "T_cam_lidar" not in entry:
            raise Refused((ValueError,), "a key is missing")
        if "image_size" in entry:
            if not (isinstance(size, (tuple, list, np.ndarray)) and len(size) == 2):
                raise Refused((TypeError,), "image_size")
            ww, hh = size
        elif "width" in entry and "height" in entry:
            ww, hh = entry["width"], entry["height"]
        else:
            raise Refused((ValueError,), "no image size")
        want = check_camera(entry["K"], entry["T_cam_lidar"], ww, hh)
        if T_ego is not None:
            t = matrix(T_ego, 4, 4, "T_ego_lidar")
            if np.abs(t[3] - [0, 0, 0, 1]).max() > 1e-9:
                raise Refused((ValueError,), "T_ego_lidar: last row")
        expect = None
    except Refused as refused:
        expect = refused
    if form == 0:
        cameras, label = entry, "a dict"
    elif form == 1:
        cameras, label = [entry], "a list of one dict"
    elif form == 2:
        cameras, label = (entry, world.cameras[0]), "a tuple of a dict and a Camera"
    elif form == 3:
        cameras, label = [entry, junk(rng)], "a list of a dict and junk"
        expect = Refused((TypeError, ValueError) + (expect.kinds if expect else ()), "junk camera")
    else:
        cameras, label = junk(rng), "junk"
        expect = Refused((TypeError, ValueError), "junk cameras")
    ids = np.zeros(len(pick), np.int64)

    def call():
        return world.detect(world.points, cameras, boxes, ids, None, classes, T_ego_lidar=T_ego)

    def check(out):
        K, T = want[0], want[1]
        small = np.abs(np.r_[K.ravel(), T.ravel()])
        sane = small.max() < 1e6 and not ((small > 0) & (small < 1e-100)).any()
        check_detect_output(out, len(pick), len(world.points), sane)
        camera = frustum3d.Camera(*want)
        ref = world.detect(world.points, camera, boxes, ids, None, classes,
                           T_ego_lidar=None if T_ego is None else matrix(T_ego, 4, 4, "T"))
        assert_same_outputs(out, ref, DETECT_KEYS)

    return f"cameras as {label}: {how}", call, expect, check


def case_tracker(world, rng):
    """Tracker(...) and a few Tracker.update(time, positions, classes, scores,
    measured_velocities, points) on it."""
    steps = []
    t = 0.0
    settings = {}
    if rng.random() < 0.1:
        key = rng.choice(["max_gap", "velocity_window", "min_velocity_span", "still_significance",
                          "measured_still_speed"])
        settings[key] = rng.choice([0.0, -1.0, np.nan, np.inf, 1e300, 0.5, 3.0])
    for _ in range(int(rng.integers(1, 5))):
        n = int(rng.integers(0, 6))
        t += rng.choice([0.5, 0.5, 0.05, 1e-9, 0.0, -0.5, 1e6])
        time_v = t if rng.random() < 0.9 else rng.choice([np.nan, np.inf, -np.inf, 1e300])
        base = rng.normal(0, 20, size=(n, int(rng.choice([2, 3, 3, 7]))))
        args = {"positions": base}
        hows = [f"time {time_v!r}"]
        if rng.random() < 0.4:
            args["positions"], how = mutate(rng, base)
            hows.append(f"positions {how}: {describe(args['positions'])}")
        if rng.random() < 0.3:
            opts = [None, "car", "pedestrian", ["car"] * n, ["bus"] * (n + 1), [3] * n,
                    np.array(["barrier"] * n)]
            args["classes"] = opts[int(rng.integers(len(opts)))]
            hows.append(f"classes {describe(args['classes'])}")
        if rng.random() < 0.3:
            args["scores"], how = mutate(rng, rng.random(n))
            hows.append(f"scores {how}: {describe(args['scores'])}")
        if rng.random() < 0.3:
            v = rng.normal(0, 5, size=(n, 2))
            if n and rng.random() < 0.5:
                v[rng.integers(n)] = np.nan
            args["measured_velocities"], how = mutate(rng, v)
            hows.append(f"measured_velocities {how}: {describe(args['measured_velocities'])}")
        if rng.random() < 0.3:
            p = rng.integers(-1, 50, size=n).astype(np.float64)
            if n and rng.random() < 0.5:
                p[rng.integers(n)] = rng.choice([4.5, -2, np.nan, 1e12, 2 ** 30])
            args["points"], how = mutate(rng, p)
            hows.append(f"points {how}: {describe(args['points'])}")
        steps.append((time_v, args, "; ".join(hows)))
    how = f"Tracker({settings}): " + " | ".join(h for _, _, h in steps)

    def predict(time_v, last, args):
        pos = args["positions"]
        try:
            a = np.asarray(pos)
        except Exception:
            raise Refused((ValueError, TypeError), "positions: numpy refuses it")
        if a.ndim == 1 and a.size == 0:
            xy = np.zeros((0, 2))
        else:
            if a.ndim != 2 or a.shape[1] < 2:
                raise Refused((ValueError,), "positions: shape")
            xy = matrix(a[:, :2], -1, 2, "positions", finite=False)
        n = len(xy)
        names(args.get("classes"), n)
        if args.get("scores") is not None:
            vector(args["scores"], n, "scores")
        if args.get("measured_velocities") is not None:
            matrix(args["measured_velocities"], n, 2, "measured_velocities", finite=False)
        if args.get("points") is not None:
            p = vector(args["points"], n, "points")
            if ((p != np.floor(p)) | (p < -1) | (p > 2 ** 30)).any():
                raise Refused((ValueError,), "points: not whole counts")
        if not math.isfinite(time_v) or (last is not None and not time_v > last):
            raise Refused((ValueError,), "time does not follow")
        return xy

    def run():
        tracker = frustum3d.Tracker(**settings)
        last, absurd = None, False
        for k, (time_v, args, _) in enumerate(steps):
            try:
                xy = predict(time_v, last, args)
            except Refused as refused:
                try:
                    tracker.update(time_v, **args)
                except EXPECTED as error:
                    assert type(error) in refused.kinds or isinstance(error, refused.kinds), \
                        f"update {k}: {type(error).__name__} ({error}), predicted {refused}"
                    assert str(error), f"update {k}: an empty message"
                    continue
                raise AssertionError(f"update {k} returned; predicted a refusal: {refused}")
            out = tracker.update(time_v, **args)
            last = time_v
            n = len(xy)
            assert out["track_ids"].shape == (n,) and out["velocities"].shape == (n, 2)
            assert out["velocity_known"].dtype == bool and out["still"].dtype == bool
            finite = np.isfinite(xy).all(axis=1)
            ids = out["track_ids"]
            assert ((ids == -1) == ~finite).all(), f"update {k}: ids {ids} for rows {xy}"
            assert not out["velocity_known"][~finite].any()
            assert (out["observations"][finite] >= 1).all()
            assert not (out["still"] & ~out["velocity_known"]).any()
            # A measured velocity that is infinite or absurd is the track's from then on.
            measured = args.get("measured_velocities")
            if measured is not None:
                m = matrix(measured, n, 2, "measured_velocities", finite=False)
                absurd |= not (np.isnan(m) | (np.abs(m) < 1e6)).all()
            absurd |= time_v > 1e12  # slopes over 1e300 s are NaN (velocity_window=inf)
            if (np.abs(xy[finite]) < 1e6).all() and not absurd:
                assert np.isfinite(out["velocities"][out["velocity_known"]]).all()
            assert len(set(ids[finite])) == finite.sum(), "two boxes of a frame on one track"
        return tracker

    settings_refused = None
    for key, value in settings.items():  # max_gap, velocity_window > 0; the others finite, >= 0
        if (key in ("max_gap", "velocity_window") and not value > 0) or \
                (key not in ("max_gap", "velocity_window") and not (math.isfinite(value) and
                                                                  value >= 0)):
            settings_refused = Refused((ValueError,), f"{key}={value}")
    if settings_refused is not None:
        def call():
            return frustum3d.Tracker(**settings)
        return how, call, settings_refused, lambda out: None
    return how, run, None, lambda tracker: None


def case_scan_velocities(world, rng):
    """Frame.scan_velocities(boxes_3d, classes)."""
    n = len(world.boxes_3d)
    pick = rng.choice(n, size=int(rng.integers(0, 8)), replace=False)
    base = world.boxes_3d[pick].copy()
    if len(pick) and rng.random() < 0.3:  # huge, flat, negative or inverted boxes
        base[rng.integers(len(pick)), rng.integers(7)] = rng.choice(
            [1e6, -1e6, 0.0, -3.0, 1e300, 1e-300, 4e3])
    value, how = mutate(rng, base) if rng.random() < 0.6 else (base, "valid")
    classes = [world.box_classes[i] for i in pick]
    options = [None, "car", "traffic_cone", classes, classes[:-1], 7, [None] * len(pick),
               np.array(classes, dtype=object), "no_such_class"]
    classes_v = classes if rng.random() < 0.6 else options[int(rng.integers(len(options)))]
    try:
        b = matrix(value, -1, 7, "boxes_3d")
        c = names(classes_v, len(b))
        expect = None
    except Refused as refused:
        expect = refused

    def call():
        return world.frame.scan_velocities(value, classes_v)

    def check(out):
        k = len(b)
        v, m, p = out["velocities_global"], out["matches"], out["points"]
        assert v.shape == (k, 2) and m.shape == (k, 1) and p.shape == (k,)
        assert (p >= -1).all()
        unmeasured = p == -1
        assert np.isnan(v[unmeasured]).all(), "a box of no points compared has a velocity"
        assert ((m[~np.isnan(m)] >= 0) & (m[~np.isnan(m)] <= 1)).all()
        assert np.isfinite(v[~np.isnan(v).any(axis=1)]).all()
        ref = world.frame.scan_velocities(np.ascontiguousarray(b), c)
        for key in out:
            assert same(out[key], ref[key]), key

    return f"boxes_3d {how}: {describe(value)}; classes {describe(classes_v)}", call, expect, check


def number_or_junk(rng):
    pool = [None, None, 0.5, 1.0, 0, 3, -1.0, 0.0, np.nan, np.inf, -np.inf, 1e300, 1e-300,
            np.float32(2), np.int64(2), "1.0", [1.0], np.array(1.0), True, 2 ** 2000]
    return pool[int(rng.integers(len(pool)))]


def case_gt_proposals(world, rng):
    """Frame.gt_proposals(all_cameras, min_depth, near_plane)."""
    kwargs = {"all_cameras": bool(rng.random() < 0.5)}
    if rng.random() < 0.1:
        kwargs["all_cameras"] = junk(rng)
    for key in ("min_depth", "near_plane"):
        if rng.random() < 0.7:
            kwargs[key] = number_or_junk(rng)
    frame = world.frame if rng.random() < 0.8 else world.dataset[int(rng.integers(6))]
    expect = None
    for key in ("min_depth", "near_plane"):
        v = kwargs.get(key)
        if v is None:
            continue
        if isinstance(v, (str, list)):
            expect = Refused((TypeError,), f"{key} {v!r}")
        elif isinstance(v, int) and abs(v) > 2 ** 1023:
            expect = Refused((TypeError,), f"{key} too large for a float")
    if not isinstance(kwargs["all_cameras"], (bool, np.bool_)):
        # pybind11 reads a bool argument as Python's truth value: TypeError where it has none.
        expect = Refused((TypeError, "ok") + (expect.kinds if expect else ()), "all_cameras")

    def call():
        return frame.gt_proposals(**kwargs)

    def check(out):
        m = len(out["boxes2d"])
        assert out["boxes2d"].shape == (m, 4) and np.isfinite(out["boxes2d"]).all()
        assert out["camera_ids"].shape == (m,) and out["gt_boxes_3d"].shape == (m, 7)
        assert ((0 <= out["camera_ids"]) & (out["camera_ids"] < len(frame.cameras))).all()
        b = out["boxes2d"]
        assert ((b[:, 2] >= b[:, 0]) & (b[:, 3] >= b[:, 1])).all(), "an inverted 2D box"
        assert len(out["classes"]) == m and len(out["annotation_tokens"]) == m

    return f"gt_proposals({kwargs})", call, expect, check


def string_or_junk(rng, good):
    pool = [None, good, good, 5, b"x", ["a"], "", "no-such-thing", 1.5]
    return pool[int(rng.integers(len(pool)))]


def case_evaluate(world, rng):
    """evaluate_nuscenes(dataset, results, version, split, scenes, time_part, return_details)
    and evaluate_kitti(dataset, results, split)."""
    datasets = [str(world.root), world.root, world.dataset,
                frustum3d.open_dataset("nuscenes", world.root, version="v1.0-synth"), 5, None,
                world.work / "no_such_root", np.zeros(3)]
    results = [world.submission, str(world.submission), world.work / "no_such.json",
               world.work / "model.json", 3, None, [str(world.submission)]]
    dataset = datasets[int(rng.integers(len(datasets)))]
    result = results[int(rng.integers(len(results)))]
    kitti = rng.random() < 0.15
    kwargs = {}
    if kitti:
        if rng.random() < 0.5:
            kwargs["split"] = string_or_junk(rng, "training")
    else:
        if rng.random() < 0.6:
            kwargs["version"] = string_or_junk(rng, "v1.0-synth")
        if rng.random() < 0.2:
            kwargs["split"] = string_or_junk(rng, "val")
        if rng.random() < 0.2:
            kwargs["scenes"] = rng.choice(np.array([None, "scene-0001", ["scene-0001"], [1], 3],
                                                   dtype=object))
        if rng.random() < 0.1:
            kwargs["time_part"] = string_or_junk(rng, "1/2")
        if rng.random() < 0.2:
            kwargs["return_details"] = bool(rng.random() < 0.5)
    function = frustum3d.evaluate_kitti if kitti else frustum3d.evaluate_nuscenes
    # Only the type errors are predicted; a well-typed call either scores or refuses the data.
    expect = None
    for key, v in kwargs.items():
        if key == "return_details":
            continue
        if key == "scenes":
            if v is not None and not (isinstance(v, list) and all(isinstance(s, str) for s in v)):
                expect = Refused((TypeError,), f"scenes {v!r}")
        elif v is not None and not isinstance(v, str):
            expect = Refused((TypeError,), f"{key} {v!r}")
    if not isinstance(dataset, (str, pathlib.Path, frustum3d.Dataset)) or \
            not isinstance(result, (str, pathlib.Path)):
        expect = Refused((TypeError,) + (expect.kinds if expect else ()), "a path")
    if expect is None:
        expect = Refused(EXPECTED + ("ok",), "the data decide")
    else:  # a bad dataset or version may be refused before a bad type
        expect = Refused(EXPECTED, str(expect))

    def call():
        return function(dataset, result, **kwargs)

    def check(out):
        summary = out[0] if isinstance(out, tuple) else out
        assert isinstance(summary, dict) and summary

    return f"{function.__name__}({describe(dataset)}, {describe(result)}, {kwargs})", call, \
        expect, check


def case_open_dataset(world, rng):
    """open_dataset(name, root, ...) with its options as Python values."""
    kwargs = {"version": "v1.0-synth"}
    options = {"max_distance": number_or_junk(rng), "min_visibility": number_or_junk(rng),
               "min_lidar_points": number_or_junk(rng), "past_scans": number_or_junk(rng),
               "past_scan_age": number_or_junk(rng), "classes": string_or_junk(rng, ["car"]),
               "scenes": string_or_junk(rng, ["scene-0001"]),
               "version": string_or_junk(rng, "v1.0-synth")}
    for key in rng.choice(list(options), size=int(rng.integers(0, 3)), replace=False):
        if options[key] is not None:
            kwargs[key] = options[key]
    name = "nuscenes" if rng.random() < 0.9 else string_or_junk(rng, "kitti")
    expect = Refused(EXPECTED + ("ok",), "the data decide")

    def call():
        return frustum3d.open_dataset(name, world.root, **kwargs)

    def check(dataset):
        assert isinstance(dataset, frustum3d.Dataset) and len(dataset) >= 0

    return f"open_dataset({name!r}, root, {kwargs})", call, expect, check


def regression_cases(world):
    """The bugs this test found, each as (description, call, expected refusal or None, check)."""
    point = world.points[np.argmin(np.abs(world.points[:, 1]))]
    broadcast = np.broadcast_to(point, (500, 3))
    one_box = world.boxes2d[:1]
    cam = world.cameras[int(world.camera_ids[0])]
    entry = {"K": cam.K, "T_cam_lidar": cam.T_cam_lidar, "width": "640", "height": 480}

    def detect(points, boxes=one_box, classes="car"):
        return world.detect(points, cam, boxes, None, None, classes)

    def same_as(reference):
        def check(out):
            assert_same_outputs(out, reference(), DETECT_KEYS)
        return check

    return [
        ("broadcast points (row stride 0) were read as stride 3: out of bounds, wrong boxes",
         lambda: detect(broadcast), None, same_as(lambda: detect(np.ascontiguousarray(broadcast)))),
        ("one point with a negative row stride recursed for ever (a crash)",
         lambda: detect(world.points[:1][::-1]), None,
         same_as(lambda: detect(np.ascontiguousarray(world.points[:1])))),
        ("a 2D box at 1e12 px crashed the library's CropFrustum",
         lambda: detect(world.points, np.array([[1e12, 0, 1e13, 1e4]])),
         Refused((ValueError,), "beyond 1e9 px"), None),
        ("a huge broadcast boxes2d gave 'cannot create a pybind11::array_t from a nullptr'",
         lambda: detect(world.points, np.broadcast_to(np.zeros(4), (HUGE, 4))),
         Refused((MemoryError,), "rows to copy"), None),
        ("an endless classes iterable hung",
         lambda: detect(world.points, classes=itertools.repeat("car")),
         Refused((ValueError,), "more names than boxes"), None),
        ("a str width in a camera dict was an unclear RuntimeError",
         lambda: world.detect(world.points, entry, one_box, None, None, "car"),
         Refused((TypeError,), "cameras: width"), None),
        ("evaluate_nuscenes(version=5) was an unclear RuntimeError",
         lambda: frustum3d.evaluate_nuscenes(world.root, world.submission, version=5),
         Refused((TypeError,), "version"), None),
        ("gt_proposals(min_depth='a') was an unclear RuntimeError",
         lambda: world.frame.gt_proposals(min_depth="a"), Refused((TypeError,), "min_depth"), None),
        ("2^40 broadcast points: more than int point indices hold",
         lambda: detect(np.broadcast_to(point, (HUGE, 3))), Refused((ValueError,), "2^31"), None),
        ("boxes2d of shape (3, 0) was read as no boxes",
         lambda: detect(world.points, np.zeros((3, 0))), Refused((ValueError,), "shape"), None),
    ]


def case_regressions(world, rng, case):
    return regression_cases(world)[case]


CASE_MAKERS = {
    "detect_points": case_detect_points,
    "detect_proposals": case_detect_proposals,
    "detect_cameras": case_detect_cameras,
    "camera": case_camera,
    "tracker": case_tracker,
    "scan_velocities": case_scan_velocities,
    "gt_proposals": case_gt_proposals,
    "evaluate": case_evaluate,
    "open_dataset": case_open_dataset,
    "regressions": case_regressions,
}
assert set(CASE_MAKERS) == set(ENTRIES)


# ------------------------------------------------------------------------------- the loop

def run_case(world, entry, seed, case):
    """One case: None if the call did what was predicted, else the failure's text."""
    rng = np.random.default_rng([seed, list(ENTRIES).index(entry), case])
    if entry == "regressions":
        how, call, expect, check = case_regressions(world, rng, case)
    else:
        how, call, expect, check = CASE_MAKERS[entry](world, rng)
    print(f"CASE {case}: {how}", flush=True)
    try:
        with np.errstate(all="ignore"):
            out = call()
    except EXPECTED as error:
        if not str(error).strip():
            return f"{how}: {type(error).__name__} with an empty message"
        if expect is None:
            return f"{how}: raised {type(error).__name__}: {error}; predicted a result"
        if not isinstance(error, tuple(k for k in expect.kinds if isinstance(k, type))):
            return (f"{how}: raised {type(error).__name__}: {error}; predicted "
                    f"{[k.__name__ if isinstance(k, type) else k for k in expect.kinds]} "
                    f"({expect})")
        if isinstance(error, MemoryError) and "huge" not in how and "rows" not in how:
            return f"{how}: MemoryError {error}"
        if entry == "regressions" and not any(w in str(error) for w in str(expect).split()):
            return f"{how}: {type(error).__name__}: {error}; its message names none of {expect}"
        return None
    except Exception as error:  # noqa: BLE001: anything else is the failure reported
        return f"{how}: raised {type(error).__name__}: {error}\n{traceback.format_exc()}"
    if expect is not None and "ok" not in expect.kinds:
        return f"{how}: returned; predicted a refusal ({expect})"
    try:
        with np.errstate(all="ignore"):
            check(out)
    except AssertionError as error:
        return f"{how}: wrong output: {error}\n{traceback.format_exc()}"
    return None


def worker(work, entry, seed, cases, only=None):
    """The loop of one entry point (in its own interpreter); prints FAILURES [...] at the end."""
    world = World(work)
    failures = []
    for case in ([only] if only is not None else range(cases)):
        failure = run_case(world, entry, seed, case)
        if failure is not None:
            failures.append({"case": case, "failure": failure})
            print(f"FAILED {case}: {failure}", flush=True)
    print("FAILURES " + json.dumps(failures), flush=True)


# ------------------------------------------------------------------------------- the tests

SYNTH = ("--dataset", "nuscenes", "--version", "v1.0-synth")


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    work = tmp_path_factory.mktemp("fuzz")
    root = work / "synth"
    cli("synth", "--out", root, "--scenes", 2, "--samples-per-scene", 3, "--sweeps", 3,
        "--seed", 1, "--no-images")
    cli("train", *SYNTH, "--dataroot", root, "--classes", ",".join(CLASSES), "--out",
        work / "model.json")
    cli("detect", *SYNTH, "--dataroot", root, "--classes", ",".join(CLASSES), "--model",
        work / "model.json", "--out", work / "submission.json")
    print(f"fuzz data in {work}, seed {SEED}")
    return work


@pytest.mark.parametrize("entry", list(ENTRIES))
def test_fuzz(work, entry):
    cases = ENTRIES[entry]
    here = pathlib.Path(__file__).resolve().parent
    started = time.monotonic()
    try:
        result = subprocess.run(
            [sys.executable, str(pathlib.Path(__file__).resolve()), str(work), entry, str(SEED)],
            capture_output=True, text=True, timeout=150,
            env={**os.environ, "PYTHONPATH": os.pathsep.join(
                [str(here), os.environ.get("PYTHONPATH", "")])})
        stdout, code = result.stdout, result.returncode
    except subprocess.TimeoutExpired as error:
        stdout = error.stdout.decode() if isinstance(error.stdout, bytes) else (error.stdout or "")
        code = "timeout"
        result = None
    seconds = time.monotonic() - started
    last = [line for line in stdout.splitlines() if line.startswith("CASE ")]
    repro = (f"reproduce: PYTHONPATH=build/python python3 {pathlib.Path(__file__).name} "
             f"{work} {entry} {SEED} CASE")
    if code != 0:
        stderr = result.stderr[-3000:] if result is not None else ""
        pytest.fail(f"{entry}: the worker ended with {code} (a crash or a hang) at "
                    f"{last[-1] if last else 'start-up'} (seed {SEED}; {repro})\n{stderr}")
    report = [line for line in stdout.splitlines() if line.startswith("FAILURES ")]
    assert report, f"{entry}: no report\n{stdout[-3000:]}{result.stderr[-3000:]}"
    failures = json.loads(report[-1][len("FAILURES "):])
    assert len(last) == cases
    print(f"{entry}: {cases} cases in {seconds:.1f} s")
    assert not failures, (f"{entry}: {len(failures)} of {cases} cases failed (seed {SEED}; "
                          f"{repro}):\n" + "\n".join(f"case {f['case']}: {f['failure']}"
                                                      for f in failures[:8]))


if __name__ == "__main__":
    # python3 test_fuzz_arrays.py WORK ENTRY SEED [CASE]: one entry point's loop, or one case.
    arguments = sys.argv[1:]
    worker(arguments[0], arguments[1], int(arguments[2]), ENTRIES[arguments[1]],
           int(arguments[3]) if len(arguments) > 3 else None)
