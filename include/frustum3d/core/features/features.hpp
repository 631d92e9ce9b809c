#pragma once
// The feature vector the learners see: the concatenation of the configured feature blocks
// (feature_block.hpp), composed as in the paper by default:
//   raw features per object (computed once):  [ ESF (10 * bins = 640) | statistics (22) ]
//   fitted on the training split only:        MinMax + PCA(k) on the ESF block,
//                                             Standard on the statistics block
//   final vector:                             [ PCA scores (k = 20) | standardised stats (22) ]
//
// The pipeline computes RawFeatures once per object, stacks the training objects' raw vectors as
// rows, calls Fit on them, then Transform on every split. The raw layout is the blocks' raw
// values in order (RawSize()). Const methods are thread-safe; use one FeatureWorkspace per thread.

#include <memory>
#include <string>
#include <vector>

#include "frustum3d/core/features/feature_block.hpp"

namespace frustum3d {

/// The blocks of a --features value: "paper" (esf, statistics) or block names separated by
/// commas. Throws std::invalid_argument for an unknown name, a repeated one or none.
std::vector<std::string> FeatureBlocksOf(const std::string& spec);

/// Per-thread buffers for RawFeatures, one per block, made on first use; no allocation once they
/// have grown.
struct FeatureWorkspace {
    std::vector<std::string> names;  ///< the blocks the scratch below was made for
    std::vector<std::unique_ptr<BlockScratch>> blocks;
};

class FeatureExtractor {
  public:
    /// An unfitted extractor. Throws std::invalid_argument for an unknown or repeated block, no
    /// block, or an invalid block configuration.
    explicit FeatureExtractor(const FeatureConfig& config = {});
    FeatureExtractor(const FeatureExtractor& other);
    FeatureExtractor& operator=(const FeatureExtractor& other);
    FeatureExtractor(FeatureExtractor&&) = default;
    FeatureExtractor& operator=(FeatureExtractor&&) = default;

    /// A fitted extractor from each block's saved Parameters (model files). Throws
    /// std::invalid_argument when the count or a block's parameters do not match.
    static FeatureExtractor FromParameters(const FeatureConfig& config,
                                           const std::vector<Parameters>& blocks);

    const FeatureConfig& config() const { return config_; }
    int NumBlocks() const { return int(blocks_.size()); }
    const FeatureBlock& block(int i) const { return *blocks_[size_t(i)]; }
    int RawOffset(int i) const { return raw_offsets_[size_t(i)]; }  ///< of block i in raw
    int RawSize() const { return raw_offsets_.back(); }
    int OutputSize() const { return output_offsets_.back(); }

    /// Raw features of one cluster into `raw` (RawSize() values). Does not allocate once the
    /// workspace has grown.
    void RawFeatures(const Points& cluster, FeatureWorkspace* workspace,
                     Eigen::Ref<Eigen::VectorXd> raw, const FeatureContext& context = {}) const;
    Eigen::VectorXd RawFeatures(const Points& cluster, FeatureWorkspace* workspace,
                                const FeatureContext& context = {}) const;

    /// Fits every block on the raw features of the training objects (one per row, RawSize()
    /// columns). Throws std::invalid_argument for an empty, non-finite or mis-sized matrix.
    void Fit(const Eigen::MatrixXd& raw);
    bool fitted() const;

    /// Final features of many objects (one per row). Throws std::logic_error when not fitted,
    /// std::invalid_argument when the column count is not RawSize().
    Eigen::MatrixXd Transform(const Eigen::MatrixXd& raw) const;
    /// Final features of one object into `out` (OutputSize() values). Does not allocate; gives
    /// the same values as the matrix overload up to rounding.
    void Transform(const SampleIn& raw, SampleOut out) const;

  private:
    void CheckFitted() const;

    FeatureConfig config_;
    std::vector<std::unique_ptr<FeatureBlock>> blocks_;
    std::vector<int> raw_offsets_{0};     ///< block i's raw values start here; last = RawSize
    std::vector<int> output_offsets_{0};  ///< block i's output values start here
};

}  // namespace frustum3d
