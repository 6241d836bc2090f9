#!/usr/bin/env bash
# The Slurm path end to end on a real one-node cluster on localhost:
# installs Debian's slurm-wlm and munge if missing (as root), starts munged,
# slurmctld and slurmd with a generated key and slurm.conf in a private
# folder, then
#   1. submits the 40-run sweep spiral_40.toml as 4 array tasks plus the
#      merge (submit.sh, then sbatch by hand) and checks runs.csv and
#      summary.json equal the unsharded sweep's byte for byte;
#   2. submits it again with task 2 failing (its shard folder is blocked by
#      a file) and checks that Slurm never runs the merge, that merging the
#      shards present is refused naming shard 2/4, and that --allow-partial
#      records the missing shard;
#   3. submits it held, cancels task 2 before it runs (a killed task),
#      releases the rest and checks the merge is again never run and refused.
# Every wait is bounded (TIMEOUT_S per wait). The daemons it started are
# stopped on exit, whatever happened. Any failure exits non-zero.
#
#   deploy/slurm/ci-test.sh            (from anywhere; needs root)
# Environment: HMAUV (default target/release/hmauv, built if missing),
# SLURM_CI_PORT (slurmctld's port; slurmd uses the next one; default 16817,
# away from a system Slurm's 6817), TIMEOUT_S (default 120).
set -euo pipefail

root=$(cd "$(dirname "$0")/../.." && pwd)
cd "$root"
started_s=$(date +%s)
say() { echo "slurm-ci: $*"; }
fail() {
    echo "slurm-ci: FAILED: $*" >&2
    exit 1
}
[[ $(id -u) == 0 ]] || fail "needs root (installs packages, runs the daemons as root)"

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    say "installing slurm-wlm and munge"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null
fi
installed_s=$(date +%s)

HMAUV=${HMAUV:-$root/target/release/hmauv}
if [[ ! -x $HMAUV ]]; then
    cargo build --release -p hmauv-scenarios --bin hmauv
fi
export HMAUV
TIMEOUT_S=${TIMEOUT_S:-120}
port=${SLURM_CI_PORT:-16817}

state=$(mktemp -d /tmp/hmauv-slurm-ci.XXXXXX)
pids=()
stop_daemons() {
    local pid
    for pid in "${pids[@]}"; do
        kill "$pid" 2>/dev/null || true
    done
    for pid in "${pids[@]}"; do
        wait "$pid" 2>/dev/null || true
    done
    pids=()
}
on_exit() {
    local rc=$?
    if [[ $rc != 0 && -d $state ]]; then
        for log in "$state"/*.log; do
            echo "---- $log (last 20 lines)" >&2
            tail -n 20 "$log" >&2 || true
        done
    fi
    stop_daemons
    rm -rf "$state"
    exit "$rc"
}
trap on_exit EXIT

# munge: a fresh key and a private socket, so nothing of a system munged is
# used or disturbed.
dd if=/dev/urandom of="$state/munge.key" bs=1024 count=1 status=none
chmod 600 "$state/munge.key"
# munged wants its socket's folder searchable by all; $state itself is
# private (mktemp -d).
mkdir -m 755 "$state/munge"
munged --foreground --force --key-file="$state/munge.key" \
    --socket="$state/munge/munge.socket" --pid-file="$state/munge/munged.pid" \
    --seed-file="$state/munge/munged.seed" --log-file="$state/munged.log" 2>/dev/null &
pids+=($!)

host=$(hostname -s)
cpus=$(nproc)
mkdir -p "$state/ctld" "$state/spool"
cat >"$state/slurm.conf" <<CONF
ClusterName=hmauvci
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$state/munge/munge.socket
StateSaveLocation=$state/ctld
SlurmdSpoolDir=$state/spool
SlurmctldPidFile=$state/slurmctld.pid
SlurmdPidFile=$state/slurmd.pid
SlurmctldLogFile=$state/slurmctld.log
SlurmdLogFile=$state/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
MailProg=/bin/true
MinJobAge=600
NodeName=ci-node NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=ci Nodes=ci-node Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$state/slurm.conf

# munged is ready when a credential round-trips.
wait_for() {
    local what=$1
    shift
    local deadline=$(($(date +%s) + TIMEOUT_S))
    until "$@" >/dev/null 2>&1; do
        (($(date +%s) < deadline)) || fail "$what: not within ${TIMEOUT_S} s"
        sleep 0.5
    done
}
munge_ok() { munge --socket="$state/munge/munge.socket" -n | unmunge --socket="$state/munge/munge.socket"; }
wait_for "munged up" munge_ok
slurmctld -D -f "$SLURM_CONF" >"$state/slurmctld.stderr.log" 2>&1 &
pids+=($!)
wait_for "slurmctld up" scontrol ping
slurmd -D -N ci-node -f "$SLURM_CONF" >"$state/slurmd.stderr.log" 2>&1 &
pids+=($!)
node_idle() { sinfo -h -n ci-node -o %t | grep -qx idle; }
wait_for "node ci-node idle" node_idle
cluster_s=$(date +%s)
say "cluster up in $((cluster_s - installed_s)) s ($cpus CPUs)"

# Waits until the cluster (ours alone) has no job pending or running.
queue_empty() {
    local q
    q=$(squeue -h -o %i) || return 1
    [[ -z $q ]]
}
wait_jobs() {
    wait_for "jobs $* done" queue_empty
}
job_state() { scontrol show job -o "$1" | grep -o 'JobState=[A-Z_]*' | cut -d= -f2; }
job_is() { [[ $(job_state "$1") == "$2" ]]; }

sweep=deploy/slurm/spiral_40.toml
work=$state/work
"$HMAUV" sweep "$sweep" --out "$work/whole" --quiet >/dev/null

# 1. The whole sweep through Slurm.
read -r array merge < <(deploy/slurm/submit.sh "$sweep" "$work/ok" 4)
wait_jobs "$array" "$merge"
[[ $(job_state "$merge") == COMPLETED ]] || { cat "$work/ok/logs/"*.out >&2; fail "merge job $merge: $(job_state "$merge")"; }
for f in runs.csv summary.json; do
    cmp "$work/whole/$f" "$work/ok/$f" || fail "$f of the merged shards differs from the unsharded sweep's"
done
[[ $(ls -d "$work/ok/shards/shard-"* | wc -l) == 4 ]] || fail "expected 4 shard folders"
say "4 array tasks + merge: runs.csv and summary.json byte-identical to the unsharded sweep ($(($(wc -l <"$work/ok/runs.csv") - 1)) runs)"

# 1b. The same submitted by hand: the split is the array's own task count.
mkdir -p "$work/by-hand"
array=$(sbatch --parsable --array=0-3 --output="$work/by-hand/shard-%a.out" \
    deploy/slurm/sweep.sbatch "$sweep" "$work/by-hand")
merge=$(sbatch --parsable --dependency="afterok:${array%%;*}" --output="$work/by-hand/merge.out" \
    deploy/slurm/merge.sbatch "$work/by-hand")
wait_jobs "$array" "$merge"
[[ $(job_state "${merge%%;*}") == COMPLETED ]] || { cat "$work/by-hand/"*.out >&2; fail "merge job $merge: $(job_state "${merge%%;*}")"; }
for f in runs.csv summary.json; do
    cmp "$work/whole/$f" "$work/by-hand/$f" || fail "$f of the hand-submitted array differs from the unsharded sweep's"
done
say "sbatch --array=0-3 by hand (split from SLURM_ARRAY_TASK_COUNT): byte-identical too"

# Checks that the merge job of an incomplete array never ran and that a
# merge by hand refuses the shards present, naming shard 2/4.
check_refused() {
    local out=$1 merge=$2
    local st
    st=$(job_state "$merge")
    [[ $st == CANCELLED || $st == PENDING ]] || fail "merge job $merge after a failed task: $st (must not run)"
    [[ ! -e $out/runs.csv && ! -e $out/summary.json ]] || fail "$out: merged output written from an incomplete array"
    local msg
    if msg=$("$HMAUV" sweep merge "$out"/shards/shard-*/ --out "$out/by-hand" 2>&1); then
        fail "merging without shard 2 succeeded: $msg"
    fi
    [[ $msg == *"shard 2/4"*"missing"* ]] || fail "refusal does not name shard 2/4: $msg"
    [[ ! -e $out/by-hand ]] || fail "a refused merge wrote $out/by-hand"
    say "refused as it must: $msg"
}

