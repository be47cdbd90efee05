#!/usr/bin/env bash
# Cost of the force indeterminacy h and mechanisms k (theory 13.1): for each N, a 2D sample prepared by
# examples/prepare-2d.toml (frictionless compression at kappa = 1e5, then friction 0.25; cached as
# SAMPLES/prepared-N/final.sample), measured with output.indeterminacy = true; prints h, k and the
# time of the count (network, equilibrium matrix and SuiteSparseQR rank). With BEADS=1 also the 3D
# periodic packing bench/data/pack3d_N4000.data (4000 beads, minutes).
#   bench/indeterminacy_bench.sh [build-dir] [N ...]      (default: build 1024 3025 4900)
#   SAMPLES=/path/with/prepared-N folders to reuse samples prepared elsewhere.
set -euo pipefail
build=${1:-build}
shift || true
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(1024 3025 4900)
bin="$build/apps/staircase/staircase"
out=${OUT:-out/indeterminacy-bench}
samples=${SAMPLES:-$out}
mkdir -p "$out"
json() { /usr/bin/python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(d.get(sys.argv[2]))" "$@"; }
row() {
  /usr/bin/python3 -c "
import json,sys; d=json.load(open(sys.argv[2]))
print(f\"{sys.argv[1]:>10} {d['z_star'] if 'z_star' in d else float('nan'):7.3f} {d['indeterminacy']:8d} {d['mechanisms']:6d} {d['indeterminacy_seconds']:10.3f}\")" "$@"
}
printf "%10s %7s %8s %6s %10s\n" N z_star h k seconds
for n in "${sizes[@]}"; do
  sample="$samples/prepared-$n/final.sample"
  [ -f "$sample" ] || "$bin" run examples/prepare-2d.toml --out "$samples/prepared-$n" --set sample.n="$n" \
      --set output.progress=off > /dev/null
  "$bin" run examples/measure.toml --out "$out/measure-$n" --set sample.from="$sample" --set sample.pressure=1 \
      --set output.indeterminacy=true --set output.progress=off > /dev/null
  row "$n" "$out/measure-$n/summary.json"
done
if [ "${BEADS:-0}" = 1 ]; then
  "$bin" run examples/measure.toml --out "$out/measure-3d" --set output.indeterminacy=true --set output.progress=off > /dev/null
  row "3D 4000" "$out/measure-3d/summary.json"
fi
