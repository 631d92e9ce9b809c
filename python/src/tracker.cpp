// frustum3d.Tracker: step 5 online, for a robot's stream of frames. Boxes' BEV centres in a fixed
// frame go in frame by frame; track ids, velocities and the still flag come out.

#include "frustum3d/core/tracking/tracker.hpp"

#include <pybind11/stl.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "binding.hpp"

namespace frustum3d::python {
namespace {

// The BEV centres of an (N, 2) or (N, 3+) array of positions (the first two columns). Non-finite
// rows are kept: the tracker gives them no track (id -1), as detect's NaN boxes of skipped classes.
Eigen::MatrixXd PositionsOf(py::handle positions) {
    const py::array a = py::module_::import("numpy").attr("asarray")(positions);
    if (a.ndim() == 1 && a.size() == 0) return Eigen::MatrixXd(0, 2);  // [] for no boxes
    if (a.ndim() != 2 || a.shape(1) < 2) {
        throw py::value_error("positions: expected shape (N, 2) or (N, 3+) with x, y first, got " +
                              py::str(py::tuple(a.attr("shape"))).cast<std::string>());
    }
    const py::object xy =
        a[py::make_tuple(py::slice(py::none(), py::none(), py::none()), py::slice(0, 2, 1))];
    return MatrixOf(xy, -1, 2, "positions", /*require_finite=*/false);
}

// The boxes' point counts: whole numbers >= -1 (-1: unknown, also for None).
std::vector<int> PointCountsOf(py::handle points, py::ssize_t n) {
    if (points.is_none()) return std::vector<int>(size_t(n), -1);
    const Eigen::VectorXd v = VectorOf(points, n, "points");
    std::vector<int> counts(static_cast<size_t>(n));
    for (py::ssize_t i = 0; i < n; ++i) {
        if (v[i] != std::floor(v[i]) || v[i] < -1.0 || v[i] > double(1 << 30)) {
            throw py::value_error("points: value " + std::to_string(i) + " (" +
                                  std::to_string(v[i]) +
                                  ") is not a whole count >= -1 (-1: unknown)");
        }
        counts[size_t(i)] = int(v[i]);
    }
    return counts;
}

py::dict Update(Tracker& tracker, double time, py::handle positions, py::handle classes,
                py::handle scores, py::handle measured_velocities, py::handle points) {
    const Eigen::MatrixXd xy = PositionsOf(positions);
    const py::ssize_t n = xy.rows();
    const std::vector<std::string> names = ClassesOf(classes, size_t(n));
    const Eigen::VectorXd s =
        scores.is_none() ? Eigen::VectorXd::Ones(n) : VectorOf(scores, n, "scores");
    // NaN rows: not measured.
    const Eigen::MatrixXd measured =
        measured_velocities.is_none()
            ? Eigen::MatrixXd::Constant(n, 2, std::numeric_limits<double>::quiet_NaN())
            : MatrixOf(measured_velocities, n, 2, "measured_velocities",
                       /*require_finite=*/false);
    const std::vector<int> counts = PointCountsOf(points, n);
    std::vector<TrackInput> inputs;
    inputs.reserve(size_t(n));
    for (py::ssize_t i = 0; i < n; ++i) {
        inputs.push_back({xy.row(i).transpose(), names[size_t(i)], s[i],
                          measured.row(i).transpose(), counts[size_t(i)]});
    }
    const std::vector<TrackOutput> out = tracker.Update(time, inputs);
    py::array_t<int> ids(n), observations(n);
    py::array_t<double> velocities({n, py::ssize_t(2)});
    py::array_t<bool> known(n), still(n);
    auto id = ids.mutable_unchecked<1>();
    auto seen = observations.mutable_unchecked<1>();
    auto v = velocities.mutable_unchecked<2>();
    auto k = known.mutable_unchecked<1>();
    auto st = still.mutable_unchecked<1>();
    for (py::ssize_t i = 0; i < n; ++i) {
        const TrackOutput& o = out[size_t(i)];
        id(i) = o.track_id;
        seen(i) = o.observations;
        v(i, 0) = o.velocity.x();
        v(i, 1) = o.velocity.y();
        k(i) = o.velocity_known;
        st(i) = o.still;
    }
    py::dict result;
    result["track_ids"] = ids;
    result["velocities"] = velocities;
    result["velocity_known"] = known;
    result["still"] = still;
    result["observations"] = observations;
    return result;
}

Tracker MakeTracker(double max_gap, double velocity_window, double min_velocity_span,
                    double still_significance, double measured_still_speed) {
    TrackerConfig config;
    config.measured_still_speed = measured_still_speed;
    config.max_gap = max_gap;
    config.velocity_window = velocity_window;
    config.min_velocity_span = min_velocity_span;
    config.still_significance = still_significance;
    return Tracker(config);
}

const char* kTrackerDoc = R"(Step 5 online: boxes of consecutive frames of one scene into tracks.

Each update takes the boxes' BEV centres in a fixed frame (the world, odometry or map frame: not
the moving LiDAR's) and associates them greedily, nearest first, with the tracks of their class
whose constant-velocity prediction lies within the class's gate. A track's velocity is the
least-squares slope of its centres over the last velocity_window seconds, reported once they span
min_velocity_span seconds, and written as zero (still) while under still_significance standard
errors of the centres' jitter. A velocity measured for a box on its own (from past LiDAR scans, as
`detect --past-scans` does) is taken instead, from the track's first frame on, and read as still
under measured_still_speed [m/s]. A track unseen for max_gap seconds ends. As `frustum3d detect`
tracks, with the same defaults; one Tracker per scene.)";

