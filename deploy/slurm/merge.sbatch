#!/usr/bin/env bash
# The merge of a sharded sweep, run after its array (submit.sh submits it
# with --dependency=afterok:<array job>, so it runs only when every task
# succeeded):
#
#   sbatch --dependency=afterok:JOB deploy/slurm/merge.sbatch [OUT_DIR]
#
# Runs `$HMAUV sweep merge OUT_DIR/shards/shard-* --out OUT_DIR`: OUT_DIR
# then holds runs.csv and summary.json, the same bytes as the unsharded
# sweep's. The merge itself refuses a missing, duplicated or foreign shard.
#   OUT_DIR  (required: the array's OUT_DIR)
#   HMAUV    target/release/hmauv
#
#SBATCH --job-name=hmauv-merge
#SBATCH --cpus-per-task=1
set -euo pipefail

cd "${SLURM_SUBMIT_DIR:-.}"
OUT_DIR=${1:-${OUT_DIR:-}}
HMAUV=${HMAUV:-target/release/hmauv}
[[ -n $OUT_DIR ]] || { echo "merge.sbatch: give OUT_DIR" >&2; exit 1; }
shopt -s nullglob
shards=("$OUT_DIR"/shards/shard-*/)
[[ ${#shards[@]} -gt 0 ]] || { echo "merge.sbatch: $OUT_DIR/shards: no shard folders" >&2; exit 1; }
exec "$HMAUV" sweep merge "${shards[@]}" --out "$OUT_DIR"
