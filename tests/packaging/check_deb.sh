#!/usr/bin/env bash
# Builds this build directory's .deb packages with CPack into a scratch directory and
# inspects them with Debian's own tools, independently of how cmake/MyofaceDebian.cmake
# computed them:
#   * two packages: myoface (the program) and myoface-dev (development files), both for
#     the Debian architecture the build was configured for, which matches the ELF machine
#     of the packaged files (readelf);
#   * myoface's Depends: every shared library the binary needs (readelf NEEDED) belongs to
#     a package (dpkg -S on the target's multiarch directory) that Depends names, directly
#     or as a virtual alternative that package provides (libblas3 | libblas.so.3);
#   * myoface-dev's Depends: every package its pkg-config files require (Requires:) is
#     owned (dpkg -S of that .pc file) by a package Depends names;
#   * files: the CLI, its man pages, the example and /etc config, the systemd unit and the
#     conffiles list in myoface; headers, static libraries, CMake and pkg-config files in
#     myoface-dev; nothing outside /usr, /etc, /lib; copyright and changelog in both;
#   * lintian (Debian's package checker) reports no error and no warning on either;
#   * installable: `apt-get install -s` of both resolves on this machine.
#
#   check_deb.sh BUILD_DIR DEB_ARCH MULTIARCH_TRIPLE LIBDIR WITH_TOOLS(0|1) SYSTEM_PREFIX(0|1)
# LIBDIR is CMAKE_INSTALL_LIBDIR (lib/<triple> for the /usr prefix); SYSTEM_PREFIX is 1
# when configured with CMAKE_INSTALL_PREFIX=/usr (then the conffile list ships).
set -euo pipefail
build=$1 deb_arch=$2 triple=$3 libdir=$4 with_tools=$5 system_prefix=$6
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
ok() { echo "ok: $*"; }

scratch=$(mktemp -d "${TMPDIR:-/tmp}/myoface-deb-test.XXXXXX")
trap 'rm -rf "$scratch"' EXIT
# -B keeps the packages and CPack's staging out of the build directory proper.
cpack -G DEB --config "$build/CPackConfig.cmake" -B "$scratch" >"$scratch/cpack.log" 2>&1 || {
  cat "$scratch/cpack.log"; echo "FAIL: cpack"; exit 1; }
find_deb() {  # find_deb PACKAGE -> its .deb path, or nothing
  local f
  for f in "$scratch/$1"_*.deb; do if [ -f "$f" ]; then echo "$f"; fi; done
}
dev=$(find_deb myoface-dev)
prog=$(find_deb myoface)
[ -n "$dev" ] || { cat "$scratch/cpack.log"; echo "FAIL: no myoface-dev_*.deb produced"; exit 1; }
if [ "$with_tools" = 1 ] && [ -z "$prog" ]; then
  cat "$scratch/cpack.log"; echo "FAIL: no myoface_*.deb produced"; exit 1
fi
debs=("$dev")
[ -z "$prog" ] || debs=("$prog" "$dev")

# lintian (Debian's package checker) takes most of this test's time, on one core: every
# package is linted at once, in the background, while the other checks run; the results
# are read after the loop below.
declare -A lintian_pid=()
if command -v lintian >/dev/null; then
  for deb in "${debs[@]}"; do
    pkg=$(dpkg-deb -f "$deb" Package)
    # --fail-on makes any error or warning a non-zero exit; every tag it prints (info and
    # pedantic ones too) is shown.
    lintian --fail-on error,warning --display-info "$deb" >"$scratch/$pkg.lintian" 2>&1 &
    lintian_pid[$pkg]=$!
  done
fi

# ELF machine names as readelf prints them, per Debian architecture.
case "$deb_arch" in
  amd64) machine="Advanced Micro Devices X86-64" ;;
  arm64) machine="AArch64" ;;
  armhf) machine="ARM" ;;
  *) machine="?" ;;
esac

