#!/usr/bin/env bash
# frustum3d build script: installs missing Debian packages, builds (Release), then runs a job.
#
#   ./build.sh demo       build, then run the main job on the embedded default dataset
#   ./build.sh test       build, then run the whole test suite
#   ./build.sh build      build only
#   ./build.sh sanitize [LABEL]  build with ASan + UBSan in build-sanitize/ and run the tests
#                         there (only those of ctest label LABEL when given, e.g. unit)
#   ./build.sh bench      build, then run the benchmarks
#   ./build.sh fuzz [S]   build the libFuzzer harnesses (Clang) in build-fuzz/ and run each for S
#                         seconds (default 60); exits non-zero on a crash (build-fuzz/crashes/)
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")"
job="${1:-demo}"
jobs="$(nproc 2>/dev/null || echo 2)"

packages=(cmake g++ make pkg-config libeigen3-dev libnanoflann-dev libsimdjson-dev libcli11-dev
          nlohmann-json3-dev libsvm-dev libxgboost-dev libgtest-dev libgmock-dev libbenchmark-dev libdeflate-dev
          libopencv-dev pybind11-dev python3-dev python3-numpy)
# The 3D viewer's page is bundled at build time with npm (three.js, esbuild; viewer/). Debian's npm
# brings node; a node from elsewhere (nodesource) already has npm and conflicts with it.
command -v npm >/dev/null 2>&1 || packages+=(npm)

# The fuzz job builds with Clang and its libFuzzer runtime.
fuzz_packages=(clang-14 libfuzzer-14-dev)

# The test job also opens the HTML report in a real browser and runs the Python module's tests,
# frustum3d.distributed's on a Dask LocalCluster and tools/slurm_observe_train.sh's on a Slurm
# the test starts on localhost.
test_packages=(chromium python3-pytest python3-distributed python3-dask python3-xgboost slurm-wlm)

install_missing_packages() {
    local missing=()
    for package in "$@"; do
        dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" ||
            missing+=("$package")
    done
    [ ${#missing[@]} -eq 0 ] && return 0
    echo "build.sh: installing ${missing[*]}" >&2
    local sudo=""
    [ "$(id -u)" -ne 0 ] && sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends \
        "${missing[@]}" >/dev/null
}

# configure_and_build DIR [TARGET] [CMAKE-OPTIONS...]: TARGET "all" builds everything.
configure_and_build() {
    local dir="$1" target="${2:-all}"
    shift $(($# < 2 ? $# : 2))
    cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
    cmake --build "$dir" -j "$jobs" --target "$target"
}

case "$job" in
    test | sanitize) install_missing_packages "${packages[@]}" "${test_packages[@]}" ;;
    fuzz) install_missing_packages "${packages[@]}" "${fuzz_packages[@]}" ;;
    *) install_missing_packages "${packages[@]}" ;;
esac
case "$job" in
    build)
        configure_and_build build
        ;;
    test)
        configure_and_build build
        ctest --test-dir build --output-on-failure -j "$jobs"
        ;;
    sanitize)
        # The Python module is left out: loading it would need libasan preloaded into python3.
        # -O1 without NDEBUG and without debug info: the sanitizers' usual level, Eigen's and the
        # library's asserts on, and about half the compile time of -O3 with instrumentation.
        configure_and_build build-sanitize all -DFRUSTUM3D_SANITIZE=ON -DFRUSTUM3D_BUILD_BENCH=OFF \
            -DFRUSTUM3D_BUILD_PYTHON=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo \
            -DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1
        label=()
        [ -n "${2:-}" ] && label=(-L "$2")
        ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1 \
            ctest --test-dir build-sanitize --output-on-failure -j "$jobs" "${label[@]}"
        ;;
    bench)
        configure_and_build build
        for program in build/bench/bench_*; do
            [ -x "$program" ] && "$program"
        done
        ;;
    fuzz)
        # -O1 with line tables: the sanitizers' and libFuzzer's usual build, and far quicker to
        # compile than -O3 with instrumentation. Only the harnesses and the libraries they need.
        CC=clang-14 CXX=clang++-14 configure_and_build build-fuzz fuzz -DFRUSTUM3D_BUILD_FUZZ=ON \
            -DFRUSTUM3D_BUILD_TESTS=OFF -DFRUSTUM3D_BUILD_BENCH=OFF -DFRUSTUM3D_BUILD_PYTHON=OFF \
            -DCMAKE_BUILD_TYPE=RelWithDebInfo \
            "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only -DNDEBUG"
        tests/fuzz/run_fuzzers.sh build-fuzz "${2:-60}" "${@:3}"
        ;;
    demo)
        configure_and_build build frustum3d  # the CLI only: the demo needs no tests
        # The main job on the embedded default: a synthetic nuScenes-schema dataset (30 scenes of
        # 5 keyframes, each with 4 LiDAR sweeps before it),
        # train on its 21 "train" scenes, evaluate the cars of the 9 "val" scenes (paper tables,
        # report), detect every class on them and score the submission with the official
        # nuScenes metrics.
        out="out/demo"
        rm -rf "$out"
        mkdir -p "$out"
        data=(--dataset nuscenes --dataroot "$out/data" --version v1.0-synth)
        build/frustum3d synth --out "$out/data" --scenes 30 --samples-per-scene 5 --sweeps 4 --seed 1 \
            --threads "$jobs"
        echo
        build/frustum3d info "${data[@]}" --json "$out/info.json" | head -12
        echo
        # One model per class of the simulator's; the paper's tables are for its cars.
        classes=(--classes car,truck,bus,pedestrian,bicycle,traffic_cone,barrier)
        build/frustum3d train "${data[@]}" "${classes[@]}" --split train --out "$out/model.json"
        echo
        build/frustum3d eval "${data[@]}" --classes car --split val --model "$out/model.json" \
            --report "$out/report"
        echo
        build/frustum3d detect "${data[@]}" "${classes[@]}" --split val --model "$out/model.json" \
            --out "$out/submission.json" --report "$out/detect_report"
        echo
        # One val frame in 3D (a build without the viewer says how to enable it; the demo goes on).
        build/frustum3d view "${data[@]}" "${classes[@]}" --split val --model "$out/model.json" \
            --frame 0 --out "$out/frame3d.html" || true
        echo
        echo "demo outputs are in $(pwd)/$out:"
        echo "  data/ (synthetic dataset), info.json, model.json, submission.json (nuScenes results),"
        echo "  report/index.html (paper metrics, plots, gallery), detect_report/index.html"
        echo "  (official nuScenes metrics, precision-recall, frames), frame3d.html (one frame in 3D)"
        ;;
    *)
        echo "usage: $0 [demo|test|build|sanitize [LABEL]|bench|fuzz [SECONDS [TARGET...]]]" >&2
        exit 2
        ;;
esac
