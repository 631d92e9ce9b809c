#pragma once
// core-internal: the fitted part of a feature block whose values are standardised (zero mean, unit
// variance on the training objects); derived blocks say what they compute.

#include <stdexcept>
#include <string>

#include "frustum3d/core/features/feature_block.hpp"

namespace frustum3d::detail {

class StandardizedBlock : public FeatureBlock {
  public:
    int OutputSize() const override { return RawSize(); }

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
        if (scaler.features() != RawSize()) {
            throw std::invalid_argument("features: the " + Name() + " scaler does not have " +
                                        std::to_string(RawSize()) + " features");
        }
        scaler_ = std::move(scaler);
    }

  private:
    StandardScaler scaler_;
};

}  // namespace frustum3d::detail