# 2. Task 2 fails: its shard folder's path is taken by a file.
mkdir -p "$work/failed/shards"
: >"$work/failed/shards/shard-0002"
read -r array merge < <(deploy/slurm/submit.sh "$sweep" "$work/failed" 4)
wait_jobs "$array"
[[ $(job_state "${array}_2") == FAILED ]] || fail "task ${array}_2: $(job_state "${array}_2"), expected FAILED"
wait_for "merge job $merge cancelled by its dependency" job_is "$merge" CANCELLED
check_refused "$work/failed" "$merge"
"$HMAUV" sweep merge "$work/failed"/shards/shard-*/ --out "$work/failed/partial" --allow-partial >/dev/null
python3 - "$work/failed/partial/summary.json" <<'PY' || fail "partial summary does not record the missing shard"
import json, sys
s = json.load(open(sys.argv[1]))
assert s["runs"] == 30 and s["sweep_runs"] == 40 and s["missing_runs"] == 10, s
assert s["missing_shards"] == [{"index": 2, "count": 4, "runs": [20, 30]}], s["missing_shards"]
PY
say "--allow-partial: 30 of 40 runs, shard 2/4 (runs 20..30) recorded as missing"

# 3. Task 2 cancelled before it runs (killed), the others released.
read -r array merge < <(SBATCH_ARGS=--hold deploy/slurm/submit.sh "$sweep" "$work/killed" 4)
scancel "${array}_2"
scontrol release "$array"
scontrol release "$merge" 2>/dev/null || true
wait_jobs "$array"
# A pending task cancelled leaves no job record; it must not have run.
! job_is "${array}_2" COMPLETED || fail "task ${array}_2 ran although cancelled"
[[ ! -e $work/killed/shards/shard-0002 ]] || fail "task ${array}_2 wrote its shard although cancelled"
wait_for "merge job $merge cancelled by its dependency" job_is "$merge" CANCELLED
check_refused "$work/killed" "$merge"

done_s=$(date +%s)
stop_daemons
say "passed: install $((installed_s - started_s)) s, cluster start $((cluster_s - installed_s)) s, jobs and checks $((done_s - cluster_s)) s, total $((done_s - started_s)) s"