# The package names a Depends value accepts, one a line: alternatives split, version
# constraints and :arch qualifiers dropped.
depends_names() {
  printf '%s\n' "$1" | tr ',|' '\n\n' \
    | sed -e 's/([^)]*)//g' -e 's/:[a-z0-9]*//' -e 's/^[[:space:]]*//' -e 's/[[:space:]]*$//' \
    | grep -v '^$' || true
}
# The package (name without :arch) owning path $1 for the target architecture. dpkg's
# database holds the path the package ships, which is not always the one a lookup spells:
# libc6 ships /lib/<triple>/libc.so.6 (merged /usr makes it /usr/lib/... too), and
# libblas.so.3 is an alternatives link to /usr/lib/<triple>/blas/libblas.so.3. So ask for
# the path and its link target, each under /lib and /usr/lib.
path_owner() {
  local c v o
  for c in "$1" "$(readlink -f "$1")"; do
    for v in "$c" "${c/#\/usr\/lib\//\/lib\/}" "${c/#\/lib\//\/usr\/lib\/}"; do
      # "libc6:arm64: /lib/aarch64-linux-gnu/libc.so.6" (or "a, b: path" when shared)
      o=$(dpkg-query -S "$v" 2>/dev/null | grep -v '^diversion' | head -1 \
            | sed 's/: \/.*//' | tr ',' '\n' | sed 's/^ *//' | grep -E ":$deb_arch\$|^[^:]+\$" \
            | head -1 | cut -d: -f1 || true)
      [ -n "$o" ] && { echo "$o"; return; }
    done
  done
  return 0
}
lib_owner() {  # the owner of shared library $1 in the target's multiarch directories
  local d
  for d in "/usr/lib/$triple" "/lib/$triple"; do
    [ -e "$d/$1" ] && { path_owner "$d/$1"; return; }
  done
  return 0
}
# The names in $2 (one a line) that package $1 of the target architecture Provides, e.g.
# libopenblas0-pthread -> libblas.so.3; empty when it provides none of them.
provided_by() {
  local p
  dpkg-query -W -f='${Provides}\n' "$1:$deb_arch" 2>/dev/null | tr ',' '\n' \
    | sed -e 's/([^)]*)//g' -e 's/^[[:space:]]*//' -e 's/[[:space:]]*$//' | grep -v '^$' \
    | while read -r p; do printf '%s\n' "$2" | grep -qxF -- "$p" && echo "$p"; done | head -1
}
# Is package $1 accepted by the Depends names $2 (named, or providing a named virtual)?
depends_accepts() {
  printf '%s\n' "$2" | grep -qxF -- "$1" && return 0
  [ -n "$(provided_by "$1" "$2")" ]
}

# --- both packages: name, architecture, location of files, copyright, changelog ---
for deb in "${debs[@]}"; do
  pkg=$(dpkg-deb -f "$deb" Package)
  echo "== $pkg: $(basename "$deb")"
  case "$(basename "$deb")" in
    "${pkg}_"*"_$deb_arch.deb") ok "$pkg: file name ends in _$deb_arch.deb" ;;
    *) fail "$pkg: file name $(basename "$deb") does not end in _$deb_arch.deb" ;;
  esac
  [ "$(dpkg-deb -f "$deb" Architecture)" = "$deb_arch" ] && ok "$pkg: Architecture: $deb_arch" \
    || fail "$pkg: Architecture: '$(dpkg-deb -f "$deb" Architecture)', expected $deb_arch"
  mkdir -p "$scratch/$pkg"
  dpkg-deb -x "$deb" "$scratch/$pkg"
  dpkg-deb -c "$deb" | awk '{print $6}' | sed 's|^\./|/|' >"$scratch/$pkg.files"
  bad=$(grep -vE '^/(usr|etc|lib)(/|$)|^/$' "$scratch/$pkg.files" || true)
  [ -z "$bad" ] && ok "$pkg: files only under /usr, /etc, /lib" \
    || fail "$pkg: files outside /usr, /etc, /lib: $bad"
  ! grep -q '^/usr/local' "$scratch/$pkg.files" || fail "$pkg: files under /usr/local"
  for f in copyright changelog.gz; do
    grep -qx "/usr/share/doc/$pkg/$f" "$scratch/$pkg.files" && ok "$pkg: /usr/share/doc/$pkg/$f" \
      || fail "$pkg: no /usr/share/doc/$pkg/$f"
  done
