// The "esf" feature block: the ESF descriptor (esf.hpp), min-max scaled, reduced by PCA to k
// components, as the paper does.

#include <stdexcept>
#include <string>

#include "frustum3d/core/feature_block.hpp"
#include "frustum3d/core/pca.hpp"

namespace frustum3d {
namespace {

struct EsfScratch final : BlockScratch {
    EsfWorkspace esf;
    Eigen::VectorXf values;  ///< the float ESF before it is widened into the raw vector
};

class EsfBlock final : public FeatureBlock {
  public:
    EsfBlock(const EsfConfig& esf, int components) : esf_(esf), components_(components) {
        ValidateEsfConfig(esf_);
        if (components_ < 1) {
            throw std::invalid_argument("features: pca_components must be >= 1, got " +
                                        std::to_string(components_));
        }
    }

    std::unique_ptr<FeatureBlock> Clone() const override {
        return std::make_unique<EsfBlock>(*this);
    }
    std::string Name() const override { return "esf"; }
    int RawSize() const override { return EsfSize(esf_); }
    int OutputSize() const override { return components_; }

    std::unique_ptr<BlockScratch> MakeScratch() const override {
        return std::make_unique<EsfScratch>();
    }

    void Compute(const Points& cluster, const FeatureContext&, BlockScratch* scratch,
                 Eigen::Ref<Eigen::VectorXd> raw) const override {
        auto* s = static_cast<EsfScratch*>(scratch);
        if (s->values.size() != RawSize()) s->values.resize(RawSize());
        ComputeEsf(cluster, esf_, &s->esf, s->values);
        raw = s->values.cast<double>();
    }

    void Fit(const Eigen::MatrixXd& raw) override {
        MinMaxScaler scaler;
        scaler.Fit(raw);
        Pca pca;
        // Beyond 20000 rows an even subsample fits the PCA: its 640 x 640 covariance is then as
        // good as settled, and 10^5-10^6 objects cost seconds, not minutes.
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
        // single-sample transforms, without a 640-value temporary.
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
            throw std::invalid_argument(
                "features: the ESF scaler and PCA do not match the configuration");
        }
        scaler_ = std::move(scaler);
        pca_ = std::move(pca);
    }

  private:
    EsfConfig esf_;
    int components_;
    MinMaxScaler scaler_;
    Pca pca_;
};

}  // namespace

std::unique_ptr<FeatureBlock> MakeEsfBlock(const FeatureConfig& config) {
    return std::make_unique<EsfBlock>(config.esf, config.pca_components);
}

}  // namespace frustum3d
