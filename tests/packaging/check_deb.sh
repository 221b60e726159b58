#!/usr/bin/env bash
# Builds the .deb for this build directory with CPack into a scratch directory and
# inspects it with dpkg-deb, independently of how MyofacePackaging.cmake computed it:
#   * Architecture: matches the ELF machine of the packaged files (readelf), and the
#     Debian architecture the build was configured for;
#   * Depends: every shared library the packaged ELF files need (readelf NEEDED) belongs
#     to a package (dpkg -S on the target's multiarch directory) that Depends names;
#   * files: the CLI, the example and /etc config, the systemd unit, the conffiles list,
#     the libraries and headers, and nothing outside /usr, /etc, /lib;
#   * installable: `apt-get install -s ./package.deb` resolves on this machine.
#
#   check_deb.sh BUILD_DIR DEB_ARCH MULTIARCH_TRIPLE LIBDIR WITH_TOOLS(0|1) SYSTEM_PREFIX(0|1)
# LIBDIR is CMAKE_INSTALL_LIBDIR (lib/<triple> for the /usr prefix); SYSTEM_PREFIX is 1
# when configured with CMAKE_INSTALL_PREFIX=/usr (then /etc and the systemd unit ship).
set -euo pipefail
build=$1 deb_arch=$2 triple=$3 libdir=$4 with_tools=$5 system_prefix=$6
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
ok() { echo "ok: $*"; }

scratch=$(mktemp -d "${TMPDIR:-/tmp}/myoface-deb-test.XXXXXX")
trap 'rm -rf "$scratch"' EXIT
# -B keeps the package and CPack's staging out of the build directory proper.
cpack -G DEB --config "$build/CPackConfig.cmake" -B "$scratch" >"$scratch/cpack.log" 2>&1 || {
  cat "$scratch/cpack.log"; echo "FAIL: cpack"; exit 1; }
debs=("$scratch"/myoface_*.deb)
[ -f "${debs[0]}" ] || { cat "$scratch/cpack.log"; echo "FAIL: no myoface_*.deb produced"; exit 1; }
deb=${debs[0]}
echo "package: $(basename "$deb")"
case "$(basename "$deb")" in
  myoface_*_"$deb_arch".deb) ok "file name ends in _$deb_arch.deb" ;;
  *) fail "file name $(basename "$deb") does not end in _$deb_arch.deb" ;;
esac

field() { dpkg-deb -f "$deb" "$1"; }
[ "$(field Package)" = myoface ] && ok "Package: myoface" || fail "Package: $(field Package)"
[ "$(field Architecture)" = "$deb_arch" ] && ok "Architecture: $deb_arch" \
  || fail "Architecture: '$(field Architecture)', expected $deb_arch"
depends=$(field Depends)
echo "Depends: $depends"
# The package names Depends accepts, one a line: alternatives ("libblas3 | libblas.so.3")
# split, version constraints and :arch qualifiers dropped.
depends_names=$(printf '%s\n' "$depends" | tr ',|' '\n\n' \
  | sed -e 's/([^)]*)//g' -e 's/:[a-z0-9]*//' -e 's/^[[:space:]]*//' -e 's/[[:space:]]*$//' \
  | grep -v '^$' || true)

# The package (name without :arch) that owns shared library $1 of the target architecture.
# dpkg's database holds the path the package ships, which is not always the one a lookup
# spells: libc6 ships /lib/<triple>/libc.so.6 (merged /usr makes it /usr/lib/... too), and
# libblas.so.3 is an alternatives link to /usr/lib/<triple>/blas/libblas.so.3. So ask for
# the link and its target, each under /lib and /usr/lib.
lib_owner() {
  local d p c v o
  for d in "/usr/lib/$triple" "/lib/$triple"; do
    p="$d/$1"
    [ -e "$p" ] || continue
    for c in "$p" "$(readlink -f "$p")"; do
      for v in "$c" "${c/#\/usr\/lib\//\/lib\/}" "${c/#\/lib\//\/usr\/lib\/}"; do
        # "libc6:arm64: /lib/aarch64-linux-gnu/libc.so.6" (or "a, b: path" when shared)
        o=$(dpkg-query -S "$v" 2>/dev/null | grep -v '^diversion' | head -1 \
              | sed 's/: \/.*//' | tr ',' '\n' | sed 's/^ *//' | grep -E ":$deb_arch\$|^[^:]+\$" \
              | head -1 | cut -d: -f1 || true)
        [ -n "$o" ] && { echo "$o"; return; }
      done
    done
  done
  return 0
}

# The Depends names (one a line in $2) that package $1 of the target architecture
# Provides, e.g. libopenblas0-pthread -> libblas.so.3; empty when it provides none.
provided_by() {
  local p
  dpkg-query -W -f='${Provides}\n' "$1:$deb_arch" 2>/dev/null | tr ',' '\n' \
    | sed -e 's/([^)]*)//g' -e 's/^[[:space:]]*//' -e 's/[[:space:]]*$//' | grep -v '^$' \
    | while read -r p; do printf '%s\n' "$2" | grep -qxF -- "$p" && echo "$p"; done | head -1
}

mkdir "$scratch/root"
dpkg-deb -x "$deb" "$scratch/root"
dpkg-deb -c "$deb" | awk '{print $6}' | sed 's|^\./|/|' >"$scratch/files"

