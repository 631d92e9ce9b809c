#include "frustum3d/detectors2d/proposal_sources.hpp"

#include <stdexcept>

namespace frustum3d {

ProposalKind ParseProposalKind(const std::string& name) {
    if (name == "gt") return ProposalKind::kGroundTruth;
    if (name == "file") return ProposalKind::kFile;
    if (name == "dnn") return ProposalKind::kDnn;
    throw std::invalid_argument("unknown proposal source '" + name +
                                "' (expected gt, file or dnn)");
}

std::unique_ptr<ProposalSource> MakeProposalSource(const ProposalSourceOptions& options) {
    switch (options.kind) {
        case ProposalKind::kGroundTruth:
            return std::make_unique<GtProposalSource>(options.gt);
        case ProposalKind::kFile:
            return std::make_unique<FileProposalSource>(
                options.file, ClassMap::FromSpec(options.class_map), options.detections);
        case ProposalKind::kDnn:
            return std::make_unique<DnnProposalSource>(
                options.dnn, ClassMap::FromSpec(options.class_map), options.detections);
    }
    throw std::invalid_argument("unknown proposal source kind");
}

}  // namespace frustum3d
