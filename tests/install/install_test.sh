#!/usr/bin/env bash
# Installs the build tree into a temporary prefix, then configures, builds and runs the project of
# consumer/ against it with find_package(staircase), as an outside user's project would.
#   install_test.sh BUILD_DIR WORK_DIR
set -euo pipefail
build=$1
work=$2
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work"
cmake --install "$build" --prefix "$work/prefix" > "$work.install.log" 2>&1 || { cat "$work.install.log"; exit 1; }
cmake -S "$here/consumer" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release
cmake --build "$work/build"
"$work/build/consumer"
test -x "$work/prefix/bin/staircase"
test -f "$work/prefix/share/staircase/studies/reproduce.toml"
"$work/prefix/bin/staircase" keys > /dev/null
