#!/usr/bin/env bash
# The benchmark of the main job (docs/performance.md, "The main job"): the wall time of
# `staircase reproduce --scale quick` into a fresh folder, then per run of the plan the number of
# samples, N and the mean wall time of one sample (from its ensemble.json), from which the time of
# `--scale paper` is extrapolated.
#   bench/reproduce_bench.sh [BUILD_DIR] [OUT]      (defaults: build, /tmp/staircase-reproduce-bench)
set -euo pipefail
build=${1:-build}
out=${2:-/tmp/staircase-reproduce-bench}
rm -rf "$out"
start=$(date +%s.%N)
"$build/apps/staircase/staircase" reproduce --scale quick --out "$out" > "$out.log" 2>&1 || echo "reproduce exited with $?"
end=$(date +%s.%N)
echo "reproduce --scale quick: $(echo "$end - $start" | bc) s wall (log: $out.log)"
/usr/bin/python3 - "$out" <<'PY'
import json, os, sys
root = sys.argv[1]
plan = json.load(open(os.path.join(root, "reproduce.json")))
print(f"{'run':28s} {'N':>6s} {'samples':>7s} {'mean s/sample':>13s} {'run s':>7s}")
for r in plan["runs"]:
    m = json.load(open(os.path.join(root, r["folder"], "ensemble.json")))
    secs = [s["seconds"] for s in m["samples"] if s.get("seconds")]
    n = next((s.split("=")[1] for s in r["sets"] if s.startswith("sample.n=")), "-")
    mean = sum(secs) / len(secs) if secs else float("nan")
    print(f"{r['name']:28s} {n:>6s} {len(secs):7d} {mean:13.1f} {r['seconds']:7.1f}")
PY
