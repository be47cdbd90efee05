#!/usr/bin/env bash
# The limit load q_u / P against N with frictionless and with frictional walls (docs/theory.md 12,
# "Walls"), both LPs solved (test.limit_check = true). For each N and seed, examples/yield-2d.toml
# prepares the sample (frictionless walls, cached under OUT); then two analyses of the same
# prepared.sample, with contact.wall_friction = 0 and = MU_W: the geometry is the same, only the
# walls' cones differ (preparing with frictional walls would be another sample, and often loses
# equilibrium when friction is set). Prints, per sample: the network's grains, q_u / P with both
# walls, the relative duality gaps |q_static - q_kinematic| / q_static, the processor times of the
# static and kinematic Clp solves (frictional walls), and the wall time of the preparation run.
#   bench/limit_walls.sh [build-dir] [N ...]          (default: build 256 1024)
#   SEEDS="1 2" MU_W=0.25 THREADS=1 OUT=out/limit-walls bench/limit_walls.sh build 256 1024 3025
set -euo pipefail
build=${1:-build}
shift || true
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(256 1024)
seeds=(${SEEDS:-1 2})
mu_w=${MU_W:-0.25}
threads=${THREADS:-1}
bin="$build/apps/staircase/staircase"
out=${OUT:-out/limit-walls}
mkdir -p "$out"
json() { /usr/bin/python3 -c "import json,sys; d=json.load(open(sys.argv[1])); v=d.get(sys.argv[2]); print('nan' if v is None else v)" "$@"; }
printf "%6s %4s %6s %11s %11s %9s %9s %9s %9s %9s\n" N seed grains "qu/P(mu_w=0)" "qu/P(mu_w=$mu_w)" \
  gap_0 gap_mu static_s kinem_s prep_s
common=(--set test.limit_check=true --set integration.threads="$threads" --set output.progress=off)
for n in "${sizes[@]}"; do
  for seed in "${seeds[@]}"; do
    prep="$out/n$n-s$seed-prepare"
    sample="$prep/prepared.sample"
    [ -f "$sample" ] || "$bin" run examples/yield-2d.toml --out "$prep" --set sample.n="$n" --set sample.seed="$seed" \
      "${common[@]}" > /dev/null || true
    [ -f "$sample" ] || { printf "%6d %4d   (preparation failed: see %s)\n" "$n" "$seed" "$prep"; continue; }
    for mu in 0 "$mu_w"; do
      "$bin" run examples/yield-2d.toml --out "$out/n$n-s$seed-wall$mu" --set sample.from="$sample" \
        --set contact.wall_friction="$mu" "${common[@]}" > /dev/null || true
    done
    p="$out/n$n-s$seed-wall0/summary.json"
    r="$out/n$n-s$seed-wall$mu_w/summary.json"
    printf "%6d %4d %6d %11.6f %11.6f %9.1e %9.1e %9.3f %9.3f %9.1f\n" "$n" "$seed" "$(json "$p" limit_network_grains)" \
      "$(json "$p" qu_over_p)" "$(json "$r" qu_over_p)" "$(json "$p" qu_duality_gap)" "$(json "$r" qu_duality_gap)" \
      "$(json "$r" limit_solve_cpu_seconds)" "$(json "$r" limit_kinematic_solve_cpu_seconds)" "$(json "$prep/summary.json" wall_seconds)"
  done
done
