#pragma once
// 2D detections from files: KITTI 2D detection files (one per image) and COCO-style results JSON.
//
// KITTI: `<dir>/<key>.txt`, one detection per line in the label_2 layout (type, truncation,
// occlusion, alpha, x1 y1 x2 y2, h w l x y z ry, score); only type, box and score are used (a line
// of 15 values has score 1). The key is the camera's token (the KITTI frame id, a nuScenes
// sample_data token) or else the image file's name without extension.
//
// COCO: one JSON array of {"image_id" | "file_name" | "sample_data_token", "category_id" |
// "category_name", "bbox": [x, y, w, h], "score"}. An image is matched by its file name (the
// basename of CameraView::image_path, with or without extension), by its token
// (CameraView::token), or, for a numeric image_id, by the number in the token or file name
// (image_id 8 is KITTI frame "000008"). category_id is a COCO category id (1..90).

#include <cstddef>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "frustum3d/proposals/proposal_source.hpp"

namespace frustum3d {

enum class DetectionFileFormat {
    kAuto,      ///< a directory is KITTI, a file is COCO JSON
    kKitti,     ///< directory of <key>.txt
    kCocoJson,  ///< one results JSON
};

/// "auto" | "kitti" | "coco". Throws std::invalid_argument for another name.
DetectionFileFormat ParseDetectionFileFormat(const std::string& name);

/// The detections of one KITTI 2D detection file. Throws DatasetError naming the file (and line)
/// for a missing file or a malformed line (ReadKittiLabels). With `skipped`, a line with an
/// impossible box or score (x2 <= x1, y2 <= y1, score outside [0, 1]) is left out and its problem
/// appended there; without, it is an error too.
std::vector<Detection2D> ReadKittiDetections(const std::string& path,
                                             std::vector<std::string>* skipped = nullptr);

/// Writes detections as a KITTI 2D detection file (unused fields -1 / -1000 / -10) atomically.
/// Throws std::invalid_argument for a label with spaces or a non-finite value.
void WriteKittiDetections(const std::string& path, const std::vector<Detection2D>& detections);

/// COCO results JSON, keyed by image: what ReadCocoDetections returns.
struct CocoDetections {
    std::string path;  ///< the file read
    /// image key (file name, token, or the number of a numeric key without leading zeros) ->
    /// detections
    std::map<std::string, std::vector<Detection2D>> by_image;
    /// the problem of each entry left out (a box of width or height 0), one per entry
    std::vector<std::string> skipped;
};

/// The largest COCO results JSON read [bytes]: 128 MiB, about 1.4 M detections of ~90 bytes (100
/// boxes an image for 14 000 images). The parsed JSON takes about 6 bytes of memory a byte of
/// text, so at most ~800 MiB.
inline constexpr size_t kMaxCocoDetectionsBytes = size_t(128) << 20;

/// Reads a COCO results JSON. Throws DatasetError naming the file for a missing file, malformed
/// JSON, a file larger than kMaxCocoDetectionsBytes, or an entry (by index) without an image, a
/// class or a valid bbox [x, y, w, h] with w, h >= 0, or with a score outside [0, 1]. A category_id
/// with no COCO category is an error. An entry whose box has width or height 0 is left out and
/// counted in `skipped`.
CocoDetections ReadCocoDetections(const std::string& path);

/// The same from the file's text in memory; `path` stands for the file in error messages.
CocoDetections ParseCocoDetections(const std::string& text, const std::string& path);

/// One image's entries for WriteCocoDetections.
struct CocoImageDetections {
    std::string image_key;  ///< written as "file_name" (or "sample_data_token", see below)
    std::vector<Detection2D> detections;
};

/// Writes a COCO results JSON atomically: "file_name" (or "sample_data_token" when
/// `key_is_token`), "category_name" and, for a COCO name, "category_id", "bbox", "score".
void WriteCocoDetections(const std::string& path, const std::vector<CocoImageDetections>& images,
                         bool key_is_token = false);

/// The key under which ReadCocoDetections files an image name or id: digits lose leading zeros
/// ("000008" -> "8"), anything else is kept.
std::string NormalizeImageKey(const std::string& key);

struct DetectionFileOptions {
    std::string path;                                         ///< KITTI directory or COCO JSON file
    DetectionFileFormat format = DetectionFileFormat::kAuto;  ///< how `path` is read
    bool missing_is_empty = false;  ///< KITTI: an image without a file has no detections (else
                                    ///< an error naming the file it looked for)
};

/// Proposals read from a detection file or directory. Thread-safe. Detections skipped by design
/// (an impossible box or score in a KITTI file, a box of size 0 in a COCO file, a box wholly
/// outside its image) are counted per file for SkippedSummary.
class FileProposalSource : public ProposalSource {
  public:
    /// Reads a COCO JSON at once (a KITTI directory is read per frame). Throws DatasetError for a
    /// missing path or a damaged file.
    FileProposalSource(DetectionFileOptions options, ClassMap classes,
                       DetectionProposalConfig config = {});
    std::string Name() const override { return "file"; }
    std::vector<Proposal> Propose(const Frame& frame) const override;
    /// COCO: every image of the file must be a camera of some frame of the dataset; throws
    /// DatasetError naming the file and the first unknown image otherwise. KITTI: every camera
    /// of the dataset must have its file unless missing_is_empty.
    void CheckDataset(const Dataset& dataset) const override;

    /// One line per file whose detections were skipped in the frames read so far: "dropped 3
    /// detections of DIR/000004.txt: 2 x2 <= x1 (bbox right <= bbox left), 1 entirely outside
    /// the image". A frame read twice counts once.
    std::vector<std::string> SkippedSummary() const override;

    /// The raw detections of each camera of a frame (before class mapping), without the skipped
    /// ones.
    std::vector<std::vector<Detection2D>> ReadFrame(const Frame& frame) const;

  private:
    std::string KittiPath(const CameraView& view, bool* exists) const;
    /// Records the problems of the detections of `file` skipped in `unit` (a frame's camera).
    void NoteSkipped(const std::string& file, const std::string& unit,
                     const std::vector<std::string>& problems) const;

    DetectionFileOptions options_;
    ClassMap classes_;
    DetectionProposalConfig config_;
    CocoDetections coco_;
    mutable std::mutex skipped_mutex_;
    /// file -> unit -> problem -> count
    mutable std::map<std::string, std::map<std::string, std::map<std::string, int>>> skipped_;
};

}  // namespace frustum3d
