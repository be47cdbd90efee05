#!/usr/bin/env bash
# Limit analysis timing (docs/performance.md): for each N, a 2D sample prepared as examples/prepare-2d.toml
# (frictionless compression at kappa = 1e5, then mu = 0.25; cached under OUT), then test.kind = "yield"
# on it; prints the network and LP sizes, q_u / P, the wall time of the whole analysis (network,
# assembly, Clp solve, recovery) and of the solve alone, and the growth exponent of the processor time with N
# between successive sizes. Times are wall and processor (cpu) seconds: on a machine shared with other
# jobs the wall time is inflated, the processor time is not (the solve is single-threaded).
#   bench/limit_bench.sh [build-dir] [N ...]      (default: build 1024 3025 4900)
set -euo pipefail
build=${1:-build}
shift || true
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(1024 3025 4900)
bin="$build/apps/staircase/staircase"
out=${OUT:-out/limit-bench}
mkdir -p "$out"
json() { /usr/bin/python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(d.get(sys.argv[2]))" "$@"; }
printf "%6s %9s %7s %8s %10s %9s %9s %9s %8s\n" N contacts rows columns qu/P limit_s limit_cpu solve_cpu growth
prev_n=""
prev_t=""
for n in "${sizes[@]}"; do
  sample="$out/prepared-$n/final.sample"
  [ -f "$sample" ] || "$bin" run examples/prepare-2d.toml --out "$out/prepared-$n" --set sample.n="$n" \
      --set output.progress=off > /dev/null
  "$bin" run examples/yield-2d.toml --out "$out/yield-$n" --set sample.from="$sample" --set output.progress=off > /dev/null
  s="$out/yield-$n/summary.json"
  t=$(json "$s" limit_cpu_seconds)
  growth=$(/usr/bin/python3 -c "import math,sys; a=sys.argv[1:]; print(f'{math.log(float(a[3])/float(a[1]))/math.log(float(a[2])/float(a[0])):.2f}' if a[0] else '-')" \
      "${prev_n:-}" "${prev_t:-}" "$n" "$t")
  printf "%6d %9d %7d %8d %10.6f %9.3f %9.3f %9.3f %8s\n" "$n" "$(json "$s" limit_network_contacts)" "$(json "$s" limit_lp_rows)" \
      "$(json "$s" limit_lp_columns)" "$(json "$s" qu_over_p)" "$(json "$s" limit_seconds)" "$t" "$(json "$s" limit_solve_cpu_seconds)" "$growth"
  prev_n=$n
  prev_t=$t
done
