#!/usr/bin/env bash
# Builds and runs the whole myoface test suite, stage by stage, and prints how long each
# stage took. This is the README's test command and exactly what CI runs (.ci/run).
#
#   tools/run-tests.sh [stage...]   (default, as root: minroot fuzz asan aarch64 armhf-full;
#                                    not as root: native instead of minroot)
#     minroot  the README's quick start on a fresh minimal Debian 12 root (debootstrap
#              minbase): a clone of HEAD, `tools/install-deps.sh && tools/demo.sh` exactly
#              as written, then the native stage in there (tools/check-minimal-root.sh; as
#              root; docs/packaging.md)
#     native   the formatting check (tools/check-format.sh), Release build, warnings as
#              errors, every CTest test (unit, integration, soak, packaging incl. the
#              .deb), then the .deb installed with apt, checked and purged
#              (tools/check-deb-install.sh; as root only)
#     asan     the whole suite again under AddressSanitizer + UndefinedBehaviorSanitizer
#              (-O1 -g1, soak at 20 000 frames, no benchmarks); when fuzz runs too, the
#              asan build runs in the background during the fuzzing, which uses one core
#     fuzz     every libFuzzer target (one per parser, clang), FUZZ_SECONDS each (default 60)
#     aarch64  cross build for 64-bit Raspberry Pi OS (libcamera + dlib) and its .deb;
#              every suite but the OSC ones (sinks, soak: see stage_aarch64) under
#              qemu-aarch64
#     armhf-full the whole program for 32-bit Raspberry Pi OS (libcamera + dlib) and its
#              .deb; the suites the 32-bit ABI touches under qemu-arm (see stage_armhf-full)
#     armhf    (not in the default run: armhf-full covers it) the core cross build for
#              32-bit Raspberry Pi OS (runtime + solver), their tests under qemu-arm
#     tsan     (not in the default run: ~10 min more) ThreadSanitizer on the threaded
#              code: the pipelined run, the detect-ahead stage, the dlib detector
#   The builds of the cross stages (aarch64, armhf-full; not a first stage's) start in
#   the background at idle priority when the run does, on the CPU time the stages before
#   them leave unused (see start_cross_prebuild).
# Environment: JOBS (default nproc), FUZZ_SECONDS.
set -euo pipefail
cd "$(dirname "$0")/.."
JOBS="${JOBS:-$(nproc)}"
export JOBS
# Issue 8 asks for at least 60 s of fuzzing per target per CI run: 12 targets = 12 min.
FUZZ_SECONDS="${FUZZ_SECONDS:-60}"
stages=("$@")
if [ "${#stages[@]}" -eq 0 ]; then
  # The default run: as root, the native stage runs inside a minimal Debian 12 root made
  # for the run, after README command 1 there (minroot), so a step that needs a package
  # install-deps.sh does not install fails here, not on a newcomer's machine. Not as
  # root (no debootstrap, no chroot): the native stage on this machine.
  if [ "$(id -u)" = 0 ]; then
    stages=(minroot fuzz asan aarch64 armhf-full)
  else
    echo "run-tests: not root: the native stage runs on this machine, not on a minimal root"
    stages=(native fuzz asan aarch64 armhf-full)
  fi
fi

t_install=$SECONDS
tools/install-deps.sh
for s in "${stages[@]}"; do
  case "$s" in aarch64) need_cross+=(arm64) ;; armhf*) need_cross+=(armhf) ;; esac
done
if [ -n "${need_cross[*]:-}" ]; then tools/install-cross-deps.sh "${need_cross[@]}"; fi
t_install=$((SECONDS - t_install))

LOG_DIR=$(mktemp -d)
declare -A took
# ctest's own summary lines, one per stage that ran tests, summed at the end.
count_tests() { tee -a "$LOG_DIR/ctest.log"; }
run_stage() {
  local name=$1; shift
  local t0=$SECONDS
  echo "=== stage $name (at $SECONDS s) ==="
  "$@"
  took[$name]=$((SECONDS - t0))
  echo "=== stage $name: ${took[$name]} s ==="
}

