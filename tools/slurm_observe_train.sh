#!/usr/bin/env bash
# Observe a dataset as a Slurm job array (one scene shard per task: `frustum3d observe --shard
# K/N`), then, once every task has succeeded, one dependent job that merges the shards into one
# observation store and trains a model on it (`frustum3d train --observations`).
#
#   tools/slurm_observe_train.sh --shards N --work DIR [OPTIONS] -- OBSERVE-OPTIONS...
#
# OBSERVE-OPTIONS are frustum3d observe's dataset and detector options (--dataset, --dataroot,
# --version, --classes, --time-part, --learner, ...), given to every array task. DIR must be on a
# file system every node sees at the same path. It receives:
#   DIR/observe.sbatch, DIR/train.sbatch  the two job scripts (as submitted)
#   DIR/shards/shard-K                    each task's store (written atomically by observe)
#   DIR/store                             the merged store
#   DIR/model.json                        the trained model
#   DIR/logs/observe-K.out, DIR/logs/train.out
#
# Options:
#   --shards N            array tasks (scene shards); required
#   --work DIR            the shared working folder; required
#   --train-options "..." options of the train step (e.g. "--learner gbdt"; word-split)
#   --cpus-per-task C     CPUs of each job (default 1); observe and train use that many threads
#   --frustum3d PATH      the CLI on the nodes (default: frustum3d on PATH, else build/frustum3d)
#   --python PATH         the interpreter that merges (default /usr/bin/python3); the merged store
#                         needs the frustum3d package (PYTHONPATH, or --python-path); without it
#                         the train step merges the shards itself (train --observations SHARDS)
#   --python-path DIR     prepended to PYTHONPATH in the train job (e.g. build/python)
#   --sbatch "..."        more sbatch options for both jobs (--partition, --account, --time)
#   --wait                wait for the train job; exit 0 only if it succeeded, and name the shards
#                         that failed otherwise
#
# Prints the two job ids ("observe array JOBID", "merge+train JOBID").
set -euo pipefail

usage() {
    sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//' >&2
    exit 2
}

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
shards="" work="" train_options="" cpus=1 cli="" python=/usr/bin/python3 python_path=""
sbatch_options="" wait=0
while [ $# -gt 0 ]; do
    case "$1" in
        --shards) shards="$2"; shift 2 ;;
        --work) work="$2"; shift 2 ;;
        --train-options) train_options="$2"; shift 2 ;;
        --cpus-per-task) cpus="$2"; shift 2 ;;
        --frustum3d) cli="$2"; shift 2 ;;
        --python) python="$2"; shift 2 ;;
        --python-path) python_path="$2"; shift 2 ;;
        --sbatch) sbatch_options="$2"; shift 2 ;;
        --wait) wait=1; shift ;;
        --) shift; break ;;
        -h | --help) usage ;;
        *) echo "slurm_observe_train.sh: unknown option $1 (--help lists them)" >&2; exit 2 ;;
    esac
done
observe_options=("$@")
[[ "$shards" =~ ^[1-9][0-9]*$ ]] || { echo "slurm_observe_train.sh: --shards N (N >= 1) is required" >&2; exit 2; }
[ -n "$work" ] || { echo "slurm_observe_train.sh: --work DIR is required" >&2; exit 2; }
[ ${#observe_options[@]} -gt 0 ] || { echo "slurm_observe_train.sh: give observe's options after --" >&2; exit 2; }
command -v sbatch >/dev/null || { echo "slurm_observe_train.sh: no sbatch on PATH (Debian: slurm-client)" >&2; exit 1; }
if [ -z "$cli" ]; then
    cli="$(command -v frustum3d || true)"
    [ -n "$cli" ] || cli="$here/build/frustum3d"
fi
[ -x "$cli" ] || { echo "slurm_observe_train.sh: $cli is not an executable frustum3d (--frustum3d PATH)" >&2; exit 1; }
cli="$(cd "$(dirname "$cli")" && pwd)/$(basename "$cli")"
mkdir -p "$work"
work="$(cd "$work" && pwd)"
# An earlier run's outputs must not pass for this one's.
rm -rf "$work/shards" "$work/store" "$work/model.json" "$work/logs"
mkdir -p "$work/logs" "$work/shards"

quoted() { printf '%q ' "$@"; }
q() { printf '%q' "$1"; }
last=$((shards - 1))

cat >"$work/observe.sbatch" <<EOF
#!/usr/bin/env bash
#SBATCH --job-name=f3d-observe
#SBATCH --array=0-$last
#SBATCH --cpus-per-task=$cpus
#SBATCH --output=$work/logs/observe-%a.out
set -euo pipefail
k="\$SLURM_ARRAY_TASK_ID"
echo "shard \$k/$shards on \$(hostname) (job \$SLURM_ARRAY_JOB_ID)"
# observe stages its store and renames it into place: a killed task leaves no shard-\$k.
exec $(q "$cli") observe $(quoted "${observe_options[@]}") --threads $cpus \\
    --shard "\$k/$shards" --out "$work/shards/shard-\$k"
EOF

cat >"$work/train.sbatch" <<EOF
#!/usr/bin/env bash
#SBATCH --job-name=f3d-train
#SBATCH --cpus-per-task=$cpus
#SBATCH --output=$work/logs/train.out
set -euo pipefail
shards=()
for k in \$(seq 0 $last); do
    if [ ! -f "$work/shards/shard-\$k/index.json" ]; then
        echo "shard \$k/$shards: no store at $work/shards/shard-\$k (see $work/logs/observe-\$k.out)" >&2
        exit 1
    fi
    shards+=("$work/shards/shard-\$k")
done
${python_path:+export PYTHONPATH=$(q "$python_path")\${PYTHONPATH:+:\$PYTHONPATH}}
if $(q "$python") -c "import frustum3d" 2>/dev/null; then
    $(q "$python") -m frustum3d.distributed merge --out "$work/store" "\${shards[@]}"
    stores=("$work/store")
else
    echo "no frustum3d Python package for $python: training on the shards (merged in memory)"
    stores=("\${shards[@]}")
fi
exec $(q "$cli") train --observations "\${stores[@]}" $train_options --threads $cpus \\
    --out "$work/model.json"
EOF

# shellcheck disable=SC2086
array="$(sbatch --parsable $sbatch_options "$work/observe.sbatch")"
array="${array%%;*}"
echo "observe array $array: $shards task(s), logs in $work/logs/observe-K.out"
# afterok on an array waits for every task; a failed task cancels the train job.
# shellcheck disable=SC2086
train_job="$(sbatch --parsable --dependency="afterok:$array" --kill-on-invalid-dep=yes \
    $sbatch_options "$work/train.sbatch")"
train_job="${train_job%%;*}"
echo "merge+train $train_job: after every task of $array; model $work/model.json"

[ "$wait" -eq 1 ] || exit 0
# Wait until neither job is queued or running.
while squeue -h -j "$array,$train_job" 2>/dev/null | grep -q .; do sleep 2; done
if [ -f "$work/model.json" ] && grep -q "wrote $work/model.json" "$work/logs/train.out" 2>/dev/null; then
    echo "done: $work/model.json"
    exit 0
fi
failed=0
for k in $(seq 0 "$last"); do
    if [ ! -f "$work/shards/shard-$k/index.json" ]; then
        echo "shard $k/$shards failed: see $work/logs/observe-$k.out" >&2
        failed=1
    fi
done
[ "$failed" -eq 1 ] || echo "merge+train $train_job failed: see $work/logs/train.out" >&2
exit 1
