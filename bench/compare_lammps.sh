#!/usr/bin/env bash
# Side-by-side timing of the DEM step, staircase against LAMMPS, on the same 4000-sphere dense periodic
# packing with the same Hertz-Mindlin law, time step, friction and skin (bench/data). The two codes
# take turns (L S L S ...) so that both see the same machine state; the script prints each round and
# the median ratio of microseconds per particle-step (staircase / LAMMPS). LAMMPS runs its fastest
# style for this law, pair gran/hertz/history (-var pstyle hertzhist), on one core.
#
#   bench/compare_lammps.sh                 # 5 rounds of 2000 steps, staircase on 1 and 2 threads
#   ROUNDS=3 STEPS=1000 bench/compare_lammps.sh
#   LAMMPS_MPI=0 bench/compare_lammps.sh    # without the LAMMPS 2-rank column (needs mpirun)
#
# Needs Debian's lammps package (installed here if missing, as root) and builds staircase twice: in
# build-bench with -march=native (STAIRCASE_NATIVE=ON), as a user of a workstation may, and in
# build-default as the README builds it (portable, its kernels chosen at run time for the CPU,
# core/multiversion.hpp; DEFAULT_BUILD=DIR takes an existing build of that kind instead).
set -euo pipefail
cd "$(dirname "$0")/.."
ROUNDS=${ROUNDS:-5}
STEPS=${STEPS:-2000}
DATA=${DATA:-bench/data/pack3d_N4000.data}
INPUT=${INPUT:-bench/data/in.bench3d}
[ -f "$DATA" ] || { echo "missing $DATA (set DATA=...)" >&2; exit 2; }
[ -f "$INPUT" ] || { echo "missing $INPUT (set INPUT=...)" >&2; exit 2; }

if ! command -v lmp >/dev/null; then
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q lammps >/dev/null
fi
cmake -S . -B build-bench -DCMAKE_BUILD_TYPE=Release -DSTAIRCASE_NATIVE=ON -DSTAIRCASE_BUILD_TESTS=OFF \
  -DSTAIRCASE_BUILD_BENCH=OFF >/dev/null
cmake --build build-bench -j"$(nproc)" --target staircase_cli >/dev/null
STAIRCASE=build-bench/apps/staircase/staircase
default_build=${DEFAULT_BUILD:-build-default}
if [ -z "${DEFAULT_BUILD:-}" ]; then
  cmake -S . -B build-default -DCMAKE_BUILD_TYPE=Release -DSTAIRCASE_BUILD_TESTS=OFF -DSTAIRCASE_BUILD_BENCH=OFF >/dev/null
  cmake --build build-default -j"$(nproc)" --target staircase_cli >/dev/null
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp "$DATA" "$work/data.pack3d_N4000"
cp "$INPUT" "$work/in.bench3d"
# Timed from a copy: on one host the binary as the linker had just written it ran
# 20 % slower on one thread than any byte-identical copy of it (0.081 against 0.066 us per
# particle-step, alternated, three times; copying LAMMPS's library changed nothing for LAMMPS).
cp "$STAIRCASE" "$work/staircase"
STAIRCASE="$work/staircase"
cp "$default_build/apps/staircase/staircase" "$work/staircase-default"

# Microseconds per particle-step of the last LAMMPS run: "Loop time of T on P procs for S steps with N atoms".
lammps_log_us() { awk '/^Loop time of/ {print 1e6 * $4 / ($12 * $9)}' "$work/log.lammps"; }

lammps_us() {
  (cd "$work" && OMP_NUM_THREADS=1 lmp -in in.bench3d -var mode static -var pstyle hertzhist -var steps "$STEPS" \
      -log log.lammps >/dev/null)
  lammps_log_us
}

