// The "shape" feature block: the cluster's L-shape rectangle in bird's-eye view (lshape.hpp), in
// the frame the cluster is in (the object frame: x along the frustum's ray), standardised:
//   sin 2a, cos 2a of the longer edge's direction a (defined mod pi; the learners resolve which
//   end is the front), the longer and shorter extent, the rectangle's centre from the centroid,
//   and its corner nearest the sensor from the centroid (the visible corner: the amodal box puts
//   its near faces there).

#include <cmath>
#include <limits>

#include "frustum3d/core/geometry/lshape.hpp"
#include "standardized_block.hpp"

namespace frustum3d {
namespace {

class ShapeBlock final : public detail::StandardizedBlock {
  public:
    std::unique_ptr<FeatureBlock> Clone() const override {
        return std::make_unique<ShapeBlock>(*this);
    }
    std::string Name() const override { return "shape"; }
    int RawSize() const override { return 8; }

    void Compute(const Points& cluster, const FeatureContext& context, BlockScratch*,
                 Eigen::Ref<Eigen::VectorXd> raw) const override {
        raw.setZero();
        const BevRectangle rect = FitLShape(cluster);
        if (!rect.valid) return;
        const Eigen::Vector2d centroid = cluster.topRows<2>().cast<double>().rowwise().mean();
        const Eigen::Vector2d along(std::cos(rect.heading), std::sin(rect.heading));
        const Eigen::Vector2d across(-along.y(), along.x());
        // The corner nearest the sensor (the ray's origin).
        const Eigen::Vector2d sensor = context.axis.origin.head<2>();
        Eigen::Vector2d nearest = rect.center;
        double best = std::numeric_limits<double>::infinity();
        for (const double s : {-0.5, 0.5}) {
            for (const double t : {-0.5, 0.5}) {
                const Eigen::Vector2d corner =
                    rect.center + s * rect.length * along + t * rect.width * across;
                const double d = (corner - sensor).squaredNorm();
                if (d < best) {
                    best = d;
                    nearest = corner;
                }
            }
        }
        raw << std::sin(2.0 * rect.heading), std::cos(2.0 * rect.heading), rect.length, rect.width,
            (rect.center - centroid).x(), (rect.center - centroid).y(), (nearest - centroid).x(),
            (nearest - centroid).y();
    }
};

}  // namespace

std::unique_ptr<FeatureBlock> MakeShapeBlock(const FeatureConfig&) {
    return std::make_unique<ShapeBlock>();
}

}  // namespace frustum3d
