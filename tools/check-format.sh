#!/usr/bin/env bash
# Fails when a C/C++ file of the repository differs from what the project's .clang-format
# makes of it, and names each such file. Debian 12's clang-format (14) is the reference:
# another major version formats some constructs differently.
#   tools/check-format.sh          check (CI's native stage runs this first)
#   tools/check-format.sh --fix    reformat those files in place
set -euo pipefail
cd "$(dirname "$0")/.."
fmt=$(command -v clang-format-14 || command -v clang-format || true)
if [ -z "$fmt" ]; then
  echo "check-format: clang-format not found (tools/install-deps.sh installs it)" >&2
  exit 1
fi
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files '*.h' '*.hpp' '*.cpp' '*.cc' '*.c')
else
  mapfile -t files < <(find core pipeline platform runtime solver tests tools \
    -name '*.h' -o -name '*.hpp' -o -name '*.cpp' -o -name '*.cc' -o -name '*.c' | sort)
fi
if [ "${1:-}" = "--fix" ]; then
  "$fmt" -i "${files[@]}"
  exit 0
fi
# One run over every file; its warnings name the file first ("path:line:col: ...").
mapfile -t bad < <("$fmt" --dry-run "${files[@]}" 2>&1 | sed -n 's/^\([^:]*\):[0-9]*:[0-9]*: .*/\1/p' | sort -u)
if [ "${#bad[@]}" -gt 0 ]; then
  printf 'check-format: not formatted by .clang-format (%s): %s\n' "$("$fmt" --version)" "${bad[@]}" >&2
  echo "check-format: ${#bad[@]} of ${#files[@]} files differ; tools/check-format.sh --fix reformats them" >&2
  exit 1
fi
echo "check-format: ${#files[@]} files formatted as .clang-format says"