# LAMMPS on 2 MPI ranks (its domain decomposition, ghost atoms exchanged by message): the reference for
# what two cores of this host give a DEM step. How well two threads scale depends on where the host
# puts its vCPUs (a cache-line round trip between them of 0.10 to 0.5 us was seen on one VM), so the
# two-thread speedup of staircase is read against this one, measured in the same round. Off with
# LAMMPS_MPI=0, or where mpirun is missing (prints nan).
lammps_mpi2_us() {
  if [ "${LAMMPS_MPI:-1}" = 0 ] || ! command -v mpirun >/dev/null; then echo nan; return; fi
  local root=()
  [ "$(id -u)" -eq 0 ] && root=(--allow-run-as-root)
  (cd "$work" && OMP_NUM_THREADS=1 mpirun "${root[@]}" -np 2 lmp -in in.bench3d -var mode static -var pstyle hertzhist \
      -var steps "$STEPS" -log log.lammps >/dev/null 2>&1) || { echo nan; return; }
  lammps_log_us
}

# Same law (E = 70 GPa, nu = 0.3), friction 0.3, time step 3.4e-7 s, skin 0.2 mm as in.bench3d; normal
# damping zeta = 0.103 gives the restitution 0.7 of the LAMMPS input for Hertz contacts (docs/validation.md 1.3).
staircase_us() {
  OMP_NUM_THREADS=$1 "${2:-$STAIRCASE}" bench dem --sample "$work/data.pack3d_N4000" --steps "$STEPS" --threads "$1" \
    --dt 3.4e-7 --set contact.friction=0.3 --set contact.damping=0.103 --set integration.skin=0.2 \
    | awk -F': ' '/microseconds per particle-step/ {print $2}'
}

median() { sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }

echo "default build: kernels $("$work/staircase-default" bench dem --sample "$work/data.pack3d_N4000" --steps 1 --threads 1 \
  | awk -F': ' '/^kernels/ {print $2}')"
printf '%-6s %14s %16s %16s %18s %10s %12s %14s %16s\n' round lammps_us staircase_1t_us staircase_2t_us default_1t_us ratio_1t \
  speedup_2t lammps_speedup_2 ratio_default_1t
: >"$work/rows"
for r in $(seq "$ROUNDS"); do
  l=$(lammps_us)
  l2=$(lammps_mpi2_us)
  s1=$(staircase_us 1)
  s2=$(staircase_us 2)
  d1=$(staircase_us 1 "$work/staircase-default")
  ratio=$(awk -v a="$s1" -v b="$l" 'BEGIN {print a / b}')
  speed=$(awk -v a="$s1" -v b="$s2" 'BEGIN {print a / b}')
  lspeed=$(awk -v a="$l" -v b="$l2" 'BEGIN {print (b == "nan") ? "nan" : a / b}')
  dratio=$(awk -v a="$d1" -v b="$l" 'BEGIN {print a / b}')
  printf '%-6s %14.5f %16.5f %16.5f %18.5f %10.3f %12.3f %14s %16.3f\n' "$r" "$l" "$s1" "$s2" "$d1" "$ratio" "$speed" "$lspeed" \
    "$dratio"
  echo "$ratio $speed $lspeed $dratio" >>"$work/rows"
done
echo "median ratio default build (1 thread)/LAMMPS(hertzhist, 1 core): $(cut -d' ' -f4 "$work/rows" | median)"
echo "median ratio staircase(1 thread)/LAMMPS(hertzhist, 1 core): $(cut -d' ' -f1 "$work/rows" | median)"
echo "median speedup staircase 2 threads over 1 thread: $(cut -d' ' -f2 "$work/rows" | median)"
if ! grep -q nan "$work/rows"; then
  echo "median speedup LAMMPS 2 MPI ranks over 1 (the host's reference): $(cut -d' ' -f3 "$work/rows" | median)"
fi
"$STAIRCASE" bench dem --sample "$work/data.pack3d_N4000" --steps 10 --threads 1 --dt 3.4e-7 \
  | grep -E 'bytes per particle|KiB per particle|contacts per particle'
