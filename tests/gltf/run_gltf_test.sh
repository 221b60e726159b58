#!/usr/bin/env bash
# CTest driver of gltf_test.mjs: installs the Khronos glTF validator and three.js (npm ci,
# from package-lock.json) once into the build tree and runs the node test on the file
# `myoface export-gltf` writes. Exit 77 = skipped (CTest SKIP).
#   run_gltf_test.sh MYOFACE SOURCE_DIR WORK_DIR
set -euo pipefail
myoface=$1 src=$2 work=$3
command -v node >/dev/null || { echo "SKIP: no node (apt-get install nodejs)"; exit 77; }
command -v npm >/dev/null || { echo "SKIP: no npm (apt-get install npm)"; exit 77; }
mkdir -p "$work"
if ! cmp -s "$src/tests/gltf/package-lock.json" "$work/package-lock.json" ||
   [ ! -f "$work/node_modules/gltf-validator/package.json" ]; then
  cp "$src/tests/gltf/package.json" "$src/tests/gltf/package-lock.json" "$work/"
  npm ci --prefix "$work" --no-audit --no-fund --loglevel=error
fi
cp "$src/tests/gltf/gltf_test.mjs" "$work/"
cd "$work"
exec node gltf_test.mjs "$myoface" "$src/models/default/rig.json" "$work/artefacts"
