// libFuzzer harness of fuzz::ModelFiles (fuzz_targets.hpp). With FRUSTUM3D_FUZZ_WRITE_SEEDS=DIR it
// first writes valid models there as seeds.
#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    if (const char* seeds = std::getenv("FRUSTUM3D_FUZZ_WRITE_SEEDS"); seeds != nullptr) {
        frustum3d::fuzz::WriteModelSeeds(seeds);
    }
    return 0;
}

FRUSTUM3D_FUZZ_TARGET(frustum3d::fuzz::ModelFiles)
