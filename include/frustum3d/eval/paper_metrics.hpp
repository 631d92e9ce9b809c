#pragma once
// The paper's evaluation (R^2 per target, mean 3D and BEV IoU) and the honest additions: MAE, IoU
// thresholds, and nuScenes-style per-object ATE / ASE / AOE with wrapped headings.

#include <array>
#include <string>
#include <vector>

#include "frustum3d/core/geometry/box3d.hpp"

namespace frustum3d {

/// The seven box targets in report order.
inline constexpr std::array<const char*, 7> kBoxTargetNames = {"x", "y", "z", "w", "l", "h", "yaw"};

/// Coefficient of determination as scikit-learn's r2_score: 1 - SS_res / SS_tot; 1 for a perfect
/// fit of constant truth and 0 for an imperfect one; NaN for no samples.
double RSquared(const std::vector<double>& truth, const std::vector<double>& predicted);

/// Mean absolute error; NaN for no samples.
double MeanAbsoluteError(const std::vector<double>& truth, const std::vector<double>& predicted);

/// An axis within this of the truth, modulo pi, counts as right [rad].
inline constexpr double kHeadingAxisTolerance = 0.3;

/// The heading's axis against the best constant axis, chosen with hindsight on the same objects.
/// Where every car is parallel to one street a constant is right for nearly all of them, so a
/// learned heading that only repeats the road's direction scores no better than the constant: the
/// pair tells a measurement from a prior.
struct HeadingAxisMetrics {
    int objects = 0;
    double share_right = 0.0;     ///< predicted axes within kHeadingAxisTolerance (mod pi)
    double constant_share = 0.0;  ///< the best single axis' share on the same objects
    double constant_axis = 0.0;   ///< that axis in the boxes' frame, in [0, pi) [rad]
};

/// The metrics above for pairwise truths and predictions (NaN shares for no objects). The best
/// constant axis is exact: the most true axes any arc of 2 x tolerance (mod pi) holds.
HeadingAxisMetrics ComputeHeadingAxisMetrics(const std::vector<Box3D>& truth,
                                             const std::vector<Box3D>& predicted,
                                             double tolerance = kHeadingAxisTolerance);

struct BoxMetrics {
    int instances = 0;
    std::array<double, 7> r2{};   ///< per target (yaw: raw angles, as the paper)
    double r2_mean = 0.0;         ///< mean of the seven (the paper's "accuracy")
    std::array<double, 7> mae{};  ///< per target; yaw uses the wrapped difference
    double iou3d_mean = 0.0;
    double iou_bev_mean = 0.0;
    double iou3d_ge_05 = 0.0;    ///< share of objects with 3D IoU >= 0.5
    double iou3d_ge_07 = 0.0;    ///< share with 3D IoU >= 0.7
    double ate = 0.0;            ///< mean BEV centre distance [m]
    double ate_median = 0.0;     ///< median BEV centre distance [m]
    double ase = 0.0;            ///< mean 1 - aligned-size IoU
    double aoe = 0.0;            ///< mean wrapped heading error [rad]
    double aoe_mod_pi = 0.0;     ///< mean heading error modulo pi [rad]
    HeadingAxisMetrics heading;  ///< the axis against the best constant one
    std::vector<double> iou3d;   ///< per object, in input order
};

/// Metrics of predicted boxes against ground truth, pairwise (prediction i for truth i).
BoxMetrics ComputeBoxMetrics(const std::vector<Box3D>& truth, const std::vector<Box3D>& predicted);

}  // namespace frustum3d
