// libFuzzer harness of fuzz::CocoDetectionFiles (fuzz_targets.hpp).
#include "fuzz_targets.hpp"

FRUSTUM3D_FUZZ_TARGET(frustum3d::fuzz::CocoDetectionFiles)
