#!/usr/bin/env bash
# Installs the ARM cross toolchains, QEMU user-mode emulation and the target libraries
# from Debian multiarch (arm64 and armhf), as root on Debian 12. Idempotent.
#   tools/install-cross-deps.sh [arm64] [armhf]     (both by default)
# arm64 gets everything the full build needs (libcamera, dlib, ...); armhf gets what the
# runtime + solver tests need (their build needs Eigen, header-only, and GoogleTest).
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
arches=("$@")
[ "${#arches[@]}" -gt 0 ] || arches=(arm64 armhf)

pkgs=(qemu-user)
for a in "${arches[@]}"; do
  dpkg --print-foreign-architectures | grep -qx "$a" || dpkg --add-architecture "$a"
  case "$a" in
    arm64)
      pkgs+=(g++-aarch64-linux-gnu
             libcamera-dev:arm64 libdlib-dev:arm64 libstb-dev:arm64
             libtomlplusplus-dev:arm64 libtinyobjloader-dev:arm64 libtinygltf-dev:arm64
             libgtest-dev:arm64 libgmock-dev:arm64
             # dlib's CMake config links these by path; libdlib-dev does not depend on them.
             libjpeg62-turbo-dev:arm64 libblas-dev:arm64 liblapack-dev:arm64) ;;
    armhf)
      pkgs+=(g++-arm-linux-gnueabihf libgtest-dev:armhf libgmock-dev:armhf) ;;
    *) echo "install-cross-deps: unknown architecture '$a' (arm64 or armhf)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
echo "install-cross-deps: ready for ${arches[*]}"