done
# lintian's verdicts (started above).
if command -v lintian >/dev/null; then
  for deb in "${debs[@]}"; do
    pkg=$(dpkg-deb -f "$deb" Package)
    echo "== $pkg: lintian"
    if wait "${lintian_pid[$pkg]}"; then
      ok "$pkg: lintian $(lintian --version | awk '{print $2}'): no error, no warning"
    else
      fail "$pkg: lintian reports errors or warnings"
    fi
    sed 's/^/  lintian: /' "$scratch/$pkg.lintian"
  done
else
  fail "lintian not installed (apt-get install lintian)"
fi

expect_file() {  # expect_file PACKAGE PATH
  grep -qx "$2" "$scratch/$1.files" && ok "$1 installs $2" || fail "$1 does not install $2"
}

# --- myoface-dev ---------------------------------------------------------------------------
expect_file myoface-dev /usr/include/myoface/runtime/rig.h
expect_file myoface-dev /usr/include/myoface/solver/contraction_solver.h
expect_file myoface-dev "/usr/$libdir/libmyoface_runtime.a"
expect_file myoface-dev "/usr/$libdir/libmyoface_rig_host.a"
expect_file myoface-dev "/usr/$libdir/libmyoface_solver.a"
expect_file myoface-dev "/usr/$libdir/libmyoface_solver_host.a"
expect_file myoface-dev /usr/include/myoface/solver/expression_reading_fit.h
expect_file myoface-dev "/usr/$libdir/libmyoface_core.a"
expect_file myoface-dev /usr/include/myoface/core/status.h
expect_file myoface-dev "/usr/$libdir/cmake/myoface/myofaceConfig.cmake"
expect_file myoface-dev "/usr/$libdir/pkgconfig/myoface.pc"
expect_file myoface-dev "/usr/$libdir/pkgconfig/myoface-solver.pc"
expect_file myoface-dev "/usr/$libdir/pkgconfig/myoface-rig-host.pc"
expect_file myoface-dev "/usr/$libdir/pkgconfig/myoface-solver-host.pc"
! grep -q '^/usr/bin/' "$scratch/myoface-dev.files" || fail "myoface-dev ships programs"
# The static libraries' objects must be for the package's architecture too.
obj_machine=$(cd "$scratch" && ar p "myoface-dev/usr/$libdir/libmyoface_core.a" status.cpp.o \
  >status.o 2>/dev/null && readelf -h status.o | sed -n 's/^ *Machine: *//p' || true)
[ "$obj_machine" = "$machine" ] && ok "libmyoface_core.a objects are $machine" \
  || fail "libmyoface_core.a objects are '$obj_machine', expected $machine"
