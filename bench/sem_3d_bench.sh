#!/usr/bin/env bash
# The 3D SEM path against the SRC DEM on the same packings (docs/theory.md 10.5, docs/performance.md
# "3D SEM path against SRC DEM"): for each state (A, C) and N, prepares a packing of glass beads at
# 100 kPa (cached under OUT), follows the SEM path to q1, then runs the strain-rate-controlled DEM
# triaxial test at I = 1e-5 on the same packing to 1.1 times the SEM's last axial strain, and prints
# the wall times, the events, the time per event and the ratio DEM / SEM, measured in one run. One
# thread each, so that the two codes see the same machine.
#   bench/sem_3d_bench.sh [build-dir] [N ...]     (default: build 200; the issue: 4000, hours)
#   STATES="A" bench/sem_3d_bench.sh build 500
set -euo pipefail
build=${1:-build}
shift || true
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(200)
states=${STATES:-A C}
bin="$build/apps/staircase/staircase"
out=${OUT:-out/sem-3d-bench}
mkdir -p "$out"
json() { /usr/bin/python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(d.get(sys.argv[2]))" "$@"; }
last_eps_1() { /usr/bin/python3 -c "import csv,sys; r=list(csv.DictReader(open(sys.argv[1]))); print(max(float(x['eps_1']) for x in r))" "$1"; }
printf "%5s %6s %8s %9s %8s %10s %10s %9s %9s %8s\n" state N q1/P reason events sem_s ms/event dem_q/P dem_s dem/sem
for state in $states; do
  for n in "${sizes[@]}"; do
    tag="$state-$n"
    sample="$out/prepared-$tag/final.sample"
    [ -f "$sample" ] || "$bin" run "examples/prepare-3d-$state.toml" --out "$out/prepared-$tag" --set sample.n="$n" \
        --set integration.threads=1 --set output.progress=off > /dev/null
    "$bin" run examples/sem-3d.toml --out "$out/sem-$tag" --set sample.from="$sample" --set integration.threads=1 \
        --set output.progress=off > /dev/null || true
    q1=$(json "$out/sem-$tag/summary.json" q1_over_p)
    reason=$(json "$out/sem-$tag/summary.json" q1_reason | cut -c1-8 | tr ' ' '_')
    events=$(json "$out/sem-$tag/summary.json" events)
    sem_s=$(json "$out/sem-$tag/summary.json" sem_seconds)
    strain=$(/usr/bin/python3 -c "print(1.1 * $(last_eps_1 "$out/sem-$tag/curve.csv"))")
    "$bin" run examples/triaxial-src-3d.toml --out "$out/src-$tag" --set sample.from="$sample" \
        --set test.inertial_number=1e-5 --set test.max_axial_strain="$strain" \
        --set test.record_interval="$(/usr/bin/python3 -c "print($strain / 200)")" \
        --set integration.threads=1 --set output.progress=off > /dev/null || true
    dem_s=$(json "$out/src-$tag/summary.json" wall_seconds)
    dem_q=$(/usr/bin/python3 -c "import csv; print(max(float(x['q_over_p']) for x in csv.DictReader(open('$out/src-$tag/curve.csv'))))")
    /usr/bin/python3 -c "
q1,ev,sem,dq,dem=$q1,$events,$sem_s,$dem_q,$dem_s
print(f'{\"$state\":>5s} {$n:6d} {q1:8.4f} {\"$reason\":>9s} {ev:8d} {sem:10.2f} {1e3*sem/max(ev,1):10.2f} {dq:9.4f} {dem:9.2f} {dem/sem:8.3f}')"
  done
done