stage_native() {
  # Formatting is a check: a file .clang-format would change fails the stage (seconds).
  tools/check-format.sh
  cmake --preset ci -G Ninja
  cmake --build --preset ci -j"$JOBS"
  ctest --preset ci -j"$JOBS" | count_tests
  # The amd64 .deb installed with apt, checked as installed (binary, conffile, unit, a
  # real run) and purged again; skipped when not root or myoface is already installed.
  tools/check-deb-install.sh build
}

# README command 1 and this script's native stage, in a minimal root made for the run.
stage_minroot() { tools/check-minimal-root.sh | count_tests; }

asan_build() {
  cmake --preset asan -G Ninja
  cmake --build --preset asan -j"$JOBS"
}
# The asan build started in the background by stage_fuzz (its pid), if it was; stopped
# with the script if a later step fails first.
ASAN_BUILD_PID=""
stop_asan_build() {
  if [ -n "$ASAN_BUILD_PID" ] && kill -0 "$ASAN_BUILD_PID" 2>/dev/null; then
    pkill -TERM -P "$ASAN_BUILD_PID" 2>/dev/null || true
    kill "$ASAN_BUILD_PID" 2>/dev/null || true
  fi
}
trap 'stop_asan_build; stop_cross_prebuild' EXIT
stage_asan() {
  # The soak test runs a reduced frame count under ASan (see tests/soak); everything
  # else is the same suite as native. Benchmarks are not built here.
  if [ -n "$ASAN_BUILD_PID" ]; then
    echo "waiting for the asan build started during fuzzing (log $LOG_DIR/asan-build.log)"
    if ! wait "$ASAN_BUILD_PID"; then
      tail -n 60 "$LOG_DIR/asan-build.log"
      echo "run-tests: the asan build failed" >&2
      return 1
    fi
    tail -n 2 "$LOG_DIR/asan-build.log"
  else
    asan_build
  fi
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
    MYOFACE_SOAK_FRAMES=20000 ctest --preset asan -j"$JOBS" | count_tests
}

stage_fuzz() {
  cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DMYOFACE_FUZZ=ON \
    -DMYOFACE_BUILD_BENCHMARKS=OFF -DMYOFACE_WITH_DLIB=OFF
  cmake --build build-fuzz -j"$JOBS" --target fuzzers
  # The fuzzers run one at a time on one core; the asan build takes the rest meanwhile.
  if [[ " ${stages[*]} " == *" asan "* ]]; then
    asan_build >"$LOG_DIR/asan-build.log" 2>&1 &
    ASAN_BUILD_PID=$!
    echo "asan build started in the background (log $LOG_DIR/asan-build.log)"
  fi
  # Every fuzz_* target, one after another (fuzz.sh finds them).
  tools/fuzz.sh "$FUZZ_SECONDS" build-fuzz
}

