// The "ray" feature block: sin and cos of the frustum ray's bearing from the vehicle's forward
// axis, standardised. In the object frame the cluster no longer shows where it is around the
// vehicle; this gives back the road-direction prior for heading (cars ahead mostly run along the
// road) without the sensor's own axes.

#include <cmath>
#include <stdexcept>

#include "frustum3d/core/feature_block.hpp"

namespace frustum3d {
namespace {

class RayBlock final : public FeatureBlock {
  public:
    std::unique_ptr<FeatureBlock> Clone() const override {
        return std::make_unique<RayBlock>(*this);
    }
    std::string Name() const override { return "ray"; }
    int RawSize() const override { return 2; }
    int OutputSize() const override { return 2; }

    void Compute(const Points&, const FeatureContext& context, BlockScratch*,
                 Eigen::Ref<Eigen::VectorXd> raw) const override {
        raw[0] = std::sin(context.ego_bearing);
        raw[1] = std::cos(context.ego_bearing);
    }

    void Fit(const Eigen::MatrixXd& raw) override {
        StandardScaler scaler;
        scaler.Fit(raw);
        scaler_ = std::move(scaler);
    }
    bool fitted() const override { return scaler_.fitted(); }
    Eigen::MatrixXd Transform(const Eigen::MatrixXd& raw) const override {
        return scaler_.Transform(raw);
    }
    void Transform(const SampleIn& raw, SampleOut out) const override {
        scaler_.Transform(raw, out);
    }

    Parameters Save() const override {
        Parameters p;
        p.vectors["mean"] = scaler_.mean();
        p.vectors["scale"] = scaler_.scale();
        return p;
    }
    void Load(const Parameters& p) override {
        StandardScaler scaler = StandardScaler::FromParameters(p.Vector("mean"), p.Vector("scale"));
        if (scaler.features() != 2) {
            throw std::invalid_argument("features: the ray scaler does not have 2 features");
        }
        scaler_ = std::move(scaler);
    }

  private:
    StandardScaler scaler_;
};

}  // namespace

std::unique_ptr<FeatureBlock> MakeRayBlock(const FeatureConfig&) {
    return std::make_unique<RayBlock>();
}

}  // namespace frustum3d
