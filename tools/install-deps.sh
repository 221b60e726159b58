#!/usr/bin/env bash
# Installs everything myoface needs to build, test and run on Debian 12 (as root), from
# Debian's own packages only. Idempotent. Usage: tools/install-deps.sh [--cross]
#   --cross   also the ARM cross toolchains, QEMU and the arm64/armhf target libraries
#             (see tools/install-cross-deps.sh).
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi

PACKAGES=(
  # toolchain
  build-essential cmake ninja-build pkg-config git ca-certificates
  # core + platform libraries
  libeigen3-dev libstb-dev libcamera-dev libdlib-dev libdlib-data
  # dlib's CMake config links these by path and libdlib-dev does not depend on them
  # (a minimal Debian root lacks libjpeg.so; the BLAS/LAPACK .so links come from these)
  libjpeg62-turbo-dev libblas-dev liblapack-dev
  libcli11-dev libtomlplusplus-dev nlohmann-json3-dev
  libtinyobjloader-dev libtinygltf-dev
  # the live page (--http): HTTP/WebSocket server, JPEG frames
  libwebsockets-dev
  # tests and benchmarks (oscpack: test-only, an independent check of our OSC codec)
  libgtest-dev libgmock-dev libbenchmark-dev liboscpack-dev
  liblo-tools ffmpeg python3-skimage
  # the live page's browser test (playwright-core from npm drives Debian's Chromium)
  chromium
  # fuzzing and sanitizers
  clang libclang-rt-14-dev
  # the formatting check (tools/check-format.sh)
  clang-format
  # packaging: .deb checks, man pages from the CLI's help, the minimal-root CI stage
  dpkg-dev file lintian help2man debootstrap
)

# npm bundles the live page's script at build time (three.js, esbuild from the npm
# registry). A machine that already has Node.js with its own npm (e.g. NodeSource's nodejs,
# which conflicts with Debian's npm package) keeps it.
command -v npm >/dev/null 2>&1 || PACKAGES+=(nodejs npm)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

if [ "${1:-}" = "--cross" ]; then
  "$(dirname "$0")/install-cross-deps.sh"
fi
echo "install-deps: all packages present"
