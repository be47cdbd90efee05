#!/usr/bin/env bash
# Installs the Debian 12 packages staircase builds and runs with (README, "Dependencies").
set -euo pipefail
packages=(
  cmake g++ make pkg-config
  libeigen3-dev libtomlplusplus-dev libcli11-dev libfmt-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3-matplotlib
  python3-dev pybind11-dev python3-numpy python3-scipy python3-pytest   # the Python module and its tests
  libsuitesparse-dev
  libopenblas0-serial   # the BLAS that UMFPACK's and SuiteSparseQR's dense kernels call (3D SEM, h in 3D)
  coinor-libclp-dev
  libopenmpi-dev openmpi-bin   # optional: staircase ensemble across machines (mpirun)
)
# With --fuzz: Clang with libFuzzer and its OpenMP runtime (scripts/run-fuzzers.sh).
if [ "${1:-}" = "--fuzz" ]; then packages+=(clang libclang-rt-14-dev libomp-14-dev); fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
