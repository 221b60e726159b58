#!/usr/bin/env bash
# A/B of the deformer: bench_deform linked against runtime/src/deformer.cpp (+ deformer.h)
# of commit OLD, against BUILD's own bench_deform, run alternately N times each, CPU-time
# medians. On a shared machine this is the only fair way to compare two versions.
#   tests/runtime/bench_deform_ab.sh BUILD OLD [FILTER] [N]
#   e.g. tests/runtime/bench_deform_ab.sh build-perf2 678485f 'BM_Default_(Tables|Direct|TablesRotationsOnly|TablesLinearOnly)$' 7
# BUILD must have bench_deform built (cmake --build BUILD --target bench_deform).
set -euo pipefail
BUILD=$(cd "${1:?build dir}" && pwd)
OLD=${2:?old commit}
FILTER=${3:-'BM_Default_(Tables|Direct)$'}
N=${4:-5}
SRC=$(cd "$(dirname "$0")/../.." && pwd)
NEW_BIN=$BUILD/tests/runtime/bench_deform
[ -x "$NEW_BIN" ] || { echo "bench_deform_ab: $NEW_BIN not built" >&2; exit 1; }
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
mkdir -p "$WORK/inc/myoface/runtime"
git -C "$SRC" show "$OLD:runtime/include/myoface/runtime/deformer.h" >"$WORK/inc/myoface/runtime/deformer.h"
git -C "$SRC" show "$OLD:runtime/src/deformer.cpp" >"$WORK/deformer_old.cpp"
# The old header shadows the new one; the old deformer object comes before the runtime
# archive, so the archive's deformer.o is never pulled in.
FLAGS=(-O3 -DNDEBUG -std=c++17 -D_FILE_OFFSET_BITS=64 -DMYOFACE_BENCH_DEFAULT_RIG=1
       -I"$WORK/inc" -I"$SRC/runtime/include" -I"$SRC/solver/include" -I"$SRC/core/include" -I"$SRC/runtime/default_rig/include")
c++ "${FLAGS[@]}" -c "$SRC/tests/runtime/bench_deform.cpp" -o "$WORK/bench.o"
c++ "${FLAGS[@]}" -c "$WORK/deformer_old.cpp" -o "$WORK/deformer_old.o"
c++ -O3 "$WORK/bench.o" "$WORK/deformer_old.o" -o "$WORK/bench_deform_old" \
  "$BUILD/tests/runtime/libmyoface_test_rigs.a" "$BUILD/runtime/default_rig/libmyoface_default_rig.a" \
  "$BUILD/runtime/libmyoface_rig_host.a" "$BUILD/runtime/libmyoface_runtime.a" "$BUILD/solver/libmyoface_solver.a" "$BUILD/core/libmyoface_core.a" \
  -lbenchmark -lgtest -ltinyobjloader -lpthread
uptime
for _ in $(seq "$N"); do
  for which in OLD NEW; do
    if [ "$which" = OLD ]; then bin=$WORK/bench_deform_old; else bin=$NEW_BIN; fi
    "$bin" --benchmark_filter="$FILTER" --benchmark_min_time=0.3 --benchmark_format=csv 2>/dev/null |
      grep '^"BM' | sed "s/^/$which,/"
  done
done | python3 -c '
import collections, statistics, sys
d = collections.defaultdict(list)
for line in sys.stdin:
    f = line.strip().split(",")
    d[(f[0], f[1].strip("\""))].append(float(f[4]))  # cpu_time, ns
for (which, name), v in sorted(d.items()):
    print(f"{which} {name}: CPU median {statistics.median(v) / 1e3:.2f} us (min {min(v) / 1e3:.2f}, {len(v)} runs)")
for name in sorted({n for _, n in d}):
    if ("OLD", name) in d and ("NEW", name) in d:
        old, new = statistics.median(d[("OLD", name)]), statistics.median(d[("NEW", name)])
        print(f"{name}: old/new {old / new:.2f}")
'
uptime
