#!/usr/bin/env bash
# Wall time of the DEM loading tests (theory 9.8), and the triaxial test side by side with LAMMPS.
#
#   1. 3D strain-rate-controlled triaxial test (triaxial_src) of 4000 glass beads at P = 100 kPa to
#      STRAIN (1 %) of axial strain at I = 1e-3, staircase on 1 and 2 threads, and the same test in
#      LAMMPS (bench/data/in.bench3d, mode triax: fix deform along z plus fix press/berendsen on x and
#      y, coupled; pair gran/hertz/history, one core), in turns, ROUNDS times; the same law (E = 70
#      GPa, nu = 0.3), friction 0.3, time step 3.4e-7 s, skin 0.2 mm, restitution 0.7 (zeta = 0.103),
#      and the same axial rate (staircase's, from I, passed to LAMMPS).
#   2. 2D stress-increment-controlled biaxial test (biaxial_sic, examples/biaxial-sic-2d.toml) of
#      N_SIC disks (1024) to q = 0.5 P, on 1 thread, from a sample prepared once and cached.
#
# The 3D sample is, by default, the 4000-bead packing of bench/data (isotropic compression to
# 100 kPa with friction 0.02, phi = 0.627: dense and well coordinated, as state A). PREPARE_A=N
# prepares a true state A sample of N beads with staircase instead (examples/prepare-3d-A.toml;
# for N = 4000 more than 10 minutes on 2 cores), exports it as a LAMMPS data file and caches both.
# Both codes start from the same data file. Times are the wall times of the whole processes (input
# read and set-up included, as a user sees them); steps per second count the test's steps only.
#
#   bench/loading_bench.sh [build-dir]          default build dir: build (Release)
#   ROUNDS=3 STRAIN=0.01 N_SIC=1024 PREPARE_A=0 OUT=out/loading-bench PSTYLE=hertzhist   (the defaults)
#   N_SIC=256 bench/loading_bench.sh build      a shorter run (about a minute)
#   PREPARE_A=4000 bench/loading_bench.sh       the issue's state A sample (prepared once, cached)
#
# Prepared samples are kept under $OUT/cache (delete it to prepare again); each run's result
# folders are under $OUT/runs. Prints Markdown tables.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
bin="$(cd "${1:-$here/build}" && pwd)/apps/staircase/staircase"
[ -x "$bin" ] || { echo "no staircase binary at $bin (build first, or give the build folder)" >&2; exit 2; }
command -v lmp >/dev/null || { echo "LAMMPS (lmp) is not installed: apt-get install lammps" >&2; exit 2; }
ROUNDS=${ROUNDS:-3}
STRAIN=${STRAIN:-0.01}
N_SIC=${N_SIC:-1024}
PREPARE_A=${PREPARE_A:-0}
PSTYLE=${PSTYLE:-hertzhist}
OUT=${OUT:-$here/out/loading-bench}
mkdir -p "$OUT/cache" "$OUT/runs"
OUT="$(cd "$OUT" && pwd)"
py=/usr/bin/python3
now() { date +%s.%N; }

# ---- the 3D sample --------------------------------------------------------------------------
if [ "$PREPARE_A" != 0 ]; then
  cache="$OUT/cache/A-N$PREPARE_A"
  if [ ! -f "$cache/final.data" ]; then
    echo "preparing a state A sample of $PREPARE_A beads (cached in $cache) ..." >&2
    "$bin" run "$here/examples/prepare-3d-A.toml" --out "$cache" --set sample.n="$PREPARE_A" \
      --set output.lammps_data=true --set output.progress=off >/dev/null
  fi
  data="$cache/final.data"
  sample_label="state A, prepared by staircase (N = $PREPARE_A)"
else
  data="$here/bench/data/pack3d_N4000.data"
  sample_label="bench/data/pack3d_N4000.data (N = 4000)"
fi

# ---- triaxial: staircase --------------------------------------------------------------------
cat >"$OUT/runs/triaxial.toml" <<EOF
[test]
kind = "triaxial_src"
inertial_number = 1.0e-3
max_axial_strain = $STRAIN
record_interval = 1.0e-4
damping = 0.103
[contact]
friction = 0.3
[integration]
time_step = 3.4e-7
skin = 0.2
[output]
vtk = false
save_sample = false
progress = "off"
EOF

staircase_triaxial() {  # threads round -> prints "wall steps strain_rate q_over_p"
  local dir="$OUT/runs/triaxial-$1t-$2" t0 t1
  t0=$(now)
  OMP_NUM_THREADS=$1 "$bin" run "$OUT/runs/triaxial.toml" --out "$dir" --set sample.from="$data" \
    --set integration.threads="$1" >/dev/null
  t1=$(now)
  "$py" - "$dir" "$t0" "$t1" <<'PY'
import csv, json, sys
d = json.load(open(sys.argv[1] + "/summary.json"))
rows = list(csv.DictReader(open(sys.argv[1] + "/curve.csv")))
steps = int(rows[-1]["steps"]) - int(rows[0]["steps"])
print(float(sys.argv[3]) - float(sys.argv[2]), steps, repr(d["strain_rate"]), d["q_over_p"])
PY
}