dev_depends=$(dpkg-deb -f "$dev" Depends)
echo "myoface-dev Depends: $dev_depends"
dev_names=$(depends_names "$dev_depends")
# Every package the .pc files require, other than myoface's own, by the owner of its .pc.
for req in $(cat "$scratch"/myoface-dev/usr/"$libdir"/pkgconfig/*.pc | sed -n 's/^Requires: *//p' \
               | tr ',' '\n' | awk '{print $1}' | grep -v '^myoface' | sort -u); do
  owner=""
  for d in "/usr/lib/$triple/pkgconfig" /usr/share/pkgconfig /usr/lib/pkgconfig; do
    [ -e "$d/$req.pc" ] && { owner=$(path_owner "$d/$req.pc"); break; }
  done
  if [ -z "$owner" ]; then fail "Requires $req: no $deb_arch package owns $req.pc"; continue; fi
  depends_accepts "$owner" "$dev_names" && ok "Requires $req -> $owner is in Depends" \
    || fail "Requires $req -> $owner missing from myoface-dev's Depends"
done

# --- myoface -------------------------------------------------------------------------------
if [ "$with_tools" = 1 ]; then
  [ "$(dpkg-deb -f "$prog" Recommends)" = libdlib-data ] && ok "myoface: Recommends: libdlib-data" \
    || fail "myoface: Recommends: '$(dpkg-deb -f "$prog" Recommends)'"
  expect_file myoface /usr/bin/myoface
  expect_file myoface /usr/share/man/man1/myoface.1.gz
  expect_file myoface /usr/share/man/man1/myoface-run.1.gz
  expect_file myoface /usr/share/myoface/examples/myoface.toml
  expect_file myoface /usr/share/doc/myoface/README.md
  expect_file myoface /etc/myoface/myoface.toml
  expect_file myoface /lib/systemd/system/myoface.service
  # The compact landmark model, built at build time from Debian's dlib model (native builds).
  if [ "$deb_arch" = "$(dpkg --print-architecture)" ] \
     && [ -f /usr/share/dlib/shape_predictor_68_face_landmarks.dat ]; then
    expect_file myoface /usr/share/myoface/face68.myl
  fi
  ! grep -qE '^/usr/(include|lib/.*\.a$)' "$scratch/myoface.files" \
    || fail "myoface ships development files"
  grep -q '^ExecStart=/usr/bin/myoface run .*--config /etc/myoface/myoface.toml' \
    "$scratch/myoface/lib/systemd/system/myoface.service" \
    && ok "myoface.service runs /usr/bin/myoface with /etc/myoface/myoface.toml" \
    || fail "myoface.service ExecStart: $(grep ExecStart "$scratch/myoface/lib/systemd/system/myoface.service")"
  if [ "$system_prefix" = 1 ]; then
    dpkg-deb --ctrl-tarfile "$prog" | tar -xO ./conffiles >"$scratch/conffiles" 2>/dev/null || true
    grep -qx /etc/myoface/myoface.toml "$scratch/conffiles" \
      && ok "conffiles lists /etc/myoface/myoface.toml" || fail "conffiles: $(cat "$scratch/conffiles")"
  fi
  bin="$scratch/myoface/usr/bin/myoface"
  bin_machine=$(readelf -h "$bin" | sed -n 's/^ *Machine: *//p')
  [ "$bin_machine" = "$machine" ] && ok "/usr/bin/myoface is $machine" \
    || fail "/usr/bin/myoface is '$bin_machine', expected $machine"
  readelf -S "$bin" | grep -qE ' \.(symtab|debug_)' && fail "/usr/bin/myoface is not stripped" \
    || ok "/usr/bin/myoface is stripped (no .symtab, no .debug_*)"
  depends=$(dpkg-deb -f "$prog" Depends)
  echo "myoface Depends: $depends"
  names=$(depends_names "$depends")
  # Every NEEDED library -> the Debian package owning it for this architecture -> Depends.
  for lib in $(readelf -d "$bin" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p'); do
    owner=$(lib_owner "$lib")
    if [ -z "$owner" ]; then fail "NEEDED $lib: no $deb_arch package owns it in /usr/lib/$triple or /lib/$triple"; continue; fi
    if printf '%s\n' "$names" | grep -qxF -- "$owner"; then
      ok "NEEDED $lib -> $owner is in Depends"
    elif provided=$(provided_by "$owner" "$names") && [ -n "$provided" ]; then
      # A virtual alternative ("libblas3 | libblas.so.3") that this machine's provider
      # (libopenblas0-pthread, ...) satisfies: any provider is right, not only ours.
      ok "NEEDED $lib -> $owner provides $provided, which Depends names"
    else
      fail "NEEDED $lib -> $owner missing from Depends (neither named nor a virtual it provides)"
    fi
  done
  echo "$depends" | grep -qE -- '-dev\b' && fail "myoface Depends names a -dev package" \
    || ok "no -dev in myoface's Depends"
fi

# Installable: apt resolves the packages and their Depends for this architecture (simulated
# with -s: nothing is installed, no root needed). Needs the architecture known to dpkg
# (tools/install-cross-deps.sh adds arm64/armhf) and apt's package lists; without the
# architecture apt cannot consider the package at all, which is said, not failed.
if command -v apt-get >/dev/null; then
  if [ "$deb_arch" = "$(dpkg --print-architecture)" ] \
     || dpkg --print-foreign-architectures | grep -qx "$deb_arch"; then
    if apt-get install -s -q "${debs[@]}" >"$scratch/apt.log" 2>&1 \
       && grep -qE "^Inst myoface-dev(:$deb_arch)? " "$scratch/apt.log"; then
      ok "apt-get install -s resolves ($(grep -c '^Inst ' "$scratch/apt.log") package(s) to install)"
    else
      sed 's/^/  apt: /' "$scratch/apt.log"
      fail "apt-get install -s of the packages does not resolve"
    fi
  else
    echo "note: $deb_arch is not a dpkg architecture on this machine: installability not checked"
  fi
fi

if [ "$fails" -gt 0 ]; then echo "$fails check(s) failed"; exit 1; fi
echo "all package checks passed"
