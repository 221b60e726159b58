#!/usr/bin/env bash
# Proves the README's quick start on a minimal Debian 12 root, as a newcomer would meet it:
#   1. debootstrap --variant=minbase bookworm into ROOT_DIR, from the mirror this machine's
#      apt uses (its sources are copied in, so bookworm-updates and -security come too);
#   2. a git clone of this repository's HEAD into it (uncommitted changes are not tested);
#   3. inside it (chroot), README command 1 exactly as written:
#        tools/install-deps.sh && tools/demo.sh
#   4. then the native stage of README command 2 (`tools/run-tests.sh native`: the Release
#      build with warnings as errors, every CTest test, the .deb installed with apt there).
# Nothing is kept between runs: the root is made afresh every time and removed at the end.
#
#   tools/check-minimal-root.sh [ROOT_DIR]      (default: build-minroot/root; needs root)
#
# ccache runs inside the root, starting empty, so the native build reuses what the demo's
# build compiled: ccache is told to leave -Werror out of its hash (the demo builds without
# it), and any warning the native build prints, replayed from the cache or not, fails
# this script, so warnings stay errors.
# Environment: KEEP_ROOT=1 keeps the root for a look afterwards (remove it with this
# script's cleanup: it unmounts first).
set -euo pipefail
cd "$(dirname "$0")/.."
src=$PWD
root=${1:-$src/build-minroot/root}
suite=bookworm
[ "$(id -u)" = 0 ] || { echo "check-minimal-root: needs root (debootstrap, chroot)" >&2; exit 2; }
command -v debootstrap >/dev/null || { echo "check-minimal-root: needs debootstrap" >&2; exit 2; }

