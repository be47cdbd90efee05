#!/usr/bin/env bash
# The relaxation of SIC increments in regimes I and II (theory 9.8): for each N and seed, prepares a
# sample (examples/prepare-2d.toml, cached under OUT), runs the SIC test (examples/biaxial-sic-2d.toml,
# dq = 1e-3 P, one thread) to MAXQ with the walls undamped during the test (the default,
# test.sic_boundary_damping_ratio = 0) and with the preparation's damping (0.5, the relaxation
# before), and prints per run: the first stair, the time steps per increment in regime I (median)
# and in regime II (after the stair: mean, largest, total), the wall time, and the largest relative
# difference of eps_1 between the two runs over regime I.
#   bench/sic_relaxation_bench.sh [build-dir] N seed [seed ...]
#   MAXQ=0.9 (the last q/P), OUT=out/sic-relaxation, REUSE=1 (keep the runs already in OUT)
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$here/build}/apps/staircase/staircase"
n=${2:-256}
shift 2 || true
seeds=("$@")
[ ${#seeds[@]} -gt 0 ] || seeds=(1 2)
maxq=${MAXQ:-0.9}
out=${OUT:-out/sic-relaxation}
mkdir -p "$out"
printf "| N | seed | walls | first stair | regime I steps (median) | regime II increments | regime II steps (mean, largest, total) | wall s | eps_1 in regime I against damped |\n"
printf "|---|---|---|---|---|---|---|---|---|\n"
for seed in "${seeds[@]}"; do
  tag="$n-$seed"
  sample="$out/prepared-$tag/final.sample"
  [ -f "$sample" ] || "$bin" run "$here/examples/prepare-2d.toml" --out "$out/prepared-$tag" --set sample.n="$n" \
      --set sample.seed="$seed" --set integration.threads=1 --set output.progress=off > /dev/null
  for ratio in 0.5 0; do
    run="$out/sic-$tag-$ratio"
    if [ "${REUSE:-0}" != 1 ] || [ ! -f "$run/summary.json" ]; then
      "$bin" run "$here/examples/biaxial-sic-2d.toml" --out "$run" --set sample.from="$sample" \
          --set test.max_q_over_p="$maxq" --set test.sic_boundary_damping_ratio="$ratio" --set integration.threads=1 \
          --set output.progress=off > /dev/null || true
    fi
  done
  /usr/bin/python3 - "$out/sic-$tag-0.5" "$out/sic-$tag-0" "$n" "$seed" <<'PY'
import csv, json, statistics, sys
damped, free, n, seed = sys.argv[1:5]
def read(d):
    s = json.load(open(d + "/summary.json"))
    rows = [r for r in csv.DictReader(open(d + "/curve.csv")) if r["stage"] == "loading"]
    return s, rows
reference = read(damped)
stair_ref = reference[0].get("first_stair_q_over_p") or float("inf")
def curve(rows):
    return {round(float(r["q_over_p"]), 6): float(r["eps_1"]) for r in rows}
for label, d in (("damped (0.5)", damped), ("undamped (0)", free)):
    s, rows = read(d)
    stair = s.get("first_stair_q_over_p") or float("inf")
    one = [int(r["relaxation_steps"]) for r in rows[1:] if float(r["q_over_p"]) < stair - 1e-9]
    two = [int(r["relaxation_steps"]) for r in rows[1:] if float(r["q_over_p"]) >= stair - 1e-9]
    a, b = curve(reference[1]), curve(rows)
    common = [q for q in a if q in b and 0.01 <= q < min(stair, stair_ref) - 1e-9 and a[q] != 0.0]
    diff = max((abs(b[q] / a[q] - 1.0) for q in common), default=float("nan"))
    regime_two = (f"{statistics.mean(two):.0f}, {max(two)}, {sum(two) / 1e6:.2f} M" if two else "-")
    stair_text = f"{stair:.4f}" if stair != float("inf") else "none"
    print(f"| {n} | {seed} | {label} | {stair_text} | {statistics.median(one):.0f} | {len(two)} | {regime_two} | "
          f"{s['wall_seconds']:.1f} | {'-' if d == damped else f'{diff:.2g}'} |")
PY
done
