#pragma once
// The proposal source's named options (--proposals gt|file|dnn and those of the file and dnn
// sources) in one table, and the ProposalSourceOptions they make (option_table.hpp).

#include <string>
#include <vector>

#include "frustum3d/detectors2d/proposal_sources.hpp"
#include "frustum3d/io/option_table.hpp"

namespace frustum3d {

/// `purpose` completes --proposals' help ("2D proposal source " + purpose + ": ...").
std::vector<OptionSpec> ProposalSourceOptionTable(const std::string& purpose);

/// The source's options; `gt` carries the ground-truth proposal settings. Detector proposals are
/// matched to the ground truth (2D IoU >= 0.5) and never cropped (the detector crops). Throws
/// std::invalid_argument for --proposals file without --detections, or dnn without --detector.
ProposalSourceOptions ProposalSourceOptionsOf(const OptionValues& values,
                                              const GtProposalConfig& gt);

}  // namespace frustum3d
