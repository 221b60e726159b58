#!/usr/bin/env bash
# Cross-builds myoface for an ARM board and runs its tests under QEMU user-mode emulation.
#
#   tools/cross-build.sh ARCH [stage...] [-- extra cmake configure arguments]
#     ARCH    aarch64 (arm64) or armhf (32-bit): the whole project either way (libcamera,
#             dlib, the CLI, every test), from Debian multiarch packages
#     stages  host configure build test package   (default: host configure build test)
#
# Environment: BUILD_DIR (default build-<ARCH>), HOST_DIR (default build-host), JOBS
# (default nproc), MYOFACE_SYSROOT (cross-compile against a Pi's root file system instead
# of Debian multiarch packages), INSTALL_DEPS=1 (run tools/install-cross-deps.sh first;
# needs root), CTEST_EXCLUDE (regex of tests the test stage leaves out), MYOFACE_SOAK_FRAMES
# (the soak test's frames under emulation, default 20000).
#
# Why a "host" stage: the default rig is compiled into the runtime at build time by
# myoface-rigc, which must run on the build machine. It is built here natively (just that
# target, tools/tests/platform off: ~40 s) and handed to the cross configure as
# MYOFACE_HOST_RIGC. Without it runtime/default_rig falls back to an ExternalProject doing
# the same inside the cross build directory.
set -euo pipefail
cd "$(dirname "$0")/.."
src=$PWD

usage() { sed -n '2,19p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
[ $# -ge 1 ] || usage
arch=$1; shift
case "$arch" in
  aarch64|arm64) arch=aarch64; toolchain=toolchains/aarch64-linux-gnu.cmake; deb_arch=arm64
                 arch_args=() ;;
  armhf|arm)     arch=armhf; toolchain=toolchains/arm-linux-gnueabihf.cmake; deb_arch=armhf
                 arch_args=() ;;
  -h|--help) usage ;;
  *) echo "cross-build: unknown architecture '$arch' (aarch64 or armhf)" >&2; exit 2 ;;
esac

stages=()
extra=()
while [ $# -gt 0 ]; do
  if [ "$1" = "--" ]; then shift; extra=("$@"); break; fi
  stages+=("$1"); shift
done
[ "${#stages[@]}" -gt 0 ] || stages=(host configure build test)

BUILD_DIR=${BUILD_DIR:-build-$arch}
HOST_DIR=${HOST_DIR:-build-host}
JOBS=${JOBS:-$(nproc)}
host_rigc="$src/$HOST_DIR/tools/rigc/myoface-rigc"
case "$HOST_DIR" in /*) host_rigc="$HOST_DIR/tools/rigc/myoface-rigc" ;; esac

if [ "${INSTALL_DEPS:-0}" = 1 ]; then
  tools/install-cross-deps.sh "$deb_arch"
fi

stage_host() {
  # One build of the host directory at a time: tools/run-tests.sh builds the cross stages
  # in the background while another runs, and both share HOST_DIR.
  mkdir -p "$HOST_DIR"
  exec 9>"$HOST_DIR/.cross-build.lock"
  flock 9
  cmake -S "$src" -B "$HOST_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DMYOFACE_BUILD_TOOLS=OFF -DMYOFACE_BUILD_TESTS=OFF -DMYOFACE_BUILD_BENCHMARKS=OFF \
    -DMYOFACE_BUILD_PLATFORM=OFF -DMYOFACE_WITH_LIBCAMERA=OFF -DMYOFACE_WITH_DLIB=OFF >/dev/null
  cmake --build "$HOST_DIR" -j"$JOBS" --target myoface-rigc
  test -x "$host_rigc"
  flock -u 9
}

stage_configure() {
  local rigc_args=()
  if [ -x "$host_rigc" ]; then rigc_args=(-DMYOFACE_HOST_RIGC="$host_rigc"); fi
  cmake -S "$src" -B "$BUILD_DIR" -G Ninja --toolchain "$src/$toolchain" \
    -DCMAKE_BUILD_TYPE=Release -DMYOFACE_WERROR=ON -DMYOFACE_BUILD_BENCHMARKS=OFF \
    -DCMAKE_INSTALL_PREFIX=/usr \
    ${MYOFACE_SYSROOT:+-DMYOFACE_SYSROOT="$MYOFACE_SYSROOT"} \
    "${rigc_args[@]}" "${arch_args[@]}" "${extra[@]}"
}

stage_build() {
  cmake --build "$BUILD_DIR" -j"$JOBS"
}

stage_test() {
  # Not timed tests, but emulation is 5-20x slower than native: a generous timeout. The
  # soak test's frame count is scaled down (MYOFACE_SOAK_FRAMES, default 1M natively) as
  # under ASan. CTEST_EXCLUDE: a regular expression of tests to leave out (none by default).
  local exclude=()
  if [ -n "${CTEST_EXCLUDE:-}" ]; then exclude=(-E "$CTEST_EXCLUDE"); fi
  MYOFACE_SOAK_FRAMES=${MYOFACE_SOAK_FRAMES:-20000} \
    ctest --test-dir "$BUILD_DIR" -j"$JOBS" --output-on-failure --no-tests=error --timeout 900 \
    "${exclude[@]}"
}

stage_package() {
  (cd "$BUILD_DIR" && cpack -G DEB)
  ls -l "$BUILD_DIR"/myoface*_"$deb_arch".deb   # myoface (not for armhf) and myoface-dev
}

declare -A took
for s in "${stages[@]}"; do
  declare -F "stage_$s" >/dev/null || { echo "cross-build: unknown stage '$s'" >&2; exit 2; }
  t0=$SECONDS
  echo "=== cross-build $arch: $s ==="
  "stage_$s"
  took[$s]=$((SECONDS - t0))
  echo "=== cross-build $arch: $s: ${took[$s]} s ==="
done
echo "=== cross-build $arch stage times (JOBS=$JOBS) ==="
for s in "${stages[@]}"; do printf '%-10s %5d s\n' "$s" "${took[$s]}"; done
