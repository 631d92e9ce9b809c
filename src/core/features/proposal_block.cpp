// The "proposal" feature block: what the 2D box says beyond its frustum, standardised: its angular
// width and height, its centre's angles from the optical axis, and whether it is cut by each image
// border. A truncated box holds only part of its object, so the visible points sit off the
// object's centre on the cut side; the learners can shift the box accordingly.

#include "standardized_block.hpp"

namespace frustum3d {
namespace {

class ProposalBlock final : public detail::StandardizedBlock {
  public:
    std::unique_ptr<FeatureBlock> Clone() const override {
        return std::make_unique<ProposalBlock>(*this);
    }
    std::string Name() const override { return "proposal"; }
    int RawSize() const override { return 8; }

    void Compute(const Points&, const FeatureContext& context, BlockScratch*,
                 Eigen::Ref<Eigen::VectorXd> raw) const override {
        const Box2D& a = context.box_angles;
        raw << a.x2 - a.x1, a.y2 - a.y1, 0.5 * (a.x1 + a.x2), 0.5 * (a.y1 + a.y2),
            double(context.truncated_left), double(context.truncated_right),
            double(context.truncated_top), double(context.truncated_bottom);
    }
};

}  // namespace

std::unique_ptr<FeatureBlock> MakeProposalBlock(const FeatureConfig&) {
    return std::make_unique<ProposalBlock>();
}

}  // namespace frustum3d
