#!/usr/bin/env bash
# q1 against N: runs the plan studies/q1-statistics.toml (the SEM's q1 under both sliding rules and
# q_u, on the same prepared samples, at three sizes) at a scale, then prints per size the number of
# samples, the mean and sample standard deviation of q1/P (non-associated, associated) and q_u/P,
# and the wall time of the whole run.
#   bench/q1_statistics.sh [build-dir] [scale]     (default: build quick; quick: 256/576/1024 disks,
#                                                   under an hour on 2 cores; paper: 1024/3025/4900)
#   OUT=out/q1-statistics-SCALE
set -euo pipefail
build=${1:-build}
scale=${2:-quick}
bin="$build/apps/staircase/staircase"
out=${OUT:-out/q1-statistics-$scale}
start=$(date +%s)
"$bin" reproduce --plan studies/q1-statistics.toml --scale "$scale" --out "$out" > "$out.log" 2>&1 || true
seconds=$(( $(date +%s) - start ))
/usr/bin/python3 - "$out" "$seconds" <<'PY'
import csv, math, os, sys
out, seconds = sys.argv[1], sys.argv[2]
def values(run, key):
    path = os.path.join(out, run, "statistics", "samples.csv")
    if not os.path.exists(path):
        return [], None
    rows = list(csv.DictReader(open(path)))
    n = int(float(rows[0]["n"])) if rows and "n" in rows[0] else None
    return [float(r[key]) for r in rows if r.get(key) not in (None, "")], n
def stats(v):
    if not v:
        return "   -      -   "
    m = sum(v) / len(v)
    s = math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1)) if len(v) > 1 else float("nan")
    return f"{m:6.3f} {s:6.3f}"
print(f"{'N':>6} {'K':>3}  {'q1 mean':>6} {'std':>6}  {'assoc':>6} {'std':>6}  {'q_u':>6} {'std':>6}")
for size in ("small", "medium", "large"):
    q1, n = values(f"q1-{size}", "q1_over_p")
    if n is None:
        continue
    assoc, _ = values(f"q1-associated-{size}", "q1_over_p")
    qu, _ = values(f"qu-{size}", "qu_over_p")
    print(f"{n:6d} {len(q1):3d}  {stats(q1)}  {stats(assoc)}  {stats(qu)}")
print(f"wall time {seconds} s")
PY
