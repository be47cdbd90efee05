#!/usr/bin/env bash
# SEM against SIC DEM on the same 2D samples (issue: static elastoplastic method, benchmark):
# for each N, prepares a frictionless-compressed sample (kappa = 1e5, cached under OUT), follows
# the SEM path to q1, then runs the SIC DEM test of the same sample to the same q, and prints the
# wall times, the events, the time per event and the ratio DEM / SEM, measured in one run.
#   bench/sem_bench.sh [build-dir] [N ...]        (default: build 400 1024; the issue: 1024 3025 4900)
set -euo pipefail
build=${1:-build}
shift || true
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(400 1024)
bin="$build/apps/staircase/staircase"
out=${OUT:-out/sem-bench}
mkdir -p "$out"
json() { /usr/bin/python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(d.get(sys.argv[2]))" "$@"; }
# Also where the SEM's time goes (summary.json): the sparse factorizations of K0 (factor_s), the
# triangular solves with their low-rank (Woodbury) corrections (solve_s), and the rest, the passes
# over the contacts at each status iteration, move and correction (other_s).
printf "%6s %8s %8s %10s %12s %10s %10s %8s %9s %9s %9s\n" N q1/P events sem_s ms/event dem_q/P dem_s dem/sem factor_s solve_s other_s
for n in "${sizes[@]}"; do
  sample="$out/prepared-$n/final.sample"
  [ -f "$sample" ] || "$bin" run examples/prepare-2d.toml --out "$out/prepared-$n" --set sample.n="$n" \
      --set output.progress=off > /dev/null
  "$bin" run examples/sem-2d.toml --out "$out/sem-$n" --set sample.from="$sample" --set output.progress=off > /dev/null || true
  q1=$(json "$out/sem-$n/summary.json" q1_over_p)
  events=$(json "$out/sem-$n/summary.json" events)
  sem_s=$(json "$out/sem-$n/summary.json" sem_seconds)
  # DEM to the same load, on the increments of the SEM rows (0.01 P), rounded down.
  q_dem=$(/usr/bin/python3 -c "import math; print(max(0.01, math.floor($q1 * 100) / 100))")
  "$bin" run examples/biaxial-sic-2d.toml --out "$out/sic-$n" --set sample.from="$sample" \
      --set test.max_q_over_p="$q_dem" --set output.progress=off > /dev/null || true
  dem_s=$(json "$out/sic-$n/summary.json" wall_seconds)
  dem_q=$(json "$out/sic-$n/summary.json" last_equilibrium_q_over_p)
  factor_s=$(json "$out/sem-$n/summary.json" sem_factor_seconds)
  solve_s=$(json "$out/sem-$n/summary.json" sem_solve_seconds)
  /usr/bin/python3 -c "
n,q1,ev,sem,dq,dem,fs,ss=$n,$q1,$events,$sem_s,$dem_q,$dem_s,$factor_s,$solve_s
print(f'{n:6d} {q1:8.4f} {ev:8d} {sem:10.3f} {1e3*sem/max(ev,1):12.2f} {dq:10.3f} {dem:10.2f} {dem/sem:8.1f} {fs:9.2f} {ss:9.2f} {sem-fs-ss:9.2f}')"
done
