#pragma once
// KITTI 3D object: training/{velodyne,image_2,calib,label_2} (testing/ without labels).

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "frustum3d/datasets/dataset.hpp"

namespace frustum3d {

/// The largest KITTI label, result, 2D detection or calib file read [bytes]: 64 MiB, about
/// 600 000 lines (a real label file has at most a few dozen).
inline constexpr size_t kMaxKittiTextBytes = size_t(64) << 20;

/// The calibration of one KITTI frame.
struct KittiCalib {
    Eigen::Matrix<double, 3, 4> P2 = Eigen::Matrix<double, 3, 4>::Zero();  ///< left colour camera
    Eigen::Matrix3d R0_rect = Eigen::Matrix3d::Identity();                 ///< rectification
    Eigen::Matrix<double, 3, 4> Tr_velo_to_cam = Eigen::Matrix<double, 3, 4>::Zero();

    /// Velodyne -> rectified reference camera (R0_rect * Tr_velo_to_cam).
    Transform T_rect_velo() const;
    /// Camera 2 as a pinhole camera: K = P2[:, :3] and T_cam_lidar = [I | K^-1 P2[:, 3]]
    /// T_rect_velo.
    PinholeCamera Camera2(int width, int height) const;
};

/// One line of a KITTI label file.
struct KittiLabel {
    std::string type;         ///< Car, Van, Truck, Pedestrian, Person_sitting, Cyclist, ...
    double truncation = 0.0;  ///< 0..1
    int occlusion = 0;        ///< 0..3
    double alpha = 0.0;       ///< observation angle [rad]
    Box2D bbox;               ///< [px]
    double h = 0.0, w = 0.0, l = 0.0;                    ///< dimensions [m]
    Eigen::Vector3d location = Eigen::Vector3d::Zero();  ///< bottom centre, rectified camera [m]
    double rotation_y = 0.0;                             ///< about camera y [rad]
    std::optional<double> score;                         ///< detections only
};

/// Reads a calib file. Throws DatasetError naming the file for a missing file or a missing or
/// malformed P2, R0_rect or Tr_velo_to_cam: P2[:, :3] must be a pinhole matrix [[fx, 0, cx],
/// [0, fy, cy], [0, 0, 1]] with fx, fy > 0, R0_rect and Tr_velo_to_cam[:, :3] rotations (to 1e-3).
KittiCalib ReadKittiCalib(const std::string& path);

/// The same from the file's text in memory; `path` stands for the file in error messages.
KittiCalib ParseKittiCalib(const std::string& text, const std::string& path);

/// Reads a label file (15 values per line, or 16 with a score). Throws DatasetError naming the file
/// and line for a malformed line or a value against its meaning: a non-finite number, truncation
/// outside [0, 1] (-1: unknown), occlusion outside 0..3 (-1: unknown), a height, width or length
/// not positive (-1 -1 -1: no 3D box), x2 <= x1 or y2 <= y1, a score outside [0, 1].
std::vector<KittiLabel> ReadKittiLabels(const std::string& path);

/// As ReadKittiLabels, but a line whose 2D box or score is impossible (x2 <= x1, y2 <= y1, a score
/// outside [0, 1]) is skipped, by design for 2D detection files: its problem ("x2 <= x1 ...") is
/// appended to `skipped`, one entry per line. Other problems still throw.
std::vector<KittiLabel> ReadKittiLabels(const std::string& path, std::vector<std::string>* skipped);

/// Either from the file's text in memory (`path` names it in messages): as the first
/// ReadKittiLabels without `skipped`, as the second with it.
std::vector<KittiLabel> ParseKittiLabels(const std::string& text, const std::string& path,
                                         std::vector<std::string>* skipped = nullptr);

/// Label (rectified camera, bottom centre) -> Box3D in the velodyne frame.
Box3D KittiLabelToLidarBox(const KittiLabel& label, const KittiCalib& calib);

/// Box3D in the velodyne frame -> the label's h, w, l, location and rotation_y (other fields kept).
void LidarBoxToKittiLabel(const Box3D& box, const KittiCalib& calib, KittiLabel* label);

/// Difficulty by the official rules: Easy (2D height > 40 px, occlusion 0, truncation <= 0.15),
/// Moderate (> 25 px, occlusion <= 1, truncation <= 0.3), Hard (> 25 px, occlusion <= 2,
/// truncation <= 0.5); kNone otherwise and for DontCare. The heights are strict because the
/// devkit's evaluate_object.cpp ignores a box with height <= MIN_HEIGHT; height = y2 - y1.
KittiDifficulty ComputeKittiDifficulty(const KittiLabel& label);

/// Whether every numeric field of a label (and its score, when set) is finite.
bool KittiLabelIsFinite(const KittiLabel& label);

/// Writes labels in the label_2 format (15 values, 16 when `score` is set) atomically (temporary
/// file + rename). Throws DatasetError naming the file when it cannot be written, and
/// std::invalid_argument for a label that cannot be written (empty type or type with spaces,
/// non-finite value).
void WriteKittiLabels(const std::string& path, const std::vector<KittiLabel>& labels);

/// Width and height from a PNG file's IHDR header. Throws DatasetError for a missing or non-PNG
/// file.
std::pair<int, int> ReadPngSize(const std::string& path);

/// KITTI object dataset at `dataroot` (which holds training/ and/or testing/).
class KittiDataset : public Dataset {
  public:
    /// `options.split` is "training" (default) or "testing". Throws DatasetError when the split's
    /// folders are missing. LoadFrame checks `options.plausibility`: a principal point far outside
    /// the image is an error naming the calib file; a label whose box is impossible (too large,
    /// too far) is skipped and noted in Skipped() and ProcessSkipLog().
    KittiDataset(std::string dataroot, const DatasetOptions& options);
    std::string Name() const override { return "kitti"; }
    std::vector<std::string> SceneNames() const override { return {split_}; }
    size_t NumFrames() const override { return frame_ids_.size(); }
    Frame LoadFrame(size_t index, bool with_points = true) const override;
    const std::vector<std::string>& FrameIds() const { return frame_ids_; }
    /// The split's label folder and a frame's calibration file, as LoadFrame reads them.
    std::string LabelDir() const;
    std::string CalibPath(const std::string& frame_id) const;
    /// The labels LoadFrame skipped so far for impossible boxes (too large, too far).
    const SkipLog& Skipped() const override { return skipped_; }

  private:
    /// Whether the label of line `index` + 1 of `path` (its `box` in the velodyne frame) is
    /// impossible; notes it when it is.
    bool SkipImplausible(const KittiLabel& label, const Box3D& box, const std::string& path,
                         size_t index) const;

    std::string root_;   ///< dataroot/split
    std::string split_;  ///< training | testing
    AnnotationFilter filter_;
    std::vector<std::string> frame_ids_;  ///< sorted ids with a velodyne file
    bool has_labels_ = false;             ///< label_2/ exists (required for "training")
    PlausibilityLimits limits_;
    mutable SkipLog skipped_;
};

}  // namespace frustum3d
