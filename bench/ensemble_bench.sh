#!/usr/bin/env bash
# Parallel efficiency of `staircase ensemble` (docs/performance.md, "Ensembles"): the same K samples (2D biaxial
# SIC tests of N disks, prepared first, one OpenMP thread each) run with --jobs 1, --jobs 2 and,
# if mpirun is there, `mpirun -np 2 ... --jobs 1`, each into a fresh folder, ROUNDS times in turns;
# prints the median wall times, the speed-up T1 / T2 and the efficiency T1 / (2 T2), and checks that
# the three give the same scalar table (the wall-time rows aside).
#   bench/ensemble_bench.sh [build-dir]     env: K (8), N (256), ROUNDS (3), OUT (out/ensemble-bench)
set -euo pipefail
build=${1:-build}
bin="$(cd "$build" && pwd)/apps/staircase/staircase"
K=${K:-8}
N=${N:-256}
ROUNDS=${ROUNDS:-3}
out=${OUT:-out/ensemble-bench}
rm -rf "$out"
mkdir -p "$out"
sets=(--set sample.n="$N" --set test.max_q_over_p=0.3 --set test.dq_over_p=0.01 --set contact.kappa=1e4
      --set integration.threads=1 --set output.progress=off)
ensemble() {  # folder, jobs, then the launcher (empty, or mpirun and its options)
  local folder=$1 jobs=$2
  shift 2
  local start end
  start=$(date +%s.%N)
  "$@" "$bin" ensemble examples/biaxial-sic-2d.toml --samples "$K" --out "$folder" --jobs "$jobs" "${sets[@]}" \
      > /dev/null 2>&1 ||
    { echo "ensemble $folder failed (see $folder/ensemble.log)" >&2; exit 1; }
  end=$(date +%s.%N)
  echo "$end - $start" | bc
}
have_mpi=0
command -v mpirun > /dev/null && have_mpi=1
t1=() t2=() tm=()
for r in $(seq 1 "$ROUNDS"); do
  t1+=("$(ensemble "$out/j1-$r" 1)")
  t2+=("$(ensemble "$out/j2-$r" 2)")
  [ $have_mpi = 0 ] || tm+=("$(ensemble "$out/mpi2-$r" 1 mpirun -np 2 --allow-run-as-root --oversubscribe)")
done
same() { diff <(grep -v -e seconds -e '^threads,' "$1/statistics/scalars.csv") \
              <(grep -v -e seconds -e '^threads,' "$2/statistics/scalars.csv") > /dev/null && echo yes || echo NO; }
/usr/bin/python3 - "$K" "$N" "${t1[*]}" "${t2[*]}" "${tm[*]:-}" "$(same "$out/j1-1" "$out/j2-1")" \
    "$( [ $have_mpi = 0 ] && echo - || same "$out/j1-1" "$out/mpi2-1")" "$out" <<'PY'
import glob, json, statistics, sys
k, n = sys.argv[1], sys.argv[2]
t1, t2 = [float(x) for x in sys.argv[3].split()], [float(x) for x in sys.argv[4].split()]
tm = [float(x) for x in sys.argv[5].split()] if sys.argv[5].strip() else []
m1, m2 = statistics.median(t1), statistics.median(t2)
print(f"K = {k} samples of N = {n} disks (SIC to q = 0.3 P), median of {len(t1)} rounds")
print(f"--jobs 1: {m1:7.2f} s   (rounds: {', '.join(f'{x:.2f}' for x in t1)})")
print(f"--jobs 2: {m2:7.2f} s   (rounds: {', '.join(f'{x:.2f}' for x in t2)})  speed-up {m1/m2:.2f}, efficiency {m1/(2*m2):.2f}")
if tm:
    mm = statistics.median(tm)
    print(f"mpirun -np 2: {mm:7.2f} s (rounds: {', '.join(f'{x:.2f}' for x in tm)})  speed-up {m1/mm:.2f}, efficiency {m1/(2*mm):.2f}")
print(f"same scalar table: --jobs 2 {sys.argv[6]}, mpirun -np 2 {sys.argv[7]}")
# The efficiency split in two: the scheduler's (the share of the wall time during which the slots
# were running samples) and the machine's (how much slower one sample runs beside another).
def sample_seconds(prefix):
    return [sum(json.load(open(f))["seconds"] for f in glob.glob(d + "/samples/*/status.json"))
            for d in sorted(glob.glob(f"{sys.argv[8]}/{prefix}-*"))]
s1, s2 = sample_seconds("j1"), sample_seconds("j2")
print(f"slot occupancy (sum of sample wall times / (slots x ensemble wall time)): --jobs 1 "
      f"{statistics.median(a / b for a, b in zip(s1, t1)):.2f}, --jobs 2 {statistics.median(a / (2 * b) for a, b in zip(s2, t2)):.2f}")
print(f"one sample's wall time, --jobs 2 over --jobs 1: {statistics.median(s2) / statistics.median(s1):.2f} "
      "(1 on two free cores; 2 when the cores are busy with other work)")
load = open("/proc/loadavg").read().split()[0]
print(f"load average at the end: {load} on {len(open('/proc/cpuinfo').read().split('processor')) - 1} cores")
PY
