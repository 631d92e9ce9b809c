"""frustum3d: 3D boxes from camera 2D boxes and LiDAR points.

The compiled module frustum3d._core (pybind11, over the C++ library) holds the API: Detector,
open_dataset, Tracker, evaluate_nuscenes, evaluate_kitti, ... This package re-exports all of it,
so `import frustum3d` works as it always has. frustum3d.distributed observes and trains on a Dask
cluster (`python3 -m frustum3d.distributed --help`).
"""

from . import _core

# Every public name of the compiled module, and the private testing aids (_points_in_place).
globals().update({name: getattr(_core, name) for name in dir(_core)
                  if not (name.startswith("__") and name.endswith("__"))})
__version__ = _core.__version__
__all__ = [name for name in dir(_core) if not name.startswith("_")]
