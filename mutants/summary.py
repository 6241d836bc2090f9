#!/usr/bin/env python3
"""Mutation-testing results: collect them, and write reports/mutants.md.

    python3 mutants/summary.py collect OUT COMMIT   # OUT/<shard>/mutants.out -> mutants/outcomes/<shard>.tsv
    python3 mutants/summary.py report          # mutants/outcomes/*.tsv -> reports/mutants.md

`collect` keeps, of cargo-mutants' own record (outcomes.json, hundreds of
kilobytes a shard), one line per mutant: its name and its outcome, so the
committed results survive the machine that ran them. A shard is `alloc-K`
or `model-K` (mutants/run.sh); `rerun`, `rerun-alloc` and `rerun-model`
are re-runs of the mutants that mutants/missed.toml says a later test
kills (mutants/rerun.sh), of both crates or of one.

`report` reads those files and mutants/missed.toml (why each missed mutant
survives: `equivalent`, with the argument, or `killed`, naming the test
that kills it, which the rerun must show caught). It refuses to write when
a missed mutant has no entry in missed.toml, when an entry names a mutant
that was not missed, or when a `killed` mutant is not caught by the rerun.
Shards not yet collected are named in the report.
"""

import json
import os
import sys
import tomllib
from collections import defaultdict

SHARDS = [f"{crate}-{k}" for crate in ("alloc", "model") for k in range(4)]
# Reruns of the mutants a later test kills: both crates at once, or one
# crate at a time (`rerun.sh OUT CRATE`); a later one's outcome wins.
RERUNS = ["rerun", "rerun-alloc", "rerun-model"]
OUTCOMES = {
    "CaughtMutant": "caught",
    "MissedMutant": "missed",
    "Unviable": "unviable",
    "Timeout": "timeout",
}
HERE = os.path.dirname(os.path.abspath(__file__))
TSV_DIR = os.path.join(HERE, "outcomes")


def write_atomic(path, text):
    tmp = f"{path}.tmp-{os.getpid()}"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def collect(out_dir, commit):
    os.makedirs(TSV_DIR, exist_ok=True)
    for shard in SHARDS + RERUNS:
        path = os.path.join(out_dir, shard, "mutants.out", "outcomes.json")
        if not os.path.exists(path):
            continue
        d = json.load(open(path))
        if d.get("end_time") is None:
            print(f"{path}: unfinished, not collected", file=sys.stderr)
            continue
        lines = [
            f"# cargo-mutants {d['cargo_mutants_version']}\t{d['start_time']}\t{d['end_time']}\t{commit}"
        ]
        n = 0
        for o in d["outcomes"]:
            if o["scenario"] == "Baseline":
                continue
            m = o["scenario"]["Mutant"]
            kind = OUTCOMES.get(o["summary"])
            if kind is None:
                sys.exit(f"{path}: unknown outcome {o['summary']}")
            lines.append(f"{m['file']}\t{m['name']}\t{kind}")
            n += 1
        if n != d["total_mutants"]:
            sys.exit(f"{path}: {n} outcomes for {d['total_mutants']} mutants")
        write_atomic(os.path.join(TSV_DIR, f"{shard}.tsv"), "\n".join(lines) + "\n")
        print(f"{shard}: {n} mutants")


def read_tsv(shard):
    path = os.path.join(TSV_DIR, f"{shard}.tsv")
    if not os.path.exists(path):
        return None
    lines = open(path).read().splitlines()
    version, start, end, commit = lines[0].removeprefix("# cargo-mutants ").split("\t")
    rows = [tuple(line.split("\t")) for line in lines[1:]]
    return version, start, end, commit, rows


def pct(a, b):
    return f"{100.0 * a / b:.1f} %" if b else "n/a"


