#!/usr/bin/env bash
# Submits a sweep to Slurm: an array of SHARDS tasks (sweep.sbatch, one
# shard each) and the merge (merge.sbatch) after it.
#
#   deploy/slurm/submit.sh [SWEEP_FILE [OUT_DIR [SHARDS]]]
#
# Run it from the workspace root (the jobs start in the folder sbatch was
# run in). Arguments, else environment variables, else the defaults:
#   SWEEP_FILE  sweeps/spiral_1000.toml
#   OUT_DIR     out/slurm/<sweep file name without .toml>
#   SHARDS      8
#   HMAUV       target/release/hmauv (seen by the jobs: sbatch exports the
#               environment)
#   SBATCH_ARGS extra sbatch options for both jobs, e.g. "--partition=short
#               --time=01:00:00"; the array's tasks also take
#               --cpus-per-task from it.
# Prints "ARRAY_JOB MERGE_JOB". Logs go to OUT_DIR/logs/. The merge job
# depends on the array with afterok: if a task fails or is cancelled, the
# merge never runs (Slurm cancels it), and merging by hand refuses the
# incomplete set unless given --allow-partial.
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
SWEEP_FILE=${1:-${SWEEP_FILE:-sweeps/spiral_1000.toml}}
OUT_DIR=${2:-${OUT_DIR:-out/slurm/$(basename "$SWEEP_FILE" .toml)}}
SHARDS=${3:-${SHARDS:-8}}
HMAUV=${HMAUV:-target/release/hmauv}
export HMAUV

[[ $SHARDS =~ ^[1-9][0-9]*$ ]] || { echo "submit.sh: SHARDS must be a positive integer, got '$SHARDS'" >&2; exit 1; }
[[ -f $SWEEP_FILE ]] || { echo "submit.sh: $SWEEP_FILE: no such sweep file" >&2; exit 1; }
[[ -x $HMAUV ]] || { echo "submit.sh: $HMAUV: not an executable (cargo build --release -p hmauv-scenarios, or set HMAUV)" >&2; exit 1; }
mkdir -p "$OUT_DIR/logs"
# shellcheck disable=SC2086 # SBATCH_ARGS is a list of options
array=$(sbatch --parsable ${SBATCH_ARGS:-} --array="0-$((SHARDS - 1))" \
    --output="$OUT_DIR/logs/shard-%a.out" \
    "$here/sweep.sbatch" "$SWEEP_FILE" "$OUT_DIR" "$SHARDS")
array=${array%%;*}
# shellcheck disable=SC2086
merge=$(sbatch --parsable ${SBATCH_ARGS:-} --dependency="afterok:$array" --kill-on-invalid-dep=yes \
    --output="$OUT_DIR/logs/merge.out" \
    "$here/merge.sbatch" "$OUT_DIR")
merge=${merge%%;*}
echo "$array $merge"
