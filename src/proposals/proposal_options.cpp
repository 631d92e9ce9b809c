#include "frustum3d/proposals/proposal_options.hpp"

namespace frustum3d {

std::vector<OptionSpec> GtProposalOptionTable() {
    const GtProposalConfig defaults;
    return {
        NumberOption("min-depth", "Frustum points must be this far in front of the camera [m]",
                     DefaultNumber(defaults.frustum.min_depth)),
        NumberOption("near-plane",
                     "Ground-truth boxes are clipped to this camera depth before projection [m]",
                     DefaultNumber(defaults.frustum.near_plane)),
        FlagOption("all-cameras",
                   "One proposal per camera that sees an object (default: the camera with the "
                   "largest visible 2D box)"),
    };
}

GtProposalConfig GtProposalConfigOf(const OptionValues& values) {
    GtProposalConfig config;
    config.frustum.min_depth = NumberOf(values, "min-depth", config.frustum.min_depth);
    config.frustum.near_plane = NumberOf(values, "near-plane", config.frustum.near_plane);
    config.all_cameras = FlagOf(values, "all-cameras");
    return config;
}

}  // namespace frustum3d