# The first Debian archive URI this machine's apt uses (deb822 .sources or one-line .list).
mirror=$(cat /etc/apt/sources.list.d/*.sources 2>/dev/null \
           | awk '/^URIs:/ && $2 !~ /security/ { print $2; exit }')
if [ -z "$mirror" ]; then
  mirror=$(cat /etc/apt/sources.list /etc/apt/sources.list.d/*.list 2>/dev/null \
             | awk '$1 == "deb" && $0 !~ /security/ { for (i = 2; i <= NF; i++)
                      if ($i ~ /^[a-z]+:\/\//) { print $i; exit } }')
fi
[ -n "$mirror" ] || { echo "check-minimal-root: no Debian mirror in /etc/apt/sources*" >&2; exit 2; }

# Every mount under the root, deepest first.
mounts_under() { awk -v r="$1" '$2 == r || index($2, r "/") == 1 { print $2 }' /proc/mounts | sort -r; }
remove_root() {
  local m
  for m in $(mounts_under "$root"); do umount -l "$m" || true; done
  if [ -n "$(mounts_under "$root")" ]; then
    echo "check-minimal-root: mounts left under $root, not removing it" >&2; return 1
  fi
  rm -rf --one-file-system "$root"
}
cleanup() { [ "${KEEP_ROOT:-0}" = 1 ] && { for m in $(mounts_under "$root"); do umount -l "$m"; done; return; }; remove_root; }
[ ! -e "$root" ] || remove_root
mkdir -p "$(dirname "$root")"
trap cleanup EXIT

declare -A took
step() {
  local name=$1 t0=$SECONDS; shift
  echo "--- minimal root: $name"
  "$@"
  took[$name]=$((SECONDS - t0))
}

make_root() {
  # ccache is the only package added to minbase (the compile cache, empty at the start).
  debootstrap --variant=minbase --include=ccache "$suite" "$root" "$mirror" \
    >"$root.debootstrap.log" 2>&1 || { tail -n 30 "$root.debootstrap.log"; return 1; }
  rm -f "$root.debootstrap.log"
  # The same apt sources as this machine (mirror, suites, components).
  rm -f "$root/etc/apt/sources.list"
  cp /etc/apt/sources.list "$root/etc/apt/" 2>/dev/null || true
  for f in /etc/apt/sources.list.d/*.list /etc/apt/sources.list.d/*.sources; do
    [ -f "$f" ] && cp "$f" "$root/etc/apt/sources.list.d/"
  done
  # How this machine's apt reaches its mirror (Acquire:: settings: proxies, snapshot
  # validity), so apt inside behaves as apt outside; no package comes with it.
  for f in /etc/apt/apt.conf.d/*; do
    [ -f "$f" ] && grep -q '^[[:space:]]*Acquire::' "$f" && cp "$f" "$root/etc/apt/apt.conf.d/"
  done
  # Likewise the certificate authorities this machine adds to Debian's (a TLS-inspecting
  # egress proxy's): ca-certificates, once install-deps installs it, puts them in the
  # root's bundle, so npm reaches its registry from inside as from outside.
  if compgen -G '/usr/local/share/ca-certificates/*.crt' >/dev/null; then
    mkdir -p "$root/usr/local/share/ca-certificates"
    cp /usr/local/share/ca-certificates/*.crt "$root/usr/local/share/ca-certificates/"
  fi
  cp /etc/resolv.conf "$root/etc/resolv.conf"
  # dpkg syncs every file it unpacks; this root is thrown away after the run, so that
  # buys nothing here and costs the install minutes (Debian's own container images turn
  # it off the same way). README command 1 itself is run unchanged.
  echo force-unsafe-io >"$root/etc/dpkg/dpkg.cfg.d/02-myoface-ci-unsafe-io"
  # No service is started by a package installed in the chroot.
  printf '#!/bin/sh\nexit 101\n' >"$root/usr/sbin/policy-rc.d"
  chmod +x "$root/usr/sbin/policy-rc.d"
  mount -t proc proc "$root/proc"
  mount -t sysfs sysfs "$root/sys"
  # /dev with its submounts (pts, shm); slave, so nothing done under the root reaches
  # the host's /dev.
  mount --rbind /dev "$root/dev"
  mount --make-rslave "$root/dev"
  # The repository as a newcomer has it: a clone (of this checkout's HEAD).
  mkdir -p "$root/work"
  git clone -q --no-hardlinks "$src" "$root/work/myoface"
  git -C "$root/work/myoface" checkout -q --detach "$(git -C "$src" rev-parse HEAD)"
  # The shared reference data next to the checkout, where the tests look for it
  # (MYOFACE_WATERS_DIR, the real-expression set): read-only, not part of the repository.
  if [ -d "$src/../shared" ]; then
    mkdir -p "$root/work/shared"
    mount --bind "$(readlink -f "$src/../shared")" "$root/work/shared"
    mount -o remount,bind,ro "$root/work/shared"
  fi
}
in_root() {
  chroot "$root" /usr/bin/env -i HOME=/root TERM=dumb LANG=C.UTF-8 \
    PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
    ${NODE_EXTRA_CA_CERTS:+NODE_EXTRA_CA_CERTS=$NODE_EXTRA_CA_CERTS} \
    CCACHE_DIR=/root/.ccache CCACHE_IGNOREOPTIONS=-Werror \
    CMAKE_C_COMPILER_LAUNCHER=ccache CMAKE_CXX_COMPILER_LAUNCHER=ccache \
    JOBS="${JOBS:-$(nproc)}" /bin/bash -c "cd /work/myoface && $1"
}
command1() { in_root 'tools/install-deps.sh && tools/demo.sh'; }
native() {
  in_root 'tools/run-tests.sh native' 2>&1 | tee "$root.native.log"
  if grep -E '^[^ ]*:[0-9]+:[0-9]+: warning:' "$root.native.log" | sort -u | head -20 | grep .; then
    echo "check-minimal-root: the native build printed warnings (above)" >&2; return 1
  fi
  rm -f "$root.native.log"
}

step debootstrap make_root
step "install-deps && demo" command1
step "run-tests native" native
echo "--- minimal root: times (s)"
for s in debootstrap "install-deps && demo" "run-tests native"; do
  printf '  %-22s %5d\n' "$s" "${took[$s]}"
done
echo "check-minimal-root: ok (README command 1 and the native tests passed on minbase $suite)"
