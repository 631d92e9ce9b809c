"""Helpers of the frustum3d.distributed tests: stores compared array by array, faults injected into
a worker, and whether Dask and XGBoost are installed."""

import json
import os
import pathlib

import numpy as np
import pytest


def dask_missing():
    """Why the Dask tests cannot run (None when they can)."""
    for module, package in (("distributed", "python3-distributed"), ("dask", "python3-dask"),
                            ("xgboost", "python3-xgboost")):
        try:
            __import__(module)
        except ImportError:
            return f"no {module} for this interpreter (apt-get install {package})"
    return None


requires_dask = pytest.mark.skipif(dask_missing() is not None, reason=str(dask_missing()))


def assert_same_store(a, b):
    """Two observation stores hold the same arrays (dtype, shape and every value) and the same
    index.json."""
    a, b = pathlib.Path(a), pathlib.Path(b)
    arrays_a = sorted(p.name for p in a.glob("*.npy"))
    arrays_b = sorted(p.name for p in b.glob("*.npy"))
    assert arrays_a == arrays_b and arrays_a, (arrays_a, arrays_b)
    for name in arrays_a:
        x, y = np.load(a / name), np.load(b / name)
        assert x.dtype == y.dtype and x.shape == y.shape, (name, x.dtype, x.shape, y.shape)
        assert np.array_equal(x, y, equal_nan=x.dtype.kind == "f"), name
    with open(a / "index.json") as f, open(b / "index.json") as g:
        assert json.load(f) == json.load(g)
    return arrays_a


class KillOnce:
    """A progress callback that kills its worker process (os._exit, as a lost machine: no
    cleanup, no exception) on the first attempt at `shard` once `after` frames are done: the
    marker file, made exclusively, says that the kill happened."""

    def __init__(self, shard, marker, after=1):
        self.shard, self.marker, self.after = shard, str(marker), after

    def __call__(self, shard, done, total):
        if shard != self.shard or done < self.after:
            return
        try:
            fd = os.open(self.marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            return  # killed once already: this attempt finishes
        os.write(fd, f"killed pid {os.getpid()} at frame {done} of {total}\n".encode())
        os.close(fd)
        os._exit(17)


class FailShard:
    """A progress callback that raises for one shard: a bad shard."""

    def __init__(self, shard):
        self.shard = shard

    def __call__(self, shard, done, total):
        if shard == self.shard:
            raise RuntimeError(f"injected failure at frame {done} of shard {shard}")
