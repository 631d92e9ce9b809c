// libFuzzer harness of fuzz::KittiCalib (fuzz_targets.hpp).
#include "fuzz_targets.hpp"

FRUSTUM3D_FUZZ_TARGET(frustum3d::fuzz::KittiCalib)
