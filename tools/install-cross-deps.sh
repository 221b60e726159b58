#!/usr/bin/env bash
# Installs the ARM cross toolchains, QEMU user-mode emulation and the target libraries
# from Debian multiarch (arm64 and armhf), as root on Debian 12. Idempotent.
#   tools/install-cross-deps.sh [arm64] [armhf]     (both by default)
# Each architecture gets everything the full build needs (libcamera, dlib, toml++, ...):
# every one of them is a Multi-Arch: same package in Debian 12 for arm64 and armhf alike.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
arches=("$@")
[ "${#arches[@]}" -gt 0 ] || arches=(arm64 armhf)

pkgs=(qemu-user)
for a in "${arches[@]}"; do
  dpkg --print-foreign-architectures | grep -qx "$a" || dpkg --add-architecture "$a"
  case "$a" in
    arm64) pkgs+=(g++-aarch64-linux-gnu) ;;
    armhf) pkgs+=(g++-arm-linux-gnueabihf) ;;
    *) echo "install-cross-deps: unknown architecture '$a' (arm64 or armhf)" >&2; exit 2 ;;
  esac
  # The same target libraries for both: the whole program builds for either.
  for p in libcamera-dev libdlib-dev libstb-dev libtomlplusplus-dev libtinyobjloader-dev \
           libtinygltf-dev libgtest-dev libgmock-dev \
           libjpeg62-turbo-dev libblas-dev liblapack-dev \
           libwebsockets17 libcap-dev libssl-dev; do
    # (libjpeg, blas, lapack: dlib's CMake config links them by path; libdlib-dev does
    # not depend on them. libwebsockets17 + libcap-dev: the live page, see below;
    # libssl-dev: libwebsockets.h includes OpenSSL's headers, whose opensslconf.h is
    # per architecture.)
    pkgs+=("$p:$a")
  done
done

missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
# The live page's libwebsockets for the target. Debian 12's libwebsockets-dev is marked
# Multi-Arch: same but is not co-installable: dpkg refuses to unpack the second
# architecture ("trying to overwrite shared '/usr/include/lws_config.h', which is
# different", the header records its own libdir). So the target's -dev package is
# unpacked aside, under $stage/<triple>, with its pkg-config file pointed there and its
# link symlink at the installed libwebsockets17:<arch>; the cross toolchain files search
# that directory (toolchains/common-linux-cross.cmake). Nothing under /usr is touched.
stage=/usr/local/lib/myoface-cross
for a in "${arches[@]}"; do
  case "$a" in arm64) triple=aarch64-linux-gnu ;; armhf) triple=arm-linux-gnueabihf ;; esac
  dest=$stage/$triple
  [ -f "$dest/pkgconfig/libwebsockets.pc" ] && continue
  tmp=$(mktemp -d)
  (cd "$tmp" && apt-get download -qq "libwebsockets-dev:$a" 2>/dev/null) \
    || { rm -rf "$tmp"; echo "install-cross-deps: cannot download libwebsockets-dev:$a" >&2; exit 1; }
  dpkg-deb -x "$tmp"/libwebsockets-dev_*_"$a".deb "$tmp/root"
  mkdir -p "$dest/pkgconfig" "$dest/lib"
  rm -rf "$dest/include"
  cp -a "$tmp/root/usr/include" "$dest/include"
  ln -sf "/usr/lib/$triple/libwebsockets.so.17" "$dest/lib/libwebsockets.so"
  sed -e "s|^prefix=.*|prefix=\"$dest\"|" -e 's|^libdir=.*|libdir=${prefix}/lib|' \
      -e 's|^includedir=.*|includedir=${prefix}/include|' \
      "$tmp/root/usr/lib/$triple/pkgconfig/libwebsockets.pc" > "$dest/pkgconfig/libwebsockets.pc"
  rm -rf "$tmp"
done
echo "install-cross-deps: ready for ${arches[*]}"