# The suites each cross stage runs, and what it builds for them (only what runs or ships:
# install does not depend on "all" for the .deb test).
AARCH64_SUITES=(common runtime solver platform tools rig run sinks http soak fuzz packaging)
ARMHF_FULL_SUITES=(common runtime solver platform run sinks fuzz packaging)
cross_build_suites() {
  local arch=$1 dir=$2; shift 2
  BUILD_DIR=$dir tools/cross-build.sh "$arch" host configure -- -DCMAKE_SKIP_INSTALL_ALL_DEPENDENCY=ON
  local targets=(tools/all) d
  for d in "$@"; do targets+=("tests/$d/all"); done
  cmake --build "$dir" -j"$JOBS" --target "${targets[@]}"
}
# ctest_suites DIR SUITE...: the suites' tests of cross build DIR in one ctest run (a
# generated CTestTestfile.cmake naming their directories), so that -j keeps both cores
# busy across suites instead of each suite's last tests running alone.
ctest_suites() {
  local dir=$1 d
  shift
  mkdir -p "$dir/ci-suites"
  for d in "$@"; do printf 'subdirs("%s")\n' "$PWD/$dir/tests/$d"; done \
    >"$dir/ci-suites/CTestTestfile.cmake"
  MYOFACE_SOAK_FRAMES=20000 ctest --test-dir "$dir/ci-suites" -j"$JOBS" --output-on-failure \
    --no-tests=error --timeout 900 | count_tests
}
build_aarch64() { cross_build_suites aarch64 build-aarch64 "${AARCH64_SUITES[@]}"; }
build_armhf-full() { cross_build_suites armhf build-armhf-full "${ARMHF_FULL_SUITES[@]}"; }
# aarch64: the whole project (libcamera + dlib) is cross-built; under qemu-aarch64 run the
# common, runtime, solver, platform (libcamera: camera tests skip; dlib on the astronaut),
# tools, rig, run, sinks (OSC encoders/decoders, UDP, oscdump and `myoface receive`),
# soak (20 000 frames: emulated), fuzz (decoder and parser replays) and packaging suites
# (footprint probe, thread/fork canary, the .deb with Depends and `apt-get install -s`).
# The old hangs (libcamera's lttng-ust start-up, the Eigen death test's fork) came from
# QEMU pairing the cross toolchain's ld.so with Debian's libc6:arm64, which the toolchain
# file no longer does (docs/cross-compiling.md).
# (The OSC tests used to be left out: Debian's arm64 liboscpack aborts, its osc::int32
# is 8 bytes; the sinks now use their own OSC codec, oscpack is test-only and its
# cross-check skips itself there.)
# Every suite runs (benchmarks are not built for the targets). DefaultRig.IsItsSourceJsonCompiled
# compares the embedded rig (compiled by the build machine's rigc) with the target's own
# compile by structure and to float rounding there: the two libms differ in last bits.
stage_aarch64() {
  cross_prebuilt aarch64 || build_aarch64
  ctest_suites build-aarch64 "${AARCH64_SUITES[@]}"
}
# armhf: the runtime and solver suites on the 32-bit ABI under qemu-arm (the core build:
# tools, platform, libcamera and dlib off).
stage_armhf() {
  tools/cross-build.sh armhf host configure build test -- -DMYOFACE_BUILD_TOOLS=OFF \
    -DMYOFACE_BUILD_PLATFORM=OFF -DMYOFACE_WITH_LIBCAMERA=OFF -DMYOFACE_WITH_DLIB=OFF | count_tests
}
# armhf-full (32-bit Raspberry Pi OS; see docs/cross-compiling.md):
# the whole program cross-built as for aarch64 (libcamera + dlib from Debian's :armhf
# multiarch packages) with its .deb; under qemu-arm the suites whose code meets what the
# 32-bit ABI changes (4-byte size_t, long and pointers in the parsers' and loaders' size
# arithmetic, the arena's alignment, the OSC codec's byte layout, dlib and libcamera as
# 32-bit libraries, threads and fork): common, runtime, solver, platform, run (run loop,
# pipeline, detect-ahead, live detection), sinks, fuzz (every parser's replays) and
# packaging (the armhf .deb: Depends, apt-get install -s). Left out, because the aarch64
# stage runs them and their code has no 32-bit-specific path the suites above do not
# already exercise: tools and rig (the rig compiler, renderer and glTF export: float code;
# their parsers are in the fuzz replays) and soak (the run suite's loop 20 000 times).
stage_armhf-full() {
  cross_prebuilt armhf-full || build_armhf-full
  ctest_suites build-armhf-full "${ARMHF_FULL_SUITES[@]}"
}
stage_tsan() {
  cmake --preset tsan -G Ninja
  cmake --build --preset tsan -j"$JOBS" --target test_run_pipeline test_frame_pipeline test_run_detect_ahead test_dlib_detector
  ctest --preset tsan -j"$JOBS" -R "PipelineTest|DetectAhead|DlibAstronaut" | count_tests
}

