#!/usr/bin/env bash
# Runs the libFuzzer harnesses of BUILD_DIR one after the other, SECONDS each, and prints one line
# per target: "fuzz TARGET: N runs, C crashes (R runs/s)". Exits non-zero when a target crashed
# (a crash, leak, UB, OOM or timeout); its reproducer is in BUILD_DIR/crashes/TARGET/.
#
#   tests/fuzz/run_fuzzers.sh BUILD_DIR SECONDS [TARGET...]   (default: every fuzz_* program)
#
# Corpora: BUILD_DIR/corpus/TARGET (kept between runs) seeded from tests/fuzz/corpus/TARGET, from
# ../shared (read in place, never copied into the repository) and from the valid inputs the folder
# and model harnesses write (FRUSTUM3D_FUZZ_WRITE_SEEDS).
#
# A campaign (docs/RELIABILITY.md): FRUSTUM3D_FUZZ_RUNS=N stops each target after N executions
# (or SECONDS, whichever comes first); FRUSTUM3D_FUZZ_MERGE=1 then merges what the run found into
# tests/fuzz/corpus/TARGET (-merge=1 -use_counters=0: only inputs that add edges), which CI's
# short runs and the FuzzCorpus test start from. The summary adds the coverage (libFuzzer's cov,
# the edges, and ft, the features).
# FRUSTUM3D_FUZZ_SHARED_SEEDS=0 leaves out the seeds from ../shared: a campaign whose corpus is
# kept must not grow it from real data (its licences; nothing of ../shared enters the repository).
set -uo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/../.."
build="$1"
seconds="$2"
shift 2
shared="../shared/data"
here="tests/fuzz"

targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
    for program in "$build"/tests/fuzz/fuzz_*; do
        [ -x "$program" ] && targets+=("$(basename "$program" | sed 's/^fuzz_//')")
    done
fi

# Seeds from ../shared for TARGET into DIR (the nuScenes tables with their selector byte).
shared_seeds() {
    local target="$1" dir="$2"
    mkdir -p "$dir"
    [ -d "$shared" ] && [ "${FRUSTUM3D_FUZZ_SHARED_SEEDS:-1}" = 1 ] || return 0
    case "$target" in
        kitti_labels) cp "$shared"/kitti/training/label_2/*.txt "$dir"/ 2>/dev/null ;;
        kitti_calib) cp "$shared"/kitti/training/calib/*.txt "$dir"/ 2>/dev/null ;;
        points)
            for file in "$shared"/kitti/training/velodyne/00000[0-2].bin \
                "$shared"/nuscenes-sample/samples/LIDAR_TOP/*.pcd.bin; do
                [ -f "$file" ] && head -c 65536 "$file" >"$dir/$(basename "$file")"
            done
            ;;
        darknet_cfg) cp ../shared/models/*/*.cfg "$dir"/ 2>/dev/null ;;
        nuscenes_tables)
            local tables=(sensor calibrated_sensor log scene sample category attribute visibility
                          instance sample_data ego_pose sample_annotation splits)
            for version in nuscenes-sample/v1.0-sample nuscenes-pandaset/v1.0-pandaset; do
                for i in "${!tables[@]}"; do
                    local file="$shared/$version/${tables[$i]}.json"
                    [ -f "$file" ] && [ "$(stat -c %s "$file")" -le 262144 ] || continue
                    { printf "\\x$(printf %02x "$i")"; cat "$file"; } \
                        >"$dir/$(dirname "$version")-${tables[$i]}"
                done
            done
            ;;
    esac
    return 0
}

failed=0
summary=()
for target in "${targets[@]}"; do
    program="$build/tests/fuzz/fuzz_$target"
    corpus="$build/corpus/$target"
    seeds="$build/seeds/$target"
    crashes="$build/crashes/$target"
    log="$build/logs/$target.log"
    rm -rf "$seeds" "$crashes"  # a reproducer of an earlier run is a regression test by now
    mkdir -p "$corpus" "$crashes" "$(dirname "$log")"
    shared_seeds "$target" "$seeds"
    # The folder and model harnesses write their valid inputs (on the first, empty, input).
    FRUSTUM3D_FUZZ_WRITE_SEEDS="$seeds" "$program" -runs=1 >/dev/null 2>&1
    options=(-max_total_time="$seconds" -rss_limit_mb=2048 -malloc_limit_mb=2048 -timeout=30
             -print_final_stats=1 -artifact_prefix="$crashes/")
    [ -n "${FRUSTUM3D_FUZZ_RUNS:-}" ] && options+=(-runs="$FRUSTUM3D_FUZZ_RUNS")
    case "$target" in
        points) options+=(-max_len=65536) ;;
        nuscenes_tables) options+=(-max_len=262144 -dict="$here/json.dict") ;;
        model_file) options+=(-max_len=65536 -dict="$here/json.dict") ;;
        nuscenes_submission | coco_detections | observation_store)
            options+=(-max_len=16384 -dict="$here/json.dict") ;;
    esac
    echo "fuzz $target: running for $seconds s (log: $log)" >&2
    "$program" "${options[@]}" "$corpus" "$seeds" "$here/corpus/$target" >"$log" 2>&1
    status=$?
    runs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)"
    rate="$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)"
    if [ -z "$runs" ]; then  # no final stats (a crash): the last status line
        runs="$(grep -o '^#[0-9]*' "$log" | tail -1 | tr -d '#')"
        rate="$(grep -o 'exec/s: [0-9]*' "$log" | tail -1 | sed 's/exec\/s: //')"
    fi
    coverage="$(grep -oE 'cov: [0-9]+ ft: [0-9]+' "$log" | tail -1)"
    # A slow unit (over 10 s, libFuzzer's report) is no crash: on a loaded machine any input can
    # be; -timeout catches the inputs that hang.
    found="$(find "$crashes" -type f ! -name 'slow-unit-*' | wc -l)"
    slow="$(find "$crashes" -type f -name 'slow-unit-*' | wc -l)"
    [ "$slow" -ne 0 ] && echo "fuzz $target: $slow slow unit(s) in $crashes/ (not counted)" >&2
    if [ "$status" -ne 0 ] && [ "$found" -eq 0 ]; then found=1; fi
    [ "$found" -ne 0 ] && failed=1
    summary+=("fuzz $target: ${runs:-0} runs, $found crashes (${rate:-0} runs/s; ${coverage:-cov: ?})")
    if [ "${FRUSTUM3D_FUZZ_MERGE:-0}" = 1 ] && [ "$found" -eq 0 ]; then
        mkdir -p "$here/corpus/$target"
        merge_options=()
        for option in "${options[@]}"; do
            case "$option" in -max_len=* | -rss_limit_mb=* | -malloc_limit_mb=* | -timeout=*)
                merge_options+=("$option") ;;
            esac
        done
        # By edge coverage only (no hit counters): far fewer files for the same edges.
        "$program" -merge=1 -use_counters=0 "${merge_options[@]}" "$here/corpus/$target" "$corpus" \
            >"$build/logs/$target.merge.log" 2>&1 ||
            echo "fuzz $target: merge failed (see $build/logs/$target.merge.log)" >&2
    fi
    if [ "$found" -ne 0 ]; then
        grep -m1 -E "ERROR: |runtime error|Sanitizer" "$log" >&2
        echo "fuzz $target: reproducer(s) in $crashes/ (run: $program FILE)" >&2
    fi
done
printf '%s\n' "${summary[@]}"
exit "$failed"
