// The "ray" feature block: sin and cos of the frustum ray's bearing from the vehicle's forward
// axis, standardised. In the object frame the cluster no longer shows where it is around the
// vehicle; this gives back the road-direction prior for heading (cars ahead mostly run along the
// road) without the sensor's own axes.

#include <cmath>
#include <stdexcept>

#include "standardized_block.hpp"

namespace frustum3d {
namespace {

class RayBlock final : public detail::StandardizedBlock {
  public:
    std::unique_ptr<FeatureBlock> Clone() const override {
        return std::make_unique<RayBlock>(*this);
    }
    std::string Name() const override { return "ray"; }
    int RawSize() const override { return 2; }

    void Compute(const Points&, const FeatureContext& context, BlockScratch*,
                 Eigen::Ref<Eigen::VectorXd> raw) const override {
        raw[0] = std::sin(context.ego_bearing);
        raw[1] = std::cos(context.ego_bearing);
    }
};

}  // namespace

std::unique_ptr<FeatureBlock> MakeRayBlock(const FeatureConfig&) {
    return std::make_unique<RayBlock>();
}

}  // namespace frustum3d
