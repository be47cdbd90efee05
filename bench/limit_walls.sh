#!/usr/bin/env bash
# The limit load q_u / P against N with frictionless and with frictional walls (docs/theory.md 12,
# "Walls"), both LPs solved (test.limit_check = true). For each N and seed: examples/yield-2d.toml
# prepares the sample (frictionless walls) and analyses it with frictionless walls; a second run
# analyses the same prepared.sample with contact.wall_friction = MU_W (the geometry is the same,
# only the walls' cones differ: preparing with frictional walls is another sample, and often loses
# equilibrium when friction is set). Prints, per sample: the network's grains, q_u / P with both
# walls, the relative duality gaps |q_static - q_kinematic| / q_static, and the processor times of
# the static and kinematic Clp solves (frictional walls), and the wall time of the first run
# (preparation and both LPs). Samples are cached under OUT.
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
printf "%6s %4s %6s %11s %11s %9s %9s %9s %9s %9s %9s\n" N seed grains "qu/P(mu_w=0)" "qu/P(mu_w=$mu_w)" \
  gap_0 gap_mu static_s kinem_s run_s
for n in "${sizes[@]}"; do
  for seed in "${seeds[@]}"; do
    plain="$out/n$n-s$seed-frictionless"
    rough="$out/n$n-s$seed-wall$mu_w"
    common=(--set test.limit_check=true --set integration.threads="$threads" --set output.progress=off)
    [ -f "$plain/summary.json" ] && [ -f "$plain/prepared.sample" ] ||
      "$bin" run examples/yield-2d.toml --out "$plain" --set sample.n="$n" --set sample.seed="$seed" \
        "${common[@]}" > /dev/null || true
    [ -f "$plain/prepared.sample" ] || { printf "%6d %4d   (preparation failed: see %s)\n" "$n" "$seed" "$plain"; continue; }
    "$bin" run examples/yield-2d.toml --out "$rough" --set sample.from="$plain/prepared.sample" \
      --set contact.wall_friction="$mu_w" "${common[@]}" > /dev/null || true
    p="$plain/summary.json"
    r="$rough/summary.json"
    printf "%6d %4d %6d %11.6f %11.6f %9.1e %9.1e %9.3f %9.3f %9.1f\n" "$n" "$seed" "$(json "$p" limit_network_grains)" \
      "$(json "$p" qu_over_p)" "$(json "$r" qu_over_p)" "$(json "$p" qu_duality_gap)" "$(json "$r" qu_duality_gap)" \
      "$(json "$r" limit_solve_cpu_seconds)" "$(json "$r" limit_kinematic_solve_cpu_seconds)" "$(json "$p" wall_seconds)"
  done
done
