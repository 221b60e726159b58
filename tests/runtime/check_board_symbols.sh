#!/usr/bin/env bash
# A board library holds no host code: its archive must not define (nor call) the entry
# points of its host-only companion library (myoface_runtime / myoface_rig_host: the
# rig's source form, validation, compiler and whole-file I/O; myoface_solver /
# myoface_solver_host: the expression-reading fits and the accuracy evaluation), nor any
# other symbol the host library defines. Fails if a host source is added back to the
# board library or board code starts calling into the host library.
#
#   check_board_symbols.sh NM BOARD_ARCHIVE HOST_ARCHIVE ENTRY_POINT...
#     ENTRY_POINT  an unqualified function name in namespace myoface (CompileRig, ...)
set -euo pipefail
nm=$1 board=$2 host=$3
shift 3
[ $# -gt 0 ] || { echo "usage: $0 NM BOARD_ARCHIVE HOST_ARCHIVE ENTRY_POINT..." >&2; exit 2; }
board_name=$(basename "$board" .a) host_name=$(basename "$host" .a)
board_name=${board_name#lib} host_name=${host_name#lib}
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# Strong definitions (text, data, bss, read-only) of an archive, mangled, one per line.
strong() { "$nm" -g --defined-only -P "$1" | awk 'NF >= 2 && $2 ~ /^[TDBR]$/ { print $1 }' | sort -u; }

# The host entry points by name, so the check stays meaningful if the host library's
# files are reorganised. They must be in the host archive (else this test checks nothing).
names="myoface::($(IFS='|'; echo "$*"))\\("
host_named=$("$nm" -C -g --defined-only "$host" | grep -cE " [TDBR] $names" || true)
[ "$host_named" -ge $# ] || fail "$host defines only $host_named of the $# host entry points: is this the host library?"

defined=$("$nm" -C -g --defined-only "$board" | grep -E " [TDBR] $names" || true)
[ -z "$defined" ] || fail "$board_name defines host code:
$defined"
called=$("$nm" -C -u "$board" | grep -E "$names" || true)
[ -z "$called" ] || fail "$board_name calls host code (it would need $host_name on the board):
$called"

# Every strong symbol the host library defines, whatever its name.
both=$(comm -12 <(strong "$board") <(strong "$host"))
[ -z "$both" ] || fail "defined in both $board_name and $host_name:
$both"

if [ "$fails" -gt 0 ]; then exit 1; fi
echo "ok: $board_name defines and calls none of $host_name's symbols"
