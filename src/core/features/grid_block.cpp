// The "grid" feature block: a bird's-eye-view picture of the cluster. Around the points' BEV
// centroid, a square of cells x cells cells (in the frame the points are in: the object frame by
// default, the ray along +x) holds each cell's share of the points and the height of its highest
// point; min-max scaled and reduced by PCA to k components, as the ESF is. It sees what the ESF
// sees of a car's outline (which faces the LiDAR hit, how long and wide the visible part is, where
// it is tall) in one pass over the points, at a fraction of the ESF's cost for the same accuracy
// (docs/ACCURACY.md).

#include <cmath>
#include <stdexcept>
#include <string>

#include "reduced_block.hpp"

namespace frustum3d {
namespace {

class GridBlock final : public detail::ReducedBlock {
  public:
    GridBlock(const BevGridConfig& grid, int components) : ReducedBlock(components), grid_(grid) {
        if (grid_.cells < 1 || grid_.cells > 64 || !(grid_.cell_size > 0.0) ||
            !std::isfinite(grid_.cell_size)) {
            throw std::invalid_argument(
                "features: grid cells must be in [1, 64] and the cell size > 0, got " +
                std::to_string(grid_.cells) + " and " + std::to_string(grid_.cell_size));
        }
    }

    std::unique_ptr<FeatureBlock> Clone() const override {
        return std::make_unique<GridBlock>(*this);
    }
    std::string Name() const override { return "grid"; }
    int RawSize() const override { return 2 * grid_.cells * grid_.cells; }

    void Compute(const Points& cluster, const FeatureContext&, BlockScratch*,
                 Eigen::Ref<Eigen::VectorXd> raw) const override {
        raw.setZero();
        const Eigen::Index n = cluster.cols();
        if (n == 0) return;
        if (!cluster.allFinite()) throw std::invalid_argument("grid: non-finite point coordinates");
        const Eigen::Vector2d centre = cluster.topRows<2>().cast<double>().rowwise().mean();
        const int cells = grid_.cells;
        const double half = 0.5 * cells * grid_.cell_size;
        const double to_cell = 1.0 / grid_.cell_size;
        const double share = 1.0 / double(n);
        // Heights start at 0 (an empty cell): below-ground points do not lower a cell.
        double* counts = raw.data();
        double* heights = raw.data() + cells * cells;
        for (Eigen::Index i = 0; i < n; ++i) {
            const double u = (double(cluster(0, i)) - centre.x() + half) * to_cell;
            const double v = (double(cluster(1, i)) - centre.y() + half) * to_cell;
            if (!(u >= 0.0 && v >= 0.0 && u < cells && v < cells)) continue;
            const int cell = int(u) * cells + int(v);
            counts[cell] += share;
            heights[cell] = std::max(heights[cell], double(cluster(2, i)));
        }
    }

  private:
    BevGridConfig grid_;
};

}  // namespace

std::unique_ptr<FeatureBlock> MakeGridBlock(const FeatureConfig& config) {
    return std::make_unique<GridBlock>(config.grid, config.pca_components);
}

}  // namespace frustum3d
