#!/usr/bin/env bash
# Builds and runs the whole myoface test suite, stage by stage, printing how long each took.
# This is the README's test command and what CI runs. Stages (all by default):
#   native   Release build with warnings as errors, every CTest test
# Usage: tools/run-tests.sh [stage...]
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS="${JOBS:-$(nproc)}"
stages=("$@")
[ "${#stages[@]}" -gt 0 ] || stages=(native)

tools/install-deps.sh

declare -A took
run_stage() {
  local name=$1; shift
  local t0=$SECONDS
  echo "=== stage $name ==="
  "$@"
  took[$name]=$((SECONDS - t0))
  echo "=== stage $name: ${took[$name]} s ==="
}

stage_native() {
  cmake --preset ci -G Ninja
  cmake --build --preset ci -j"$JOBS"
  ctest --preset ci -j"$JOBS"
}

for s in "${stages[@]}"; do
  run_stage "$s" "stage_$s"
done
echo "=== stage times ==="
for s in "${stages[@]}"; do printf '%-10s %5d s\n' "$s" "${took[$s]}"; done
