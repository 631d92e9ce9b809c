// The "esf" feature block: the ESF descriptor (esf.hpp), min-max scaled, reduced by PCA to k
// components, as the paper does.

#include "reduced_block.hpp"

namespace frustum3d {
namespace {

struct EsfScratch final : BlockScratch {
    EsfWorkspace esf;
    Eigen::VectorXf values;  ///< the float ESF before it is widened into the raw vector
};

class EsfBlock final : public detail::ReducedBlock {
  public:
    EsfBlock(const EsfConfig& esf, int components) : ReducedBlock(components), esf_(esf) {
        ValidateEsfConfig(esf_);
    }

    std::unique_ptr<FeatureBlock> Clone() const override {
        return std::make_unique<EsfBlock>(*this);
    }
    std::string Name() const override { return "esf"; }
    int RawSize() const override { return EsfSize(esf_); }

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

  private:
    EsfConfig esf_;
};

}  // namespace

std::unique_ptr<FeatureBlock> MakeEsfBlock(const FeatureConfig& config) {
    return std::make_unique<EsfBlock>(config.esf, config.pca_components);
}

}  // namespace frustum3d
