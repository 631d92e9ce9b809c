#pragma once
// The feature vector the regressors see, composed as in the paper:
//   raw features per object (computed once):  [ ESF (10 * bins = 640) | statistics (22) ]
//   fitted on the training split only:        MinMax + PCA(k) on the ESF block,
//                                             Standard on the statistics block
//   final vector (kPaper):                    [ PCA scores (k = 20) | standardised stats (22) ]
// kStatistics keeps only the standardised statistics (22); kEsf only the PCA scores (k), with the
// same min-max scaling before the PCA as kPaper.
//
// The pipeline computes RawFeatures once per object, stacks the training objects' raw vectors as
// rows, calls Fit on them, then Transform on every split. The raw layout is the same for every
// set (RawSize()); blocks a set does not use are left at zero and not computed, which saves the
// ESF's cost for kStatistics. Const methods are thread-safe; use one FeatureWorkspace per thread.

#include "frustum3d/core/esf.hpp"
#include "frustum3d/core/pca.hpp"
#include "frustum3d/core/scaler.hpp"
#include "frustum3d/core/statistics_features.hpp"

namespace frustum3d {

struct FeatureConfig {
    enum class Set {
        kPaper,       ///< ESF -> MinMax -> PCA(k), plus the 22 statistics -> Standard
        kStatistics,  ///< the 22 statistics -> Standard only
        kEsf,         ///< ESF -> MinMax -> PCA(k) only
    };
    Set set = Set::kPaper;  ///< which features feed the regressors
    /// ESF parameters (see esf.hpp). 2000 triplets rather than the original 20000: ~0.25 ms
    /// instead of ~2.5-4 ms per object, and the sampling noise stays ~1 % of the variance of the
    /// PCA scores (bench_features).
    EsfConfig esf{.samples = 2000};
    int pca_components = 20;  ///< PCA components kept of the scaled ESF block (k)
};

/// Per-thread buffers for RawFeatures; no allocation once they have grown.
struct FeatureWorkspace {
    EsfWorkspace esf;
    StatisticsWorkspace statistics;
    Eigen::VectorXf esf_values;  ///< the float ESF before it is widened into the raw vector
};

class FeatureExtractor {
  public:
    /// An unfitted extractor. Throws std::invalid_argument for an invalid ESF configuration or
    /// pca_components < 1 with a set that uses the ESF.
    explicit FeatureExtractor(const FeatureConfig& config = {});

    /// A fitted extractor from serialized parameters. Scalers a set does not use may be left
    /// default-constructed (unfitted). Throws std::invalid_argument when a used one is unfitted
    /// or its sizes do not match the configuration.
    static FeatureExtractor FromParameters(const FeatureConfig& config, MinMaxScaler esf_scaler,
                                           Pca esf_pca, StandardScaler statistics_scaler);

    const FeatureConfig& config() const { return config_; }
    bool UsesEsf() const { return config_.set != FeatureConfig::Set::kStatistics; }
    bool UsesStatistics() const { return config_.set != FeatureConfig::Set::kEsf; }
    int EsfRawSize() const { return EsfSize(config_.esf); }         ///< 10 * bins
    int RawSize() const { return EsfRawSize() + kStatisticsSize; }  ///< ESF + 22
    int StatisticsOffset() const { return EsfRawSize(); }           ///< in the raw vector
    int OutputSize() const;  ///< k + 22 (kPaper), 22 (kStatistics), k (kEsf)

    /// Raw features of one cluster into `raw` (RawSize() values). Does not allocate once the
    /// workspace has grown.
    void RawFeatures(const Points& cluster, FeatureWorkspace* workspace,
                     Eigen::Ref<Eigen::VectorXd> raw) const;
    Eigen::VectorXd RawFeatures(const Points& cluster, FeatureWorkspace* workspace) const;

    /// Fits the scalers and the PCA on the raw features of the training objects (one per row,
    /// RawSize() columns). Throws std::invalid_argument for an empty, non-finite or mis-sized
    /// matrix.
    void Fit(const Eigen::MatrixXd& raw);
    bool fitted() const;

    /// Final features of many objects (one per row). Throws std::logic_error when not fitted,
    /// std::invalid_argument when the column count is not RawSize().
    Eigen::MatrixXd Transform(const Eigen::MatrixXd& raw) const;
    /// Final features of one object into `out` (OutputSize() values). Does not allocate; gives
    /// the same values as the matrix overload up to rounding.
    void Transform(const SampleIn& raw, SampleOut out) const;

    const MinMaxScaler& esf_scaler() const { return esf_scaler_; }
    const Pca& esf_pca() const { return esf_pca_; }
    const StandardScaler& statistics_scaler() const { return statistics_scaler_; }

  private:
    void CheckFitted() const;

    FeatureConfig config_;
    MinMaxScaler esf_scaler_;
    Pca esf_pca_;
    StandardScaler statistics_scaler_;
};

}  // namespace frustum3d
