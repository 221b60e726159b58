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
           libjpeg62-turbo-dev libblas-dev liblapack-dev; do
    # (the last three: dlib's CMake config links them by path; libdlib-dev does not
    # depend on them)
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
echo "install-cross-deps: ready for ${arches[*]}"