# Cross builds at idle priority. The build of every cross stage but a first one starts in
# the background when the run does, as SCHED_IDLE (nice 19 where that is refused): it gets
# only the CPU the stages before it leave unused (debootstrap and apt in the minimal root,
# the one-job ends of builds and ctest runs, the fuzz stage's second core once the asan
# build is done) and slows none of them. The stage itself then waits for its build, at
# normal priority meanwhile, and runs its tests. A build that failed here is run again
# by its stage, in the foreground, where its errors show.
PREBUILD_PID=""
PREBUILD_DIR=""
descendants() {
  local c
  for c in $(pgrep -P "$1"); do echo "$c"; descendants "$c"; done
}
# set_prebuild_policy idle|other: the background builds' scheduling class.
set_prebuild_policy() {
  local p
  [ -n "$PREBUILD_PID" ] || return 0
  for p in "$PREBUILD_PID" $(descendants "$PREBUILD_PID"); do
    chrt "--$1" -p 0 "$p" >/dev/null 2>&1 || true
  done
}
start_cross_prebuild() {
  local todo=() s
  for s in "${stages[@]:1}"; do
    case "$s" in aarch64 | armhf-full) todo+=("$s") ;; esac
  done
  [ "${#todo[@]}" -gt 0 ] || return 0
  PREBUILD_DIR=$LOG_DIR/prebuild
  mkdir -p "$PREBUILD_DIR"
  for s in "${todo[@]}"; do touch "$PREBUILD_DIR/$s.queued"; done
  (
    chrt --idle -p 0 "$BASHPID" >/dev/null 2>&1 || renice -n 19 -p "$BASHPID" >/dev/null
    for s in "${todo[@]}"; do
      t0=$SECONDS rc=0
      "build_$s" >"$PREBUILD_DIR/$s.log" 2>&1 || rc=$?
      echo "build $s: rc $rc, $((SECONDS - t0)) s, done at $SECONDS s" >>"$PREBUILD_DIR/$s.log"
      echo "$rc" >"$PREBUILD_DIR/$s.rc"
    done
  ) &
  PREBUILD_PID=$!
  echo "run-tests: ${todo[*]} built in the background at idle priority (logs $PREBUILD_DIR)"
}
# cross_prebuilt STAGE: waits for STAGE's background build; true if it was built there.
cross_prebuilt() {
  local s=$1
  [ -n "$PREBUILD_DIR" ] && [ -e "$PREBUILD_DIR/$s.queued" ] || return 1
  if [ ! -e "$PREBUILD_DIR/$s.rc" ]; then
    echo "waiting for the background build of $s (log $PREBUILD_DIR/$s.log)"
    set_prebuild_policy other
    while [ ! -e "$PREBUILD_DIR/$s.rc" ] && kill -0 "$PREBUILD_PID" 2>/dev/null; do sleep 2; done
    set_prebuild_policy idle
    set_prebuild_policy idle
  fi
  tail -n 2 "$PREBUILD_DIR/$s.log"
  [ "$(cat "$PREBUILD_DIR/$s.rc" 2>/dev/null)" = 0 ]
}
stop_cross_prebuild() {
  local p
  if [ -n "$PREBUILD_PID" ] && kill -0 "$PREBUILD_PID" 2>/dev/null; then
    for p in $(descendants "$PREBUILD_PID") "$PREBUILD_PID"; do kill "$p" 2>/dev/null || true; done
  fi
}

for s in "${stages[@]}"; do
  declare -F "stage_$s" > /dev/null || { echo "run-tests: unknown stage '$s'" >&2; exit 2; }
done
start_cross_prebuild
for s in "${stages[@]}"; do
  run_stage "$s" "stage_$s"
done
echo "=== stage times (2 cores: $(nproc)) ==="
printf '%-10s %5d s\n' install "$t_install"
for s in "${stages[@]}"; do printf '%-10s %5d s\n' "$s" "${took[$s]}"; done
# The background builds: how long each took, and when (seconds since the run began) it
# was done; "done at" before its stage began means the stage never waited for it.
if [ -n "$PREBUILD_DIR" ]; then tail -q -n 1 "$PREBUILD_DIR"/*.log; fi
# "NN% tests passed, F tests failed out of T" per ctest run -> one closing line.
awk '/tests passed, [0-9]+ tests? failed out of [0-9]+/ {
       for (i = 1; i <= NF; i++) { if ($i == "failed") f += $(i-2); if ($i == "of") t += $(i+1) }
     } END { printf "%d passed, %d failed\n", t - f, f }' "$LOG_DIR/ctest.log"
