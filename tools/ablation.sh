#!/usr/bin/env bash
# Regenerates the ablation table of docs/ACCURACY.md: each row is a set of frustum3d options,
# measured on the PandaSet time split's test part (experiment --protocol time), and trained on
# all of PandaSet then evaluated on the real KITTI frames and the nuScenes keyframe. One thread,
# so that the per-object times compare. Usage: tools/ablation.sh [BUILD_DIR] [OUT_DIR]
# (defaults build and ablation-out); prints a Markdown table. Needs ../shared.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
out=${2:-ablation-out}
shared=../shared/data
mkdir -p "$out"
P=(--dataset nuscenes --dataroot "$shared/nuscenes-pandaset" --version v1.0-pandaset --classes car)
# Row name | options (each row adds its step to the one above it; earlier rows turn later steps off)
esf="--features esf,statistics,ray --epsilon 0.01 --split-eps-ratio 0 --front-check-points 0"
rows=(
  "paper method|--paper"
  "object frame + ray block, nearest-to-axis, fixed DBSCAN|$esf --cluster-rule nearest-to-axis --range-adaptive 0 --yaw sin-cos --box-fit 0"
  "+ range-adaptive DBSCAN|$esf --cluster-rule nearest-to-axis --yaw sin-cos --box-fit 0"
  "+ learned cluster choice (SVR scorer), fit on the chosen cluster|$esf --fit-cluster chosen --scorer-learner svr --yaw sin-cos --box-fit 0"
  "+ box learners fit on each object's right cluster|$esf --scorer-learner svr --yaw sin-cos --box-fit 0"
  "+ boosted-trees cluster scorer|$esf --yaw sin-cos --box-fit 0"
  "+ heading axis (--yaw axis)|$esf --box-fit 0"
  "+ box fit along the ray (--box-fit 0.9)|$esf"
  "+ BEV grid instead of the ESF (--features grid,statistics,ray)|--epsilon 0.01 --split-eps-ratio 0 --front-check-points 0"
  "+ SVR tube 0.02 instead of 0.01 (--epsilon 0.02)|--split-eps-ratio 0 --front-check-points 0"
  "+ oversized clusters segmented again (--split-eps-ratio 0.4)|--front-check-points 0"
  "+ front check with the cabin's setbacks (--front-check-points 10)|--front-check-reach 0"
  "+ the setbacks of cut cars read the scan beyond the frustum (--front-check-reach 8) = default|"
)
field() { /usr/bin/python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(eval(sys.argv[2]))" "$@"; }
echo "| method | time: IoU all | IoU ≤ 50 m | median centre error all / ≤ 50 m [m] | AOE / AOE mod π [rad] | right cluster | ms per object | KITTI IoU | KITTI median error [m] | nuScenes keyframe IoU |"
echo "|---|---|---|---|---|---|---|---|---|---|"
i=0
for row in "${rows[@]}"; do
  name=${row%%|*}
  read -r -a opts <<<"${row#*|}"
  t="$out/time_$i.json" m="$out/model_$i.json" k="$out/kitti_$i.json" n="$out/nuscenes_$i.json"
  "$build/frustum3d" experiment "${P[@]}" --protocol time --threads 1 ${opts[@]+"${opts[@]}"} --out "$t" >/dev/null
  "$build/frustum3d" train "${P[@]}" --threads 1 ${opts[@]+"${opts[@]}"} --out "$m" >/dev/null
  "$build/frustum3d" eval --dataset kitti --dataroot "$shared/kitti" --model "$m" --out "$k" >/dev/null
  "$build/frustum3d" eval --dataset nuscenes --dataroot "$shared/nuscenes-sample" --version v1.0-sample \
      --model "$m" --out "$n" >/dev/null
  echo "| $name | $(field "$t" "'%.3f' % d['iou3d_mean']") | $(field "$t" "'%.3f' % d['within_50m']['iou3d_mean']") \
| $(field "$t" "'%.2f / %.2f' % (d['ate_median'], d['within_50m']['ate_median'])") \
| $(field "$t" "'%.3f / %.3f' % (d['aoe'], d['aoe_mod_pi'])") \
| $(field "$t" "'%d/%d' % (d['cluster_choice']['right_chosen'], d['cluster_choice']['right_possible']) if d.get('cluster_choice') else '—'") \
| $(field "$t" "'%.2f' % d['timing_ms']['total_per_object']") \
| $(field "$k" "'%.3f' % d['iou3d_mean']") | $(field "$k" "'%.2f' % d['ate_median']") | $(field "$n" "'%.3f' % d['iou3d_mean']") |"
  i=$((i + 1))
done
