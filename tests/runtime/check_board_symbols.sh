#!/usr/bin/env bash
# The board library holds no host code: myoface_runtime's archive must not define (nor
# call) the rig's source form, validation, compiler or whole-file I/O, which live in the
# host-only myoface_rig_host. Fails if a host source is added back to myoface_runtime or
# board code starts calling into the host library.
#
#   check_board_symbols.sh NM RUNTIME_ARCHIVE RIG_HOST_ARCHIVE
set -euo pipefail
nm=$1 runtime=$2 host=$3
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# Strong definitions (text, data, bss, read-only) of an archive, mangled, one per line.
strong() { "$nm" -g --defined-only -P "$1" | awk 'NF >= 2 && $2 ~ /^[TDBR]$/ { print $1 }' | sort -u; }

# The host entry points by name, so the check stays meaningful if the host library's
# files are reorganised. They must be in the host archive (else this test checks nothing).
names='myoface::(CompileRig|ValidateRigSource|MuscleParamsFrom|OpenInputFile|ReadWholeFile|WriteWholeFile|SameFile)\('
host_named=$("$nm" -C -g --defined-only "$host" | grep -cE " [TDBR] $names" || true)
[ "$host_named" -ge 7 ] || fail "$host defines only $host_named of the 7 host entry points: is this the host library?"

defined=$("$nm" -C -g --defined-only "$runtime" | grep -E " [TDBR] $names" || true)
[ -z "$defined" ] || fail "myoface_runtime defines host code:
$defined"
called=$("$nm" -C -u "$runtime" | grep -E "$names" || true)
[ -z "$called" ] || fail "myoface_runtime calls host code (it would need myoface_rig_host on the board):
$called"

# Every strong symbol the host library defines, whatever its name.
both=$(comm -12 <(strong "$runtime") <(strong "$host"))
[ -z "$both" ] || fail "defined in both myoface_runtime and myoface_rig_host:
$both"

if [ "$fails" -gt 0 ]; then exit 1; fi
echo "ok: myoface_runtime defines and calls none of myoface_rig_host's symbols"
