#!/usr/bin/env bash
# CTest driver of live_page_test.mjs: makes the clip (ffmpeg, from the astronaut photo
# python3-skimage ships: 48 s at 5 fps whose face is stretched taller every other 4 s, so
# the solved face changes), installs playwright-core (npm ci, from package-lock.json) once
# into the build tree, and runs the browser test. playwright-core is pinned to 1.61.1, the
# newest that runs on Debian 12's Node.js 18 (1.62 and later need Node 20). Exit 77 =
# skipped (CTest SKIP).
#   run_live_page_test.sh MYOFACE SOURCE_DIR WORK_DIR
set -euo pipefail
myoface=$(readlink -f "$1") src=$(readlink -f "$2") work=$(readlink -m "$3")
photo=/usr/lib/python3/dist-packages/skimage/data/astronaut.png
[ -x /usr/bin/chromium ] || { echo "SKIP: no /usr/bin/chromium (apt-get install chromium)"; exit 77; }
[ -f "$photo" ] || { echo "SKIP: $photo absent (apt-get install python3-skimage)"; exit 77; }
command -v ffmpeg >/dev/null || { echo "SKIP: no ffmpeg"; exit 77; }
command -v npm >/dev/null || { echo "SKIP: no npm"; exit 77; }
mkdir -p "$work"
clip="$work/stretch.y4m"
if [ ! -s "$clip" ]; then
  ffmpeg -v error -y -loop 1 -framerate 5 -i "$photo" -t 48 \
    -vf "scale=w=800:h='800*(1+0.25*gt(mod(t\,8)\,4))':eval=frame,crop=640:480:80:40,format=gray" \
    -pix_fmt gray "$clip.tmp.y4m"
  mv "$clip.tmp.y4m" "$clip"
fi
# Installed again when the pinned version changed (the lock file differs from the copy).
if [ ! -f "$work/node_modules/playwright-core/package.json" ] ||
   ! cmp -s "$src/tests/http/package-lock.json" "$work/package-lock.json"; then
  cp "$src/tests/http/package.json" "$src/tests/http/package-lock.json" "$work/"
  npm ci --prefix "$work" --no-audit --no-fund --loglevel=error
fi
cp "$src/tests/http/live_page_test.mjs" "$work/"
cd "$work"
exec node live_page_test.mjs "$myoface" "$clip" "$work/artefacts"
