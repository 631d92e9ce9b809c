#pragma once
// The ground-truth proposals' named options (--min-depth, --near-plane, --all-cameras) in one
// table, and the GtProposalConfig they make (option_table.hpp).

#include <vector>

#include "frustum3d/io/option_table.hpp"
#include "frustum3d/proposals/proposal.hpp"

namespace frustum3d {

std::vector<OptionSpec> GtProposalOptionTable();

/// GtProposalConfig{} with the options given.
GtProposalConfig GtProposalConfigOf(const OptionValues& values);

}  // namespace frustum3d
