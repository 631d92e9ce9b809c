#!/usr/bin/env bash
# Regenerates tests/data/esf/pcl_reference.bin with PCL 1.13 (see README.md).
#   tools/pcl_esf_reference/generate.sh [BUILD_DIR]   (default: build)
# Needs libpcl-dev (Debian 12), ../shared (KITTI and PandaSet) and a configured frustum3d build.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
work="$build/pcl_esf_reference"
pcl_include=/usr/include/pcl-1.13
if [ ! -f "$pcl_include/pcl/features/impl/esf.hpp" ]; then
    echo "PCL 1.13 headers not found in $pcl_include: apt-get install libpcl-dev" >&2
    exit 1
fi
mkdir -p "$work"

# 1. The clouds, extracted by the test itself so that test and reference share one code path.
cmake --build "$build" --target test_esf
FRUSTUM3D_ESF_DUMP="$work/clouds.bin" "$build/tests/test_esf" \
    --gtest_filter=EsfPclReference.DumpCloudsForTheGenerator

# 2. The generator: -rdynamic exports its time/srand/rand so that they interpose libc's.
g++ -std=c++20 -O2 -Wall -Wextra -I"$pcl_include" -I/usr/include/eigen3 -I"$root/include" \
    "$root/tools/pcl_esf_reference/pcl_esf_reference.cpp" -o "$work/pcl_esf_reference" \
    -rdynamic -lpcl_features -lpcl_search -lpcl_kdtree -lpcl_common -ldl

# 3. PCL's vectors.
"$work/pcl_esf_reference" "$work/clouds.bin" "$root/tests/data/esf/pcl_reference.bin"
ls -l "$root/tests/data/esf/pcl_reference.bin"
