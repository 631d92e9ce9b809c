// The compiled part of the frustum3d Python package (frustum3d._core, re-exported by
// frustum3d/__init__.py): datasets, the detector, the official evaluations, and the observation
// stores and external boosted-tree fits that frustum3d.distributed drives.

#include "binding.hpp"

PYBIND11_MODULE(_core, m) {
    namespace python = frustum3d::python;
    m.doc() =
        "frustum3d: 3D boxes from camera 2D boxes and LiDAR points (frustum crop, ground "
        "removal, DBSCAN, features, a learner per box target). Detector.load / Detector.train, "
        "Detector.detect(points, cameras, boxes2d, ...), Tracker (track ids and velocities across "
        "frames), open_dataset, evaluate_nuscenes, evaluate_kitti.";
    m.attr("__version__") = FRUSTUM3D_VERSION;
    python::BindErrors(m);
    python::BindDatasets(m);
    python::BindDetector(m);
    python::BindEvaluation(m);
    python::BindTracker(m);
    python::BindDistributed(m);
}