# ---- triaxial: LAMMPS -----------------------------------------------------------------------
lmpdir="$OUT/runs/lammps"
mkdir -p "$lmpdir"
cp "$data" "$lmpdir/data.sample"
lammps_triaxial() {  # erate steps -> prints "wall loop_seconds q_over_P0 eps_z"
  sed -e "s/^variable erate equal .*/variable erate equal $1/" "$here/bench/data/in.bench3d" >"$lmpdir/in.triax"
  local t0 t1
  t0=$(now)
  (cd "$lmpdir" && OMP_NUM_THREADS=1 lmp -in in.triax -var data data.sample -var mode triax -var pstyle "$PSTYLE" \
     -var steps "$2" -var csv triax.csv -log log.triax >/dev/null)
  t1=$(now)
  awk -v t0="$t0" -v t1="$t1" '/^Loop time of/ {loop = $4} /^BENCH3D/ {for (i = 1; i <= NF; i++) {split($i, kv, "=");
       v[kv[1]] = kv[2]}} END {printf "%.3f %s %.4f %s\n", t1 - t0, loop, v["q"] / 1.0e5, v["eps_z"]}' "$lmpdir/log.triax"
}

median() { sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }

echo "### Triaxial (SRC), $sample_label, to eps_1 = $STRAIN at I = 1e-3, $ROUNDS rounds"
echo
echo "| round | staircase 1t s | staircase 2t s | LAMMPS s (loop s) | steps | staircase 1t steps/s | 2t steps/s | ratio 1t/LAMMPS | ratio 2t/LAMMPS | q/P at the end: staircase, LAMMPS |"
echo "|---|---|---|---|---|---|---|---|---|---|"
: >"$OUT/runs/ratios"
for r in $(seq "$ROUNDS"); do
  read -r s1 steps rate q1 < <(staircase_triaxial 1 "$r")
  read -r s2 steps2 _ _ < <(staircase_triaxial 2 "$r")
  lsteps=$(awk -v e="$STRAIN" -v r="$rate" 'BEGIN {s = e / (r * 3.4e-7); n = int(s); if (n < s) n++; print n}')
  read -r lw lloop lq leps < <(lammps_triaxial "$rate" "$lsteps")
  awk -v r="$r" -v s1="$s1" -v s2="$s2" -v lw="$lw" -v ll="$lloop" -v n="$steps" -v q1="$q1" -v lq="$lq" -v ln="$lsteps" \
    'BEGIN {printf "| %d | %.2f | %.2f | %.2f (%.2f) | %d (LAMMPS %d) | %.0f | %.0f | %.3f | %.3f | %.3f, %.3f |\n",
            r, s1, s2, lw, ll, n, ln, n / s1, n / s2, s1 / lw, s2 / lw, q1, lq}'
  echo "$s1 $s2 $lw $steps" >>"$OUT/runs/ratios"
done
echo
echo "median wall time ratio staircase(1 thread)/LAMMPS(1 core): $(awk '{print $1 / $3}' "$OUT/runs/ratios" | median)"
echo "median wall time ratio staircase(2 threads)/LAMMPS(1 core): $(awk '{print $2 / $3}' "$OUT/runs/ratios" | median)"
echo "median speed-up of staircase, 2 threads over 1: $(awk '{print $1 / $2}' "$OUT/runs/ratios" | median)"
echo "median staircase steps per second, 1 thread: $(awk '{print $4 / $1}' "$OUT/runs/ratios" | median)"
echo

# ---- biaxial SIC 2D -------------------------------------------------------------------------
prep2d="$OUT/cache/2d-N$N_SIC"
if [ ! -f "$prep2d/final.sample" ]; then
  echo "preparing a 2D sample of $N_SIC disks (cached in $prep2d) ..." >&2
  "$bin" run "$here/examples/prepare-2d.toml" --out "$prep2d" --set sample.n="$N_SIC" --set output.vtk=false \
    --set output.progress=off >/dev/null
fi
sic="$OUT/runs/sic-$N_SIC"
t0=$(now)
set +e
"$bin" run "$here/examples/biaxial-sic-2d.toml" --out "$sic" --set sample.from="$prep2d/final.sample" \
  --set test.max_q_over_p=0.5 --set integration.threads=1 --set output.progress=off --set output.save_sample=false >/dev/null
code=$?
set -e
t1=$(now)
echo "### Biaxial (SIC), 2D, $N_SIC disks, dq = 1e-3 P to q = 0.5 P, 1 thread (exit code $code)"
echo
"$py" - "$sic" "$t0" "$t1" <<'PY'
import csv, json, sys
d = json.load(open(sys.argv[1] + "/summary.json"))
rows = list(csv.DictReader(open(sys.argv[1] + "/curve.csv")))
steps = int(rows[-1]["steps"]) - int(rows[0]["steps"])
wall = float(sys.argv[3]) - float(sys.argv[2])
print("| N | wall s | steps | steps/s | increments | last q/P in equilibrium | end |")
print("|---|---|---|---|---|---|---|")
print(f"| {d['n']} | {wall:.1f} | {steps} | {steps / wall:.0f} | {d['increments']} | "
      f"{d['last_equilibrium_q_over_p']:.3f} | {d['reason']} |")
PY
