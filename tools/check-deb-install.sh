#!/usr/bin/env bash
# Installs this build's .deb with apt the way a user would (`apt install ./myoface_*.deb`),
# checks what the installed package does, and purges it again:
#   * apt resolves every Depends: from the archive (nothing is forced with dpkg);
#   * /usr/bin/myoface runs; the conffile /etc/myoface/myoface.toml that the systemd unit
#     reads passes `myoface run --check-config`; the unit file is in place (and, where
#     systemd-analyze exists, `systemd-analyze verify` accepts it);
#   * the installed binary runs the main job on a real photo and records a face;
#   * `apt-get purge` removes the binary and the conffile.
#
#   tools/check-deb-install.sh BUILD_DIR
# BUILD_DIR must be configured with -DCMAKE_INSTALL_PREFIX=/usr (the ci preset is). Needs
# root; skipped with a message when not root or when a myoface package is already
# installed (this script never replaces a user's own installation).
set -euo pipefail
build=${1:?usage: tools/check-deb-install.sh BUILD_DIR}
photo=/usr/lib/python3/dist-packages/skimage/data/astronaut.png

if [ "$(id -u)" != 0 ]; then
  echo "check-deb-install: skipped (needs root to install a package)"; exit 0
fi
if dpkg-query -W -f='${Status}' myoface 2>/dev/null | grep -q 'install ok installed'; then
  echo "check-deb-install: skipped (a myoface package is already installed here)"; exit 0
fi
grep -q '^CMAKE_INSTALL_PREFIX:PATH=/usr$' "$build/CMakeCache.txt" || {
  echo "check-deb-install: $build is not configured with CMAKE_INSTALL_PREFIX=/usr" >&2; exit 1; }

scratch=$(mktemp -d "${TMPDIR:-/tmp}/myoface-deb-install.XXXXXX")
installed=0
cleanup() {
  [ "$installed" = 1 ] && apt-get purge -y -q myoface >/dev/null 2>&1 || true
  rm -rf "$scratch"
}
trap cleanup EXIT
fail() { echo "check-deb-install: FAIL: $*" >&2; exit 1; }

cpack -G DEB --config "$build/CPackConfig.cmake" -B "$scratch" >"$scratch/cpack.log" 2>&1 || {
  cat "$scratch/cpack.log"; fail "cpack"; }
debs=("$scratch"/myoface_*.deb)
[ -f "${debs[0]}" ] || fail "cpack made no myoface_*.deb"
deb=${debs[0]}
echo "check-deb-install: apt-get install $(basename "$deb")"
echo "  Depends: $(dpkg-deb -f "$deb" Depends)"
# A path argument makes apt treat it as a package file and resolve its Depends.
DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "$deb" \
  >"$scratch/apt.log" 2>&1 || { cat "$scratch/apt.log"; fail "apt-get install"; }
installed=1
[ "$(dpkg-query -W -f='${Status}' myoface)" = "install ok installed" ] || fail "dpkg status"

version=$(/usr/bin/myoface --version) || fail "/usr/bin/myoface --version"
echo "  /usr/bin/myoface --version: $version"
[ -f /lib/systemd/system/myoface.service ] || fail "no /lib/systemd/system/myoface.service"
dpkg-query -W -f='${Conffiles}' myoface | grep -q '/etc/myoface/myoface.toml' \
  || fail "/etc/myoface/myoface.toml is not a conffile"
/usr/bin/myoface run --config /etc/myoface/myoface.toml --check-config >"$scratch/check.log" \
  || { cat "$scratch/check.log"; fail "the installed config does not pass --check-config"; }
echo "  /etc/myoface/myoface.toml: $(head -1 "$scratch/check.log")"
if command -v systemd-analyze >/dev/null; then
  systemd-analyze verify /lib/systemd/system/myoface.service || fail "systemd-analyze verify"
  echo "  systemd-analyze verify myoface.service: ok"
fi

if [ -f "$photo" ]; then
  /usr/bin/myoface run --input "$photo" --record "$scratch/record.csv" --smoothing off --quiet \
    >"$scratch/run.log" 2>&1 || { cat "$scratch/run.log"; fail "installed myoface run"; }
  # One data row, success column = 1: the installed binary found and solved the face.
  success=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "success") c = i }
                     NR == 2 { print $c }' "$scratch/record.csv")
  [ "$success" = 1 ] || fail "installed myoface run found no face in $photo"
  echo "  installed myoface run on $(basename "$photo"): face found"
fi

apt-get purge -y -q myoface >"$scratch/purge.log" 2>&1 || { cat "$scratch/purge.log"; fail "purge"; }
installed=0
[ ! -e /usr/bin/myoface ] || fail "/usr/bin/myoface left after purge"
[ ! -e /etc/myoface/myoface.toml ] || fail "/etc/myoface/myoface.toml left after purge"
echo "check-deb-install: ok (installed, checked, purged)"
