#pragma once
// The interactive 3D viewer: one frame's LiDAR points (by height; the frustums' points by
// cluster), ground-truth and predicted boxes with their headings, the frustum wedges and the
// camera images, as one self-contained HTML page (three.js bundled in at build time, see
// viewer/ and docs/VIEWER.md). Nothing in the page fetches anything: it works offline.

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "frustum3d/core/detector/detector.hpp"
#include "frustum3d/datasets/dataset.hpp"
#include "frustum3d/datasets/frame.hpp"
#include "frustum3d/io/option_table.hpp"
#include "frustum3d/proposals/proposal.hpp"
#include "frustum3d/workflows/detect.hpp"

namespace frustum3d {

struct ViewerConfig {
    /// At most this many points go into the page: above it, every frustum point is kept first and
    /// the others are thinned evenly (k of n kept at k * n / room) to fill the rest. 0 = no limit.
    size_t max_points = 100000;
    double wedge_range_m = 60.0;  ///< frustum wedges reach this camera depth [m]
    bool images = true;           ///< camera images (with the proposals drawn) in the side panel
    int image_width_px = 640;     ///< camera images are scaled to this width
    int jpeg_quality = 80;        ///< camera images are JPEG
};

/// One object of the frame: a proposal, its boxes and its point sets.
struct ViewerObject {
    std::string detection_class;
    int camera = 0;                                           ///< index into Frame::cameras
    Box2D box2d;                                              ///< the proposal [px]
    double score = std::numeric_limits<double>::quiet_NaN();  ///< 3D score (NaN: no model)
    double score_2d = 1.0;
    int annotation_index = -1;       ///< the matched ground truth in Frame::annotations, or -1
    std::optional<Box3D> truth;      ///< LiDAR frame
    std::optional<Box3D> predicted;  ///< LiDAR frame (absent without a model)
    bool fallback = false;
    bool empty = false;
    ObjectTrace trace;  ///< frustum / cluster point indices into Frame::points
};

/// The objects of one frame: every proposal of `proposals` is observed (steps 1-3) for its point
/// sets; with a trained detector (`detections`, from DetectFrame on the same frame) the objects
/// are the detections' instead, with their predicted boxes.
std::vector<ViewerObject> ViewerObjectsOf(const Frame& frame, const Detector& detector,
                                          const std::vector<Proposal>& proposals);
std::vector<ViewerObject> ViewerObjectsOf(const Frame& frame, const Detector& detector,
                                          const FrameDetections& detections);

/// The page's data (JSON): points as base64 little-endian Float32 x, y, z and an Int16 cluster
/// code per point (-1 outside every frustum, -2 frustum ground, -3 DBSCAN noise, >= 0 a
/// cluster), the objects with their numbers (3D and BEV IoU, centre error, point counts), ground
/// truth no proposal matched, frustum wedges and the camera images. `frame` needs its points;
/// its camera images are read from disk when `config.images`.
std::string ViewerSceneJson(const Frame& frame, const std::vector<ViewerObject>& objects,
                            const std::string& title, const ViewerConfig& config = {});

/// Whether this build holds the viewer's script (CMake option FRUSTUM3D_BUILD_VIEWER, needs npm).
bool ViewerAvailable();

/// What to do when it does not (names the CMake option).
std::string ViewerUnavailableMessage();

/// A whole HTML page around a scene JSON. Throws std::runtime_error when !ViewerAvailable().
std::string ViewerPage(const std::string& scene_json, const std::string& title);

/// The viewer as a section of another page (the report): a block, the data and the script.
/// Throws std::runtime_error when !ViewerAvailable().
std::string ViewerSection(const std::string& scene_json);

/// `view`'s options beyond the dataset's and its proposals' (option_table.hpp): --model,
/// --sample, --frame, --max-points, --wedge-range, --image-width, --no-images and --out.
std::vector<OptionSpec> ViewOptionTable();

/// What WriteFrameView wrote, for the caller to report.
struct WrittenFrameView {
    size_t index = 0;  ///< the frame's index in the dataset
    std::string token;
    size_t objects = 0, bytes = 0;
    int merged = 0;                       ///< duplicate boxes merged (as detect does)
    std::map<std::string, int> unserved;  ///< proposals per class without a model
};

/// `view`: the frame of --sample (a nuScenes sample token or a KITTI frame id) or --frame
/// (default 0) of `dataset` as a 3D page at --out, with `detector`'s boxes on `propose`'s
/// proposals (`detect` false: the proposals observed alone). Throws std::invalid_argument for a
/// frame the dataset does not have, std::runtime_error when !ViewerAvailable().
WrittenFrameView WriteFrameView(const Dataset& dataset, const Detector& detector, bool detect,
                                const ProposalFunction& propose, const OptionValues& values);

}  // namespace frustum3d
