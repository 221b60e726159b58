#!/usr/bin/env bash
# Runs every libFuzzer target of a MYOFACE_FUZZ build for SECONDS seconds each, starting
# from the seed corpora in tests/fuzz/corpus/<target>/ (copied to a scratch dir, so the
# repository is never modified). Exits non-zero if any target reports a crash, a leak, a
# sanitizer error, a timeout or out-of-memory; the reproducer is kept and its path printed.
#
#   tools/fuzz.sh [SECONDS] [BUILD_DIR] [TARGET...]
#     SECONDS    per target, default 15
#     BUILD_DIR  default build-fuzz (configure: see docs/fuzzing.md)
#     TARGET     names without the fuzz_ prefix (default: every fuzz_* binary found)
#
# Environment: FUZZ_KEEP_CORPUS=DIR keeps the grown corpora in DIR/<target>/;
# FUZZ_JOBS is not used on purpose: targets run one after another on one core.
set -u -o pipefail

seconds="${1:-15}"
build_dir="${2:-build-fuzz}"
shift 2 2>/dev/null || shift $#
repo="$(cd "$(dirname "$0")/.." && pwd)"
corpus_root="$repo/tests/fuzz/corpus"
fuzz_bin_dir="$build_dir/tests/fuzz"

if ! [[ "$seconds" =~ ^[0-9]+$ ]] || [ "$seconds" -lt 1 ]; then
  echo "fuzz.sh: SECONDS must be a positive integer, got '$seconds'" >&2
  exit 2
fi
if [ ! -d "$fuzz_bin_dir" ]; then
  echo "fuzz.sh: $fuzz_bin_dir does not exist; configure and build first:" >&2
  echo "  cmake -S . -B $build_dir -G Ninja -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \\" >&2
  echo "        -DMYOFACE_FUZZ=ON -DMYOFACE_BUILD_BENCHMARKS=OFF -DMYOFACE_WITH_DLIB=OFF" >&2
  echo "  cmake --build $build_dir --target fuzzers" >&2
  exit 2
fi

targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for bin in "$fuzz_bin_dir"/fuzz_*; do
    [ -x "$bin" ] && [ -f "$bin" ] || continue
    name="$(basename "$bin")"
    targets+=("${name#fuzz_}")
  done
fi
if [ ${#targets[@]} -eq 0 ]; then
  echo "fuzz.sh: no fuzz_* binaries in $fuzz_bin_dir (was MYOFACE_FUZZ=ON?)" >&2
  exit 2
fi

work="$(mktemp -d "${TMPDIR:-/tmp}/myoface-fuzz.XXXXXX")"
echo "fuzz.sh: ${#targets[@]} targets x ${seconds}s, work dir $work"
failed=()
for t in "${targets[@]}"; do
  bin="$fuzz_bin_dir/fuzz_$t"
  if [ ! -x "$bin" ]; then
    echo "fuzz.sh: no binary $bin" >&2
    failed+=("$t(missing)")
    continue
  fi
  mkdir -p "$work/$t/corpus" "$work/$t/artifacts"
  if [ -d "$corpus_root/$t" ]; then
    cp -r "$corpus_root/$t/." "$work/$t/corpus/"
  else
    echo "fuzz.sh: warning: no seed corpus $corpus_root/$t" >&2
  fi
  # -rss_limit_mb/-malloc_limit_mb: a parser that allocates from an unchecked size field
  # is a finding, not a reason to swap. -timeout: one input taking > 10 s is a hang.
  # A fixed seed (FUZZ_SEED, default 1) makes a CI run's mutation sequence repeatable.
  "$bin" -seed="${FUZZ_SEED:-1}" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=1024 -malloc_limit_mb=512 \
         -print_final_stats=1 -artifact_prefix="$work/$t/artifacts/" \
         "$work/$t/corpus" >"$work/$t/log" 2>&1
  rc=$?
  runs="$(grep -Eo 'stat::number_of_executed_units: *[0-9]+' "$work/$t/log" | grep -Eo '[0-9]+$')"
  cov="$(grep -Eo 'cov: [0-9]+' "$work/$t/log" | tail -1)"
  if [ $rc -ne 0 ] || grep -qE 'ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error:|SUMMARY: UndefinedBehaviorSanitizer' "$work/$t/log"; then
    echo "FAIL  $t (exit $rc) - log $work/$t/log, reproducer(s):"
    ls "$work/$t/artifacts/" 2>/dev/null | sed "s|^|        $work/$t/artifacts/|"
    grep -m5 -E 'ERROR|runtime error|SUMMARY' "$work/$t/log" | sed 's/^/        /'
    failed+=("$t")
  else
    echo "ok    $t: ${runs:-?} runs, ${cov:-cov ?}, corpus $(ls "$work/$t/corpus" | wc -l) files"
  fi
  if [ -n "${FUZZ_KEEP_CORPUS:-}" ]; then
    mkdir -p "$FUZZ_KEEP_CORPUS/$t" && cp -r "$work/$t/corpus/." "$FUZZ_KEEP_CORPUS/$t/"
  fi
done

if [ ${#failed[@]} -ne 0 ]; then
  echo "fuzz.sh: FAILED: ${failed[*]} (work dir kept: $work)"
  exit 1
fi
rm -rf "$work"
echo "fuzz.sh: all ${#targets[@]} targets clean"
