#!/usr/bin/env bash
# Re-runs, on today's tree, the mutants that mutants/missed.toml says a
# test added after the run kills; mutants/summary.py checks each is caught.
#
#   bash mutants/rerun.sh [OUT [CRATE]]   # OUT defaults to target/mutants
#
# writes OUT/rerun (both crates), or with CRATE (alloc or model) only that
# crate's mutants to OUT/rerun-CRATE, so the two can run at different times.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-target/mutants}
CRATE=${2:-}
case "$CRATE" in
  ""|alloc|model) ;;
  *) echo "rerun.sh: CRATE must be alloc or model, not '$CRATE'" >&2; exit 2 ;;
esac
NAME=rerun${CRATE:+-$CRATE}
mkdir -p "$OUT"
args=$(CRATE="$CRATE" python3 - <<'PY'
import os, re, tomllib
missed = tomllib.load(open("mutants/missed.toml", "rb"))["missed"]
killed = [m for m, r in missed.items() if r["verdict"] == "killed"]
for crate in [os.environ["CRATE"]] if os.environ["CRATE"] else ["alloc", "model"]:
    names = [m for m in killed if m.startswith(f"crates/{crate}/")]
    if names:
        print(f"hmauv-{crate}", "|".join("^" + re.escape(m) + "$" for m in names))
PY
)
while read -r package regex; do
  # cargo-mutants exits 2 when a mutant is missed, 3 when one timed out;
  # summary.py judges the outcomes, so only other failures stop here.
  status=0
  nice -n 19 cargo mutants -p "$package" --profile mutants --timeout 60 \
    --re "$regex" -o "$OUT/part-$package" || status=$?
  if [ "$status" -ne 0 ] && [ "$status" -ne 2 ] && [ "$status" -ne 3 ]; then
    exit "$status"
  fi
done <<< "$args"
# One record for summary.py: the outcomes of every package's rerun.
export ARGS="$args"
python3 - "$OUT" "$NAME" <<'PY'
import json, os, sys
out, name = sys.argv[1], sys.argv[2]
packages = [line.split()[0] for line in os.environ["ARGS"].splitlines() if line.strip()]
parts = [json.load(open(os.path.join(out, f"part-{p}", "mutants.out", "outcomes.json")))
         for p in packages]
merged = dict(parts[0])
merged["outcomes"] = [o for p in parts for o in p["outcomes"]]
merged["total_mutants"] = sum(p["total_mutants"] for p in parts)
merged["start_time"] = min(p["start_time"] for p in parts)
merged["end_time"] = max(p["end_time"] for p in parts)
os.makedirs(os.path.join(out, name, "mutants.out"), exist_ok=True)
json.dump(merged, open(os.path.join(out, name, "mutants.out", "outcomes.json"), "w"))
PY
