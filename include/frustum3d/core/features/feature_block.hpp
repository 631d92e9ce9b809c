#pragma once
// Step 3's feature blocks. A feature set is a list of named blocks; each one computes its raw
// values from a cluster once per object, fits its own scaler / reducer on the training objects'
// raw values, transforms raw values into the values the learners see, and saves its fitted state
// as Parameters. Blocks register by name in feature_blocks.cpp: "esf" (ESF -> MinMax -> PCA(k)),
// "grid" (BEV occupancy and height grid -> MinMax -> PCA(k)), "statistics" (the paper's 22
// statistics -> Standard), "ray" (sin and cos of the ray's bearing from the vehicle's forward
// axis -> Standard: the road-direction prior for heading), "shape" and "proposal".

#include <memory>
#include <string>
#include <vector>

#include "frustum3d/core/features/esf.hpp"
#include "frustum3d/core/learners/parameters.hpp"
#include "frustum3d/core/learners/scaler.hpp"
#include "frustum3d/core/segmentation/cluster_choice.hpp"

namespace frustum3d {

/// "grid": the cluster's bird's-eye-view occupancy and height grid around its centroid.
struct BevGridConfig {
    int cells = 8;            ///< cells along each side, in [1, 64]: 2 cells^2 raw values
    double cell_size = 0.75;  ///< [m]: 8 x 0.75 m covers a car at any heading
};

struct FeatureConfig {
    /// Blocks in the order of their values (names of FeatureBlockNames()): the BEV grid (the
    /// paper's ESF costs far more for the same accuracy, docs/ACCURACY.md), the paper's
    /// statistics, the ray's bearing. The paper's are "esf", "statistics"
    /// (DetectorConfig::Paper()); "shape" and "proposal" are options.
    std::vector<std::string> blocks = {"grid", "statistics", "ray"};
    /// "esf": its parameters (esf.hpp). 2000 triplets rather than the original 20000: a tenth of
    /// the time, and the sampling noise stays small against the variance of the PCA scores
    /// (bench_features).
    EsfConfig esf{.samples = 2000};
    BevGridConfig grid;       ///< "grid": its cells
    int pca_components = 20;  ///< "esf", "grid": PCA components kept of the min-max scaled values
};

/// What a block may know of the object besides its points.
struct FeatureContext {
    FrustumAxis axis;          ///< the frustum's central ray, in the frame the cluster is in
    double ego_bearing = 0.0;  ///< the ray's bearing from the vehicle's forward axis [rad]
    /// The 2D proposal as angles from the camera's optical axis [rad] (x right, y down) and
    /// whether it touches each image border (a truncated object extends beyond it).
    Box2D box_angles;
    bool truncated_left = false, truncated_right = false;
    bool truncated_top = false, truncated_bottom = false;
};

/// One thread's buffers of one block (blocks derive their own).
struct BlockScratch {
    virtual ~BlockScratch() = default;
};

class FeatureBlock {
  public:
    virtual ~FeatureBlock() = default;
    virtual std::unique_ptr<FeatureBlock> Clone() const = 0;
    virtual std::string Name() const = 0;
    virtual int RawSize() const = 0;
    virtual int OutputSize() const = 0;

    /// This block's per-thread buffers (nullptr when it needs none).
    virtual std::unique_ptr<BlockScratch> MakeScratch() const { return nullptr; }
    /// Raw values of one cluster into `raw` (RawSize() values); no allocation once `scratch`
    /// has grown. Throws std::invalid_argument for non-finite points.
    virtual void Compute(const Points& cluster, const FeatureContext& context,
                         BlockScratch* scratch, Eigen::Ref<Eigen::VectorXd> raw) const = 0;

    /// Fits on the training objects' raw values (rows = objects, RawSize() columns, finite).
    virtual void Fit(const Eigen::MatrixXd& raw) = 0;
    virtual bool fitted() const = 0;
    /// Output values of many objects (rows) and of one.
    virtual Eigen::MatrixXd Transform(const Eigen::MatrixXd& raw) const = 0;
    virtual void Transform(const SampleIn& raw, SampleOut out) const = 0;

    /// The fitted state, for model files, and back. Load throws std::invalid_argument for
    /// missing parameters or sizes that do not match the block's configuration.
    virtual Parameters Save() const = 0;
    virtual void Load(const Parameters& parameters) = 0;
};

/// The registered block names.
std::vector<std::string> FeatureBlockNames();

/// An unfitted block. Throws std::invalid_argument for an unknown name (naming the known ones) or
/// an invalid configuration.
std::unique_ptr<FeatureBlock> MakeFeatureBlock(const std::string& name,
                                               const FeatureConfig& config);

}  // namespace frustum3d
