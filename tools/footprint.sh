#!/usr/bin/env bash
# Prints myoface's footprint for a cross build (aarch64 by default), measured on the
# target ABI:
#   * stripped size of the `myoface` binary;
#   * stripped size of the runtime + solver libraries: the static archives stripped of
#     debug/local symbols, their code+data (size(1)), and a shared library linked from
#     exactly those archives (what a .so build of the core would ship), with and without
#     the compiled-in default rig (myoface_default_rig, which is data);
#   * arena bytes, heap allocations and heap bytes after init for the default rig, and
#     heap allocations per frame on the runtime path (myoface-footprint-probe, run under
#     QEMU);
#   * peak RSS of `myoface run` on a Y4M clip of the astronaut photo with the dlib model
#     (detection + tracking) and without it (the same clip's landmarks replayed from a
#     file, so no model is loaded), under qemu-user. qemu-user's own RSS is included in
#     those figures (a guest cannot see a peak RSS of its own under qemu-user); the script
#     also prints QEMU's baselines (a libc-only program, `myoface --version`).
#
#   tools/footprint.sh [BUILD_DIR] [TRIPLE]       (default: build-aarch64 aarch64-linux-gnu)
# Build first: tools/cross-build.sh aarch64 (or BUILD_DIR=... for another directory).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-aarch64}
triple=${2:-aarch64-linux-gnu}
case "$triple" in
  aarch64-linux-gnu) qemu=qemu-aarch64 ;;
  arm-linux-gnueabihf) qemu=qemu-arm ;;
  x86_64-linux-gnu) qemu="" ;;
  *) echo "footprint: unknown triple $triple" >&2; exit 2 ;;
esac
if [ "$triple" = x86_64-linux-gnu ]; then tp=""; else tp="$triple-"; fi
# Target programs run through QEMU (as ctest does); an array so /usr/bin/time can exec it.
# The -L prefix is chosen as toolchains/common-linux-cross.cmake chooses it: the loader
# must come from the same glibc build as the libc.so.6 it loads, so with the target's
# multiarch libc6 installed it is -L / (its loader), else the cross toolchain's directory.
emu=()
if [ -n "$qemu" ]; then
  if [ -e "/lib/$triple/libc.so.6" ] || [ -e "/usr/lib/$triple/libc.so.6" ]; then
    emu=("$qemu" -L /)
  else
    emu=("$qemu" -L "/usr/$triple")
  fi
fi
dlib_model=${MYOFACE_DLIB_MODEL:-/usr/share/dlib/shape_predictor_68_face_landmarks.dat}
# The compact model: the same bytes on every architecture, so a cross build can use the
# host build's (a cross build does not make its own: tools/CMakeLists.txt).
compact_model=${MYOFACE_COMPACT_MODEL:-}
for m in "$build/face68.myl" build/face68.myl /usr/share/myoface/face68.myl; do
  [ -n "$compact_model" ] || { [ -f "$m" ] && compact_model=$m; }
done
astronaut=${ASTRONAUT:-/usr/lib/python3/dist-packages/skimage/data/astronaut.png}