def report(out):
    rows, versions, spans, absent, commits = [], set(), [], [], set()
    for shard in SHARDS:
        got = read_tsv(shard)
        if got is None:
            absent.append(shard)
            continue
        version, start, end, commit, shard_rows = got
        versions.add(version)
        commits.add(commit)
        spans.append((start, end))
        rows += shard_rows
    if not rows:
        sys.exit("no shard collected: run mutants/run.sh, then `summary.py collect OUT`")
    reruns = [(shard, got) for shard in RERUNS if (got := read_tsv(shard)) is not None]
    rerun_kind = {name: kind for _, got in reruns for _, name, kind in got[4]}
    reasons = tomllib.load(open(os.path.join(HERE, "missed.toml"), "rb"))["missed"]
    missed = sorted(name for _, name, kind in rows if kind == "missed")
    problems = [f"missed, not in mutants/missed.toml: {m}" for m in missed if m not in reasons]
    problems += [f"in mutants/missed.toml, not missed: {m}" for m in reasons if m not in missed]
    problems += [
        f"said killed, but the rerun has it {rerun_kind.get(m, 'absent')}: {m}"
        for m in missed
        if m in reasons
        and reasons[m]["verdict"] == "killed"
        and rerun_kind.get(m) not in ("caught", "timeout")
    ]
    if problems:
        sys.exit("\n".join(problems))

    per_file = defaultdict(lambda: defaultdict(int))
    for file, _, kind in rows:
        per_file[file][kind] += 1
    total = defaultdict(int)
    for counts in per_file.values():
        for k, v in counts.items():
            total[k] += v
    killed_later = [m for m in missed if reasons[m]["verdict"] == "killed"]
    equivalent = [m for m in missed if reasons[m]["verdict"] == "equivalent"]
    unreached = [m for m in missed if reasons[m]["verdict"] == "unreached"]
    still_open = [m for m in missed if reasons[m]["verdict"] == "open"]
    verdicts = {"equivalent", "killed", "unreached", "open"}
    odd = [m for m in missed if reasons[m]["verdict"] not in verdicts]
    if odd:
        sys.exit(f"unknown verdict for {odd}")
    viable = total["caught"] + total["missed"] + total["timeout"]
    detected = total["caught"] + total["timeout"]

    lines = [
        "# Mutation testing: the physics and allocation code",
        "",
        "Written by `python3 mutants/summary.py report` from the outcomes that "
        "cargo-mutants recorded (`mutants/outcomes/`); do not edit. Not part of CI "
        "(hours on 2 cores).",
        "",
        "**Commands** (from the workspace root): `bash mutants/run.sh OUT` runs both "
        "crates in 4 shards each, `bash mutants/rerun.sh OUT` re-runs the mutants that "
        "a later test kills, and `python3 mutants/summary.py collect OUT COMMIT` then "
        "`python3 mutants/summary.py report` write this page. Each shard is",
        "",
        "```sh",
        "cargo mutants -p hmauv-alloc -e 'crates/alloc/src/stage/**' -e stats.rs "
        "--profile mutants --shard K/4 --timeout 10 -j 2",
        "cargo mutants -p hmauv-model --profile mutants --shard K/4 --timeout 15 -j 2",
        "```",
        "",
        f"cargo-mutants {', '.join(sorted(versions))}; shards run on commit "
        f"{', '.join(sorted(commits))}, from {min(s for s, _ in spans)} to "
        f"{max(e for _, e in spans)}"
        + (
            "; the reruns on commit "
            + ", ".join(f"{got[3]} ({shard})" for shard, got in reruns)
            + ". "
            if reruns
            else ". "
        )
        + "Mutant names carry the line numbers of the commit they ran on. "
        "Files: every file of `crates/model/src`, and `crates/alloc/src` without "
        "the actuator stage (`stage/`) and the residual statistics (`stats.rs`). "
        "Each mutant is tested by its own crate's unit and integration tests, "
        "which depend on no crate above it. Shard alloc-0 ran with cargo-mutants' "
        "automatic timeout (20 s) instead of 10 s.",
        "",
    ]
    if absent:
        lines += [
            f"**Not yet run: {len(absent)} of {len(SHARDS)} shards** "
            f"({', '.join(absent)}); the figures below are those of the "
            f"{len(SHARDS) - len(absent)} shards run.",
            "",
        ]
    lines += [
        "## Totals",
        "",
        f"- **{viable} viable mutants** (built and tested): {total['caught']} caught by a "
        f"failing test, {total['timeout']} by a timeout (the mutant made a test run "
        f"forever), {total['missed']} missed; {total['unviable']} more did not compile "
        "(unviable).",
        f"- Caught at the run: **{pct(detected, viable)}** of the viable mutants "
        f"({pct(total['caught'], viable)} by a failing test alone). The shards ran two "
        "mutants at a time on 2 cores beside other work, so a timeout may be a slow test "
        "rather than one the mutant made endless; the figure by failing tests alone is "
        "the floor.",
        f"- Of the {total['missed']} missed, {len(equivalent)} are equivalent (no test can "
        f"tell them apart; each reason is below), {len(killed_later)} are killed by "
        "tests added after the run (named below, and caught when re-run), "
        f"{len(unreached)} sit in code no test reaches through the public API, and "
        f"{len(still_open)} are open: examined, not equivalent, no killing test yet (the "
        "test that would kill each is named). Counting the killed ones, "
        f"**{pct(detected + len(killed_later), viable - len(equivalent))}** of the "
        "non-equivalent viable mutants are caught.",
        "",
        "## By file",
        "",
        "| file | caught | timeout | missed | unviable | caught of viable |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for file in sorted(per_file):
        c = per_file[file]
        v = c["caught"] + c["missed"] + c["timeout"]
        lines.append(
            f"| `{file}` | {c['caught']} | {c['timeout']} | {c['missed']} | "
            f"{c['unviable']} | {pct(c['caught'] + c['timeout'], v)} |"
        )
    lines += ["", "## Every missed mutant", ""]
    if not missed:
        lines.append("None.")
    else:
        lines += ["| mutant | verdict | why |", "|---|---|---|"]
        for m in missed:
            r = reasons[m]
            why = " ".join(r["why"].split()).replace("|", "\\|")
            lines.append(f"| `{m}` | {r['verdict']} | {why} |")
    write_atomic(out, "\n".join(lines) + "\n")
    print(f"wrote {out}: {viable} viable, {total['missed']} missed, {len(absent)} shards absent")


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "collect":
        collect(sys.argv[2], sys.argv[3])
    elif len(sys.argv) == 2 and sys.argv[1] == "report":
        report(os.path.join(HERE, "..", "reports", "mutants.md"))
    else:
        sys.exit(__doc__)
