#!/usr/bin/env bash
# Mutation testing of the physics and allocation code (not in CI: hours on
# 2 cores). Each crate is cut into 4 shards so that a stopped run keeps its
# finished shards; results go to $OUT/<crate>-<k>/mutants.out, and
# `python3 mutants/summary.py $OUT` writes reports/mutants.md from them.
#
#   bash mutants/run.sh [OUT]     # OUT defaults to target/mutants
#
# Tests run in the `mutants` profile (release with opt-level 1, incremental:
# quick to rebuild, tests still fast). The allocation crate's actuator stage
# (`stage/`) and its statistics helper (`stats.rs`) are left out: the issue
# names the allocation and layout modules.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-target/mutants}
mkdir -p "$OUT"
for k in 0 1 2 3; do
  nice -n 19 cargo mutants -p hmauv-alloc -e 'crates/alloc/src/stage/**' -e stats.rs \
    --profile mutants --shard "$k/4" --timeout 10 -j 2 -o "$OUT/alloc-$k"
done
for k in 0 1 2 3; do
  nice -n 19 cargo mutants -p hmauv-model \
    --profile mutants --shard "$k/4" --timeout 15 -j 2 -o "$OUT/model-$k"
done
