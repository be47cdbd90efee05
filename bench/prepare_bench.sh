#!/usr/bin/env bash
# Wall time of sample preparation on this machine (theory 9.4): 2D frictionless packings of 256, 1024
# and 4900 disks (kappa = 1e5, tol = 1e-5), 3D states A, C and D of 4000 glass beads at 100 kPa
# (tol = 1e-4), and, as the in-run reference, the 1024-disk packing relaxed by the plain damped
# dynamics instead of FIRE. Prints one Markdown table row per run.
#   bench/prepare_bench.sh [build-dir]     (default: build)
#   SIZES_2D="256 1024" STATES_3D="A" N_3D=1000 bench/prepare_bench.sh   for a shorter run
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$here/build}/apps/staircase/staircase"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
sizes_2d="${SIZES_2D:-256 1024 4900}"
states_3d="${STATES_3D:-A C D}"
n_3d="${N_3D:-4000}"
py=/usr/bin/python3

row() {  # label folder
  "$py" - "$1" "$2/summary.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[2]))
print(f"| {sys.argv[1]} | {d['n']} | {d['wall_seconds']:.1f} | {d['steps']} | {d['phi']:.4f} | {d['z_star']:.3f} | "
      f"{d['rattler_fraction']:.3f} | {d['in_equilibrium']} | {d['threads']} |")
PY
}

echo "| run | N | wall s | steps | phi | z_star | x0 | equilibrium | threads |"
echo "|---|---|---|---|---|---|---|---|---|"
for n in $sizes_2d; do
  "$bin" run "$here/examples/prepare-2d.toml" --out "$out/2d-$n" --set sample.n="$n" --set output.save_sample=false >/dev/null || true
  row "2D frictionless, FIRE" "$out/2d-$n"
done
if [ -z "${SKIP_REFERENCE:-}" ]; then
  "$bin" run "$here/examples/prepare-2d.toml" --out "$out/2d-dyn" --set sample.n=1024 --set test.relaxation=dynamics \
    --set output.save_sample=false >/dev/null || true
  row "2D frictionless, damped dynamics (reference)" "$out/2d-dyn"
fi
for st in $states_3d; do
  "$bin" run "$here/examples/prepare-3d-$st.toml" --out "$out/3d-$st" --set sample.n="$n_3d" --set output.save_sample=false >/dev/null || true
  row "3D state $st, 100 kPa" "$out/3d-$st"
done