const char* kUpdateDoc = R"(Associates one frame's boxes with the tracks.

time: the frame's time [s], greater than the previous update's.
positions: (N, 2) or (N, 3+) box centres [m] in a fixed frame (x, y first; z is ignored); a row
  that is not finite (a skipped class's NaN box) gets track id -1 and no velocity.
classes: None, one class name for every box, or N names (tracks never join two classes;
  "pedestrian", "bicycle", "motorcycle", "barrier", "traffic_cone" move as those do, any other
  name as a vehicle).
scores: (N,) confidences, which order boxes at equal distances (default 1).
measured_velocities: None, or (N, 2) velocities [m/s] measured for the boxes on their own, in the
  positions' frame; NaN rows are not measured.
points: None, or (N,) whole counts: the boxes' points as Frame.scan_velocities returns them (-1:
  unknown). A vehicle's box of fewer than 5 reports still, as in detect, unless its track was
  measured lately: its centre wanders too far for a slope.

Returns a dict of numpy arrays, one row per box: track_ids (N,) int32, velocities (N, 2) [m/s],
velocity_known (N,) bool, still (N,) bool (known and within the jitter: written as zero),
observations (N,) int32 (frames the track has been seen in, this one included).)";

}  // namespace

void BindTracker(py::module_& m) {
    const TrackerConfig defaults;
    py::class_<Tracker>(m, "Tracker", kTrackerDoc)
        .def(py::init(&MakeTracker), py::kw_only(), py::arg("max_gap") = defaults.max_gap,
             py::arg("velocity_window") = defaults.velocity_window,
             py::arg("min_velocity_span") = defaults.min_velocity_span,
             py::arg("still_significance") = defaults.still_significance,
             py::arg("measured_still_speed") = defaults.measured_still_speed)
        .def("update", &Update, py::arg("time"), py::arg("positions"),
             py::arg("classes") = py::none(), py::arg("scores") = py::none(),
             py::arg("measured_velocities") = py::none(), py::arg("points") = py::none(),
             kUpdateDoc)
        .def_property_readonly("num_tracks", &Tracker::NumTracks,
                               "Tracks alive after the last update")
        .def("__repr__", [](const Tracker& t) {
            return "<frustum3d.Tracker: " + std::to_string(t.NumTracks()) + " tracks>";
        });
}

}  // namespace frustum3d::python
