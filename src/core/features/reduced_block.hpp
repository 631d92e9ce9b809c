#pragma once
// core-internal: the fitted part of a feature block whose many raw values (a descriptor's bins or
// cells) are min-max scaled and reduced by PCA to k components, as the paper does for the ESF;
// derived blocks say what they compute.

#include <stdexcept>
#include <string>

#include "frustum3d/core/features/feature_block.hpp"
#include "frustum3d/core/learners/pca.hpp"

namespace frustum3d::detail {

class ReducedBlock : public FeatureBlock {
  public:
    explicit ReducedBlock(int components) : components_(components) {
        if (components_ < 1) {
            throw std::invalid_argument("features: pca_components must be >= 1, got " +
                                        std::to_string(components_));
        }
    }

    int OutputSize() const override { return components_; }

    void Fit(const Eigen::MatrixXd& raw) override {
        MinMaxScaler scaler;
        scaler.Fit(raw);
        Pca pca;
        // Beyond 20000 rows an even subsample fits the PCA: its covariance is then as good as
        // settled, and 10^5-10^6 objects cost seconds, not minutes.
        constexpr Eigen::Index kPcaMaxRows = 20000;
        if (raw.rows() > kPcaMaxRows) {
            const Eigen::Index stride = (raw.rows() + kPcaMaxRows - 1) / kPcaMaxRows;
            Eigen::MatrixXd subsample((raw.rows() + stride - 1) / stride, raw.cols());
            for (Eigen::Index r = 0; r < subsample.rows(); ++r)
                subsample.row(r) = raw.row(r * stride);
            pca.Fit(scaler.Transform(subsample), components_);
        } else {
            pca.Fit(scaler.Transform(raw), components_);
        }
        scaler_ = std::move(scaler);
        pca_ = std::move(pca);
    }
    bool fitted() const override { return scaler_.fitted() && pca_.fitted(); }

    Eigen::MatrixXd Transform(const Eigen::MatrixXd& raw) const override {
        return pca_.Transform(scaler_.Transform(raw));
    }

    void Transform(const SampleIn& raw, SampleOut out) const override {
        // MinMax and PCA fused column by column: the same arithmetic as chaining the two
        // single-sample transforms, without a temporary of the raw size.
        out.setZero();
        const Eigen::VectorXd& lo = scaler_.data_min();
        const Eigen::VectorXd& scale = scaler_.scale();
        const Eigen::VectorXd& mean = pca_.mean();
        const Eigen::MatrixXd& components = pca_.components();
        for (Eigen::Index j = 0; j < raw.size(); ++j) {
            const double scaled = (raw[j] - lo[j]) * scale[j];
            out += components.col(j) * (scaled - mean[j]);
        }
    }

    Parameters Save() const override {
        Parameters p;
        p.vectors["data_min"] = scaler_.data_min();
        p.vectors["data_max"] = scaler_.data_max();
        p.vectors["pca_mean"] = pca_.mean();
        p.matrices["pca_components"] = pca_.components();
        p.vectors["explained_variance"] = pca_.explained_variance();
        return p;
    }

    void Load(const Parameters& p) override {
        MinMaxScaler scaler =
            MinMaxScaler::FromParameters(p.Vector("data_min"), p.Vector("data_max"));
        Pca pca = Pca::FromParameters(p.Vector("pca_mean"), p.Matrix("pca_components"),
                                      p.Vector("explained_variance"));
        if (scaler.features() != RawSize() || pca.features() != RawSize() ||
            pca.components_count() != components_) {
            throw std::invalid_argument("features: the " + Name() +
                                        " scaler and PCA do not match the configuration");
        }
        scaler_ = std::move(scaler);
        pca_ = std::move(pca);
    }

  private:
    int components_;
    MinMaxScaler scaler_;
    Pca pca_;
};

}  // namespace frustum3d::detail
