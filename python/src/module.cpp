// The frustum3d Python module: datasets, the detector, and the official evaluations.

#include "binding.hpp"

PYBIND11_MODULE(frustum3d, m) {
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
}