tmp=$(mktemp -d "${TMPDIR:-/tmp}/myoface-footprint.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
# Peak RSS (KiB, from /usr/bin/time) of a command; its output goes to $tmp/out.
peak_rss() {
  if ! /usr/bin/time -f %M -o "$tmp/rss" "$@" >"$tmp/out" 2>&1; then
    cat "$tmp/out" >&2
    echo "footprint: command failed: $*" >&2
    return 1
  fi
  cat "$tmp/rss"
}
kib() { awk -v b="$1" 'BEGIN { printf "%.1f KiB", b / 1024 }'; }
stripped_size() { cp "$1" "$tmp/s"; "${tp}strip" --strip-unneeded "$tmp/s"; stat -c %s "$tmp/s"; }
code_size() { "${tp}size" -t "$@" | awk 'END { print $4 }'; }   # text+data+bss, dec total

echo "# myoface footprint ($triple, $build), $(date -u +%Y-%m-%dT%H:%MZ), commit $(git rev-parse --short HEAD)$(git diff --quiet HEAD -- runtime solver tools tests/packaging || echo '+dirty')"
echo "# compiler: $("${tp}g++" --version | head -1); flags: $(sed -n 's/^CMAKE_CXX_FLAGS:STRING=//p' "$build/CMakeCache.txt") $(sed -n 's/^CMAKE_CXX_FLAGS_RELEASE:STRING=//p' "$build/CMakeCache.txt")"

rt="$build/runtime/libmyoface_runtime.a"
sv="$build/solver/libmyoface_solver.a"
dr="$build/runtime/default_rig/libmyoface_default_rig.a"
for f in "$rt" "$sv" "$dr"; do [ -f "$f" ] || { echo "footprint: $f missing (build first)" >&2; exit 1; }; done

echo
echo "## sizes (bytes, stripped with ${tp}strip --strip-unneeded)"
if [ -x "$build/tools/myoface" ]; then
  s=$(stripped_size "$build/tools/myoface"); echo "myoface_binary_stripped $s  ($(kib "$s"))"
fi
a_rt=$(stripped_size "$rt"); a_sv=$(stripped_size "$sv"); a_dr=$(stripped_size "$dr")
echo "libmyoface_runtime.a_stripped $a_rt  ($(kib "$a_rt"))"
echo "libmyoface_solver.a_stripped $a_sv  ($(kib "$a_sv"))"
echo "runtime+solver_archives_stripped $((a_rt + a_sv))  ($(kib $((a_rt + a_sv))))"
echo "libmyoface_default_rig.a_stripped $a_dr  ($(kib "$a_dr"))  (the embedded rig: data)"
c=$(code_size "$rt" "$sv"); echo "runtime+solver_text_data_bss $c  ($(kib "$c"))"
# A shared library of exactly runtime + solver (libstdc++/libm stay shared, as on the Pi).
"${tp}g++" -shared -o "$tmp/libmyoface_core.so" -Wl,--whole-archive "$rt" "$sv" \
  -Wl,--no-whole-archive -Wl,--gc-sections
"${tp}strip" --strip-unneeded "$tmp/libmyoface_core.so"
so=$(stat -c %s "$tmp/libmyoface_core.so")
echo "libmyoface_core.so_(runtime+solver)_stripped $so  ($(kib "$so"))"
"${tp}g++" -shared -o "$tmp/libmyoface_core_rig.so" -Wl,--whole-archive "$rt" "$sv" "$dr" \
  -Wl,--no-whole-archive -Wl,--gc-sections
"${tp}strip" --strip-unneeded "$tmp/libmyoface_core_rig.so"
so2=$(stat -c %s "$tmp/libmyoface_core_rig.so")
echo "libmyoface_core.so_with_default_rig_stripped $so2  ($(kib "$so2"))"

echo
echo "## heap and arena after init, default rig (myoface-footprint-probe${qemu:+ under $qemu})"
probe="$build/tests/packaging/myoface-footprint-probe"
[ -x "$probe" ] || { echo "footprint: $probe missing" >&2; exit 1; }
"${emu[@]}" "$probe"

if [ -x "$build/tools/myoface" ]; then
  echo
  echo "## peak RSS of myoface run${qemu:+ under $qemu (includes the memory of qemu itself)}"
  if ! command -v ffmpeg >/dev/null || [ ! -f "$astronaut" ]; then
    echo "skipped: needs ffmpeg and $astronaut"; exit 0
  fi
  # FRAMES (default 10) frames, 512x512 (the photo's size), 4:2:0 — the Y4M reader's
  # format. Few frames: under QEMU dlib's face detection is slow, and peak RSS is reached
  # after the first detection.
  frames=${FRAMES:-10}
  ffmpeg -loglevel error -loop 1 -i "$astronaut" -frames:v "$frames" -r 30 -pix_fmt yuv420p \
    -f yuv4mpegpipe "$tmp/clip.y4m"
  # Under qemu-user the guest has no peak RSS of its own: its memory is QEMU's, and a
  # guest reading /proc/self/status (VmHWM) or getrusage() gets the QEMU process's figure,
  # the same number /usr/bin/time reports. So two baselines are printed: QEMU running a
  # program with only libc/libstdc++ (myoface-thread-fork-probe), and `myoface --version`
  # (every shared library mapped and relocated, nothing run); the *_over_version figures
  # are what a run adds on top of the second — the guest's heap, model, frames, plus
  # QEMU's translation of the code the run executes.
  minimal_probe="$build/tests/packaging/myoface-thread-fork-probe"
  if [ -n "$qemu" ] && [ -x "$minimal_probe" ]; then
    m=$(peak_rss "${emu[@]}" "$minimal_probe")
    echo "rss_qemu_minimal_kib $m  (baseline: $qemu running a libc/libstdc++-only program)"
  fi
  base=$(peak_rss "${emu[@]}" "$build/tools/myoface" --version)
  echo "rss_version_kib $base  (baseline: myoface --version)"
  if [ -f "$dlib_model" ]; then
    with=$(peak_rss "${emu[@]}" "$build/tools/myoface" run --input "$tmp/clip.y4m" --dlib-model "$dlib_model" \
             --record-landmarks "$tmp/lm.csv" --quiet)
    echo "rss_run_y4m_with_dlib_model_kib $with  ($frames frames 512x512, detection + tracking; +$((with - base)) over --version)"
    without=$(peak_rss "${emu[@]}" "$build/tools/myoface" run --landmarks "$tmp/lm.csv" --quiet)
    echo "rss_run_landmarks_without_model_kib $without  (the same $frames frames' landmarks from a file; +$((without - base)) over --version)"
    if [ -n "$compact_model" ]; then
      small=$(peak_rss "${emu[@]}" "$build/tools/myoface" run --input "$tmp/clip.y4m" \
                --landmark-model "$compact_model" --quiet)
      echo "rss_run_y4m_with_compact_model_kib $small  (the same frames, $compact_model; +$((small - base)) over --version)"
    else
      echo "skipped: no compact model (build/face68.myl); set MYOFACE_COMPACT_MODEL"
    fi
  else
    echo "skipped: no dlib model at $dlib_model"
  fi
fi
