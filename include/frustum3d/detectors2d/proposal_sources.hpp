#pragma once
// The proposal sources behind one factory: ground truth, detection files, a 2D detector.

#include <memory>
#include <string>

#include "frustum3d/detectors2d/yolo.hpp"
#include "frustum3d/proposals/detection_files.hpp"
#include "frustum3d/proposals/proposal_source.hpp"

namespace frustum3d {

enum class ProposalKind {
    kGroundTruth,  ///< "gt": projected ground-truth boxes
    kFile,         ///< "file": a KITTI directory or COCO JSON of 2D detections
    kDnn,          ///< "dnn": a YOLO model on the camera images
};

/// "gt" | "file" | "dnn". Throws std::invalid_argument for another name.
ProposalKind ParseProposalKind(const std::string& name);

struct ProposalSourceOptions {
    ProposalKind kind = ProposalKind::kGroundTruth;  ///< which source
    GtProposalConfig gt;                             ///< kGroundTruth
    DetectionFileOptions file;                       ///< kFile: path and format
    Detector2DConfig dnn;                            ///< kDnn: model, thresholds, threads
    std::string class_map;  ///< kFile, kDnn: "name=class,..." applied to ClassMap::Defaults()
    DetectionProposalConfig detections;  ///< kFile, kDnn: score floor, crop, ground-truth match
};

/// The configured source. Throws DatasetError for a missing or damaged file or model and
/// std::invalid_argument for a bad class map or configuration.
std::unique_ptr<ProposalSource> MakeProposalSource(const ProposalSourceOptions& options);

}  // namespace frustum3d
