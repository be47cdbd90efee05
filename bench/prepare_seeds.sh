#!/usr/bin/env bash
# Distribution over seeds of the 2D frictionless preparation (examples/prepare-2d.toml, kappa = 1e5,
# tol = 1e-5): one Markdown row per seed (time steps, wall time, where the stage ended), then the
# median and the largest. Theory 9.1; the target is 4900 disks in under 5 minutes on 2 threads.
#   bench/prepare_seeds.sh [build-dir]        (default: build; N=4900 SEEDS="1 2 ... 10")
#   N=3025 SEEDS="1 2 3" PRESSURE_CONTROL=boundaries THREADS=2 bench/prepare_seeds.sh
#   SETS="boundary.damping_ratio=0" bench/prepare_seeds.sh   (more keys, space-separated)
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$here/build}/apps/staircase/staircase"
n="${N:-4900}"
seeds="${SEEDS:-1 2 3 4 5 6 7 8 9 10}"
control="${PRESSURE_CONTROL:-cell_steps}"
threads="${THREADS:-2}"
extra=()
for kv in ${SETS:-}; do extra+=(--set "$kv"); done
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
py=/usr/bin/python3

echo "| N | seed | pressure_control | steps | wall s | complete | last stage | phi | z* |"
echo "|---|---|---|---|---|---|---|---|---|"
for seed in $seeds; do
  code=0
  "$bin" run "$here/examples/prepare-2d.toml" --out "$out/$seed" --set sample.n="$n" --set sample.seed="$seed" \
    --set sample.pressure_control="$control" --set integration.threads="$threads" --set output.save_sample=false \
    "${extra[@]}" >"$out/log-$seed" 2>&1 || code=$?
  if [ ! -f "$out/$seed/summary.json" ]; then
    echo "| $n | $seed | $control | no summary: exit code $code, $(tail -1 "$out/log-$seed") |"
    continue
  fi
  "$py" - "$out/$seed" "$n" "$seed" "$control" <<'PY'
import csv, json, sys
folder, n, seed, control = sys.argv[1:]
d = json.load(open(f"{folder}/summary.json"))
stages = [r["stage"] for r in csv.DictReader(open(f"{folder}/curve.csv")) if r["stage"] != "final"]
print(f"| {n} | {seed} | {control} | {d['steps']} | {d['wall_seconds']:.0f} | {d['complete']} | {stages[-1]} | "
      f"{d['phi']:.4f} | {d['z_star']:.3f} |", flush=True)
PY
  cp "$out/$seed/summary.json" "$out/summary-$seed.json"
done
"$py" - "$out" $seeds <<'PY'
import json, statistics, sys
import os
runs = [json.load(open(p)) for p in (f"{sys.argv[1]}/summary-{s}.json" for s in sys.argv[2:]) if os.path.exists(p)]
if not runs:
    sys.exit("no run finished")
steps = [r["steps"] for r in runs]
wall = [r["wall_seconds"] for r in runs]
print(f"\nsteps: median {statistics.median(steps):.0f}, largest {max(steps)}; wall s: median "
      f"{statistics.median(wall):.0f}, largest {max(wall):.0f}; complete {sum(r['complete'] for r in runs)} of {len(runs)}")
PY