# Everything installed lives under /usr, /etc or /lib (systemd unit); nothing in /usr/local.
bad=$(grep -vE '^/(usr|etc|lib)(/|$)|^/$' "$scratch/files" || true)
[ -z "$bad" ] && ok "files only under /usr, /etc, /lib" || fail "files outside /usr,/etc,/lib: $bad"
grep -q '^/usr/local' "$scratch/files" && fail "files under /usr/local" || true

expect_file() { grep -qx "$1" "$scratch/files" && ok "installs $1" || fail "does not install $1"; }
expect_file /usr/include/myoface/runtime/rig.h
expect_file /usr/include/myoface/solver/contraction_solver.h
expect_file "/usr/$libdir/libmyoface_runtime.a"
expect_file "/usr/$libdir/libmyoface_solver.a"
expect_file "/usr/$libdir/cmake/myoface/myofaceConfig.cmake"
expect_file "/usr/$libdir/pkgconfig/myoface.pc"

# ELF machine names as readelf prints them, per Debian architecture.
case "$deb_arch" in
  amd64) machine="Advanced Micro Devices X86-64" ;;
  arm64) machine="AArch64" ;;
  armhf) machine="ARM" ;;
  *) machine="?" ;;
esac
# The static libraries' objects must be for the package's architecture too.
obj_machine=$(cd "$scratch" && ar p "root/usr/$libdir/libmyoface_solver.a" status.cpp.o \
  >status.o 2>/dev/null && readelf -h status.o | sed -n 's/^ *Machine: *//p' || true)
[ "$obj_machine" = "$machine" ] && ok "libmyoface_solver.a objects are $machine" \
  || fail "libmyoface_solver.a objects are '$obj_machine', expected $machine"

if [ "$with_tools" = 1 ]; then
  expect_file /usr/bin/myoface
  expect_file /usr/share/myoface/examples/myoface.toml
  expect_file /usr/share/doc/myoface/README.md
fi
# The compact landmark model, built at build time from Debian's dlib model (native builds).
if [ "$with_tools" = 1 ] && [ "$deb_arch" = "$(dpkg --print-architecture)" ] \
   && [ -f /usr/share/dlib/shape_predictor_68_face_landmarks.dat ]; then
  expect_file /usr/share/myoface/face68.myl
fi
if [ "$with_tools" = 1 ] && [ "$system_prefix" = 1 ]; then
  expect_file /etc/myoface/myoface.toml
  expect_file /lib/systemd/system/myoface.service
  dpkg-deb --ctrl-tarfile "$deb" | tar -xO ./conffiles >"$scratch/conffiles" 2>/dev/null || true
  grep -qx /etc/myoface/myoface.toml "$scratch/conffiles" \
    && ok "conffiles lists /etc/myoface/myoface.toml" || fail "conffiles: $(cat "$scratch/conffiles")"
  bin="$scratch/root/usr/bin/myoface"
  bin_machine=$(readelf -h "$bin" | sed -n 's/^ *Machine: *//p')
  [ "$bin_machine" = "$machine" ] && ok "/usr/bin/myoface is $machine" \
    || fail "/usr/bin/myoface is '$bin_machine', expected $machine"
  # Every NEEDED library -> the Debian package owning it for this architecture -> Depends.
  for lib in $(readelf -d "$bin" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p'); do
    owner=$(lib_owner "$lib")
    if [ -z "$owner" ]; then fail "NEEDED $lib: no $deb_arch package owns it in /usr/lib/$triple or /lib/$triple"; continue; fi
    if printf '%s\n' "$depends_names" | grep -qxF -- "$owner"; then
      ok "NEEDED $lib -> $owner is in Depends"
    elif provided=$(provided_by "$owner" "$depends_names") && [ -n "$provided" ]; then
      # A virtual alternative ("libblas3 | libblas.so.3") that this machine's provider
      # (libopenblas0-pthread, ...) satisfies: any provider is right, not only ours.
      ok "NEEDED $lib -> $owner provides $provided, which Depends names"
    else
      fail "NEEDED $lib -> $owner missing from Depends (neither named nor a virtual it provides)"
    fi
  done
  # It must not depend on -dev packages or on the host's architecture explicitly.
  echo "$depends" | grep -qE -- '-dev\b' && fail "Depends names a -dev package" || ok "no -dev in Depends"
fi
# Installable: apt resolves the package and its Depends for this architecture (simulated
# with -s: nothing is installed, no root needed). Needs the architecture known to dpkg
# (tools/install-cross-deps.sh adds arm64/armhf) and apt's package lists; without the
# architecture apt cannot consider the package at all, which is said, not failed.
if command -v apt-get >/dev/null; then
  if [ "$deb_arch" = "$(dpkg --print-architecture)" ] \
     || dpkg --print-foreign-architectures | grep -qx "$deb_arch"; then
    if apt-get install -s -q "$deb" >"$scratch/apt.log" 2>&1 \
       && grep -qE "^Inst myoface(:$deb_arch)? " "$scratch/apt.log"; then
      ok "apt-get install -s resolves ($(grep -c '^Inst ' "$scratch/apt.log") package(s) to install)"
    else
      sed 's/^/  apt: /' "$scratch/apt.log"
      fail "apt-get install -s $(basename "$deb") does not resolve"
    fi
  else
    echo "note: $deb_arch is not a dpkg architecture on this machine: installability not checked"
  fi
fi
[ "$(field Recommends)" = libdlib-data ] && ok "Recommends: libdlib-data" \
  || fail "Recommends: '$(field Recommends)'"

if [ "$fails" -gt 0 ]; then echo "$fails check(s) failed"; exit 1; fi
echo "all package checks passed"
