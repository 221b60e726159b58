#!/usr/bin/env bash
# Writes the man pages of the `myoface` CLI from its own --help, with Debian's help2man:
# myoface.1.gz, and myoface-<command>.1.gz for every subcommand the built binary lists, so
# the pages always say what the binary does. Called by the build (cmake/MyofaceManPages.cmake).
#
#   make-man-pages.sh OUT_DIR VERSION BINARY [EMULATOR...]
# EMULATOR (a cross build's qemu command) runs a target binary on the build machine.
set -euo pipefail
out=$1 version=$2 bin=$3
shift 3
emulator=("$@")
mkdir -p "$out"
work=$(mktemp -d "${TMPDIR:-/tmp}/myoface-man.XXXXXX")
trap 'rm -rf "$work"' EXIT

# help2man runs "PROGRAM --help" and names the page after PROGRAM: one small script per
# page, named as the page, that runs the binary (and the subcommand).
wrapper() {  # wrapper NAME [SUBCOMMAND]
  {
    printf '#!/bin/sh\nexec'
    printf ' %q' "${emulator[@]}" "$bin" "${@:2}"
    printf ' "$@"\n'
  } >"$work/$1"
  chmod +x "$work/$1"
}

wrapper myoface
# The subcommands, from the "Subcommands:" block of the top-level help (CLI11's layout:
# two-space indented "name   description" lines until a blank line).
commands=$("$work/myoface" --help | awk '/^Subcommands:/ { on = 1; next }
                                         on && /^ *$/ { on = 0 }
                                         on && /^  [a-z]/ { print $1 }')
[ -n "$commands" ] || { echo "make-man-pages: no subcommands in '$bin --help'" >&2; exit 1; }

see_also=".BR myoface (1)"
for c in $commands; do see_also+=$',\n'".BR myoface-$c (1)"; done
page() {  # page NAME SUMMARY
  local name=$1 summary=$2
  printf '[SEE ALSO]\n%s\n' "$see_also" >"$work/$name.h2m"
  help2man --no-info --no-discard-stderr --version-string="$version" --section=1 \
    --name="$summary" --include="$work/$name.h2m" --output="$work/$name.1" "$work/$name"
  gzip -9n -c "$work/$name.1" >"$out/$name.1.gz"
}
page myoface "camera to face parameters: Waters muscle contractions, head pose, expressions"
for c in $commands; do
  wrapper "myoface-$c" "$c"
  # The summary is the subcommand's own first help line (its description).
  # sed, not head: head exits after one line and the still-writing binary then dies of
  # SIGPIPE, which pipefail turns into a failed build (seen with the long `run` help).
  summary=$("$work/myoface-$c" --help | sed -n 1p)
  # whatis entries are one line, lower-case first word by convention, no final period.
  summary=${summary%.}
  page "myoface-$c" "${summary,}"
done
# Pages of subcommands that no longer exist must not linger in the build tree.
for f in "$out"/myoface-*.1.gz; do
  c=${f##*/myoface-}; c=${c%.1.gz}
  printf '%s\n' $commands | grep -qx -- "$c" || rm -f "$f"
done
