#include "frustum3d/datasets/dataset.hpp"

#include <stdexcept>

#include "frustum3d/datasets/kitti.hpp"
#include "frustum3d/datasets/nuscenes.hpp"

namespace frustum3d {

std::unique_ptr<Dataset> OpenDataset(const std::string& name, const std::string& dataroot,
                                     const DatasetOptions& options) {
    if (name == "kitti") return std::make_unique<KittiDataset>(dataroot, options);
    if (name == "nuscenes") return std::make_unique<NuScenesDataset>(dataroot, options);
    throw std::invalid_argument("unknown dataset '" + name + "' (expected kitti or nuscenes)");
}

}  // namespace frustum3d
