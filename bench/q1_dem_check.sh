#!/usr/bin/env bash
# SEM's q1 against the first stair of SIC DEM on the same 2D samples (docs/theory.md 10.3.3): for
# each N and seed, prepares a sample (examples/prepare-2d.toml, cached under OUT), follows the SEM
# path to q1 (examples/sem-2d.toml), then runs the SIC DEM test (examples/biaxial-sic-2d.toml,
# dq = 1e-3 P) from the same sample to q1 + MARGIN, and prints q1, the DEM's first stair (summary
# first_stair_q_over_p, test.stair_ratio) and first burst of kinetic energy (first_burst_q_over_p,
# test.burst_ratio), the difference of the earlier of the two to q1, the relative difference of eps_1 at
# 0.8 q1, and the wall times: SEM to q1, SIC DEM to its first stair (the run's wall time in the
# proportion of the time steps taken to the stair) and in all.
#   bench/q1_dem_check.sh [build-dir] N seed [seed ...]
#   MARGIN=0.06 (how far past q1 the DEM goes), OUT=out/q1-dem, THREADS=1, REUSE_DEM=1 (keep the DEM
#   runs already in OUT, the fine one too: the SEM alone is run again), PRESSURE_CONTROL=cell_steps (prepare with
#   sample.pressure_control = cell_steps instead of the default, docs/theory.md 9.1)
#   FINE=1: the DEM also refined around q1, where a rearrangement smaller than the elastic step of
#   one increment hides in the coarse test (docs/theory.md 10.3.3): run to the last 1e-3 P at least
#   WINDOW (0.001) below q1, its state saved, then continued from it (test.start_q_over_p) with
#   dq = FINE_DQ (1e-5 P) at test.tolerance = FINE_TOL (1e-7) to WINDOW above q1; prints where its
#   strain step first exceeds FINE_RATIO (10) times the median and where it is largest, its first
#   burst of kinetic energy (first_burst_q_over_p), and their distances to q1 (a fine increment's compliance also steps up by a few times where the tangent
#   softens, which the ratio 5 of the coarse test would count).
set -euo pipefail
build=${1:-build}
n=${2:-256}
shift 2 || true
seeds=("$@")
[ ${#seeds[@]} -gt 0 ] || seeds=(1 2 3)
bin="$build/apps/staircase/staircase"
out=${OUT:-out/q1-dem}
margin=${MARGIN:-0.06}
threads=${THREADS:-1}
prep_set=()
[ -z "${PRESSURE_CONTROL:-}" ] || prep_set=(--set sample.pressure_control="$PRESSURE_CONTROL")
mkdir -p "$out"
json() { /usr/bin/python3 -c "import json,sys; d=json.load(open(sys.argv[1])); v=d.get(sys.argv[2]); print('nan' if v is None else v)" "$@"; }
printf "%6s %6s %8s %10s %10s %8s %10s %9s %12s %9s  %s\n" N seed q1/P stair/P burst/P diff eps1@0.8q1 sem_s dem_stair_s dem_s q1_reason
for seed in "${seeds[@]}"; do
  tag="$n-$seed"
  sample="$out/prepared-$tag/final.sample"
  [ -f "$sample" ] || "$bin" run examples/prepare-2d.toml --out "$out/prepared-$tag" --set sample.n="$n" \
      --set sample.seed="$seed" --set integration.threads="$threads" "${prep_set[@]}" --set output.progress=off > /dev/null
  "$bin" run examples/sem-2d.toml --out "$out/sem-$tag" --set sample.from="$sample" --set output.progress=off > /dev/null || true
  q1=$(json "$out/sem-$tag/summary.json" q1_over_p)
  q_dem=$(/usr/bin/python3 -c "print(round($q1 + $margin, 3))")
  if [ "${REUSE_DEM:-0}" != 1 ] || [ ! -f "$out/sic-$tag/summary.json" ]; then
    "$bin" run examples/biaxial-sic-2d.toml --out "$out/sic-$tag" --set sample.from="$sample" \
        --set test.max_q_over_p="$q_dem" --set integration.threads="$threads" --set output.progress=off > /dev/null || true
  fi
  /usr/bin/python3 - "$out/sem-$tag" "$out/sic-$tag" "$n" "$seed" <<'EOF'
import csv, json, sys
sem_dir, sic_dir, n, seed = sys.argv[1:5]
sem, sic = json.load(open(sem_dir + "/summary.json")), json.load(open(sic_dir + "/summary.json"))
def rows(d):
    return [r for r in csv.DictReader(open(d + "/curve.csv")) if r["stage"] == "loading"]
def curve(d):
    return [float(r["q_over_p"]) for r in rows(d)], [float(r["eps_1"]) for r in rows(d)]
def at(q, e, x):
    for k in range(1, len(q)):
        if q[k - 1] <= x <= q[k]:
            return e[k - 1] + (e[k] - e[k - 1]) * (x - q[k - 1]) / (q[k] - q[k - 1])
    return float("nan")
q1 = sem["q1_over_p"]
stair = sic.get("first_stair_q_over_p")
burst = sic.get("first_burst_q_over_p")
first = sic.get("first_rearrangement_q_over_p")
x = 0.8 * q1
e_sem, e_dem = at(*curve(sem_dir), x), at(*curve(sic_dir), x)
dem = rows(sic_dir)
steps = [float(r["steps"]) for r in dem]
to_stair = float("nan")
if first is not None:
    k = min(range(len(dem)), key=lambda i: abs(float(dem[i]["q_over_p"]) - first))
    to_stair = sic["wall_seconds"] * (steps[k] - steps[0]) / (steps[-1] - steps[0])
nan = float("nan")
print(f"{int(n):6d} {int(seed):6d} {q1:8.4f} {stair if stair is not None else nan:10.4f} {burst if burst is not None else nan:10.4f} "
      f"{(first - q1) if first is not None else nan:8.4f} {(e_sem - e_dem) / e_dem:10.2e} "
      f"{sem['sem_seconds']:9.2f} {to_stair:12.1f} {sic['wall_seconds']:9.1f}  {sem['q1_reason'][:90]}")
EOF
  [ "${FINE:-0}" = 1 ] || continue
  window=${WINDOW:-0.001}
  read -r q_below q_above <<< "$(/usr/bin/python3 -c "import math; print(math.floor(($q1 - $window) * 1000) / 1000, math.ceil(($q1 + $window) * 1e5) / 1e5)")"
  below="$out/sic-$tag-to-$q_below"
  if [ ! -f "$below/final.sample" ]; then
    "$bin" run examples/biaxial-sic-2d.toml --out "$below" --set sample.from="$sample" --set test.max_q_over_p="$q_below" \
        --set integration.threads="$threads" --set output.progress=off > /dev/null || true
  fi
  if [ "${REUSE_DEM:-0}" != 1 ] || [ ! -f "$out/sic-fine-$tag/summary.json" ]; then
    "$bin" run examples/biaxial-sic-2d.toml --out "$out/sic-fine-$tag" --set sample.from="$below/final.sample" \
        --set test.start_q_over_p="$q_below" --set test.max_q_over_p="$q_above" --set test.dq_over_p="${FINE_DQ:-1e-5}" \
        --set test.tolerance="${FINE_TOL:-1e-7}" --set integration.threads="$threads" --set output.progress=off > /dev/null || true
  fi
  /usr/bin/python3 - "$out/sic-fine-$tag" "$q1" "$q_below" "$q_above" "${FINE_RATIO:-10}" <<'EOF'
import csv, json, statistics, sys
folder, q1, lo, hi, ratio = sys.argv[1], float(sys.argv[2]), sys.argv[3], sys.argv[4], float(sys.argv[5])
fine = json.load(open(folder + "/summary.json"))
rows = [r for r in csv.DictReader(open(folder + "/curve.csv")) if r["stage"] == "loading"]
q = [float(r["q_over_p"]) for r in rows]
steps = [float(rows[k]["eps_1"]) - float(rows[k - 1]["eps_1"]) for k in range(1, len(rows))]
median = statistics.median(steps)
# A fine increment's compliance also steps up where the tangent softens (an event of the network),
# by a few times: the stair is the first step of FINE_RATIO times the median, and the largest is shown.
first = next((k for k, d in enumerate(steps) if d > ratio * median), None)
largest = max(range(len(steps)), key=lambda k: steps[k])
text = f"       q1 {q1:.5f}; fine DEM from {lo} to {hi} ({fine['wall_seconds']:.0f} s): "
if first is None:
    text += f"no step of {ratio:g} times the median"
else:
    text += f"first step of {ratio:g} times the median at {q[first + 1]:.5f} ({q[first + 1] - q1:+.5f} from q1)"
text += f"; largest {steps[largest] / median:.3g} times the median at {q[largest + 1]:.5f} ({q[largest + 1] - q1:+.5f})"
burst = fine.get("first_burst_q_over_p")
if burst is None:
    text += "; no burst of kinetic energy"
else:
    text += f"; first burst ({fine['first_burst_energy_ratio']:.3g} times the median peak) at {burst:.5f} ({burst - q1:+.5f})"
print(text)
EOF
done
