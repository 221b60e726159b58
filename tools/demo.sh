#!/usr/bin/env bash
# The main job on a real input: builds `myoface` (Release), then runs it on the
# public-domain NASA portrait that Debian's python3-skimage ships, streaming the
# `myoface` OSC protocol to a local port where `myoface receive` checks it, and writing
# a CSV record and a preview PNG. Prints what it found. Usage: tools/demo.sh [IMAGE]
set -euo pipefail
cd "$(dirname "$0")/.."
IMAGE="${1:-/usr/lib/python3/dist-packages/skimage/data/astronaut.png}"
OUT="${OUT:-out/demo}"
PORT="${PORT:-39600}"
[ -f "$IMAGE" ] || { echo "demo: $IMAGE not found (apt-get install python3-skimage)" >&2; exit 2; }

cmake --preset default -G Ninja > /dev/null
cmake --build --preset default -j"$(nproc)" --target myoface
BIN=build/tools/myoface
mkdir -p "$OUT"
rm -f "$OUT"/*.png "$OUT"/*.csv

# A receiver on loopback, so the demo shows the stream really leaves the process.
"$BIN" receive --port "$PORT" --protocol myoface --count 1 --timeout 30 \
  --csv "$OUT/received.csv" > "$OUT/receive.log" 2>&1 &
RECV=$!
sleep 0.5

echo "== myoface run --input $IMAGE"
"$BIN" run --input "$IMAGE" --udp "127.0.0.1:$PORT" --protocol myoface \
  --record "$OUT/record.csv" --preview "$OUT" --preview-every 1 --smoothing off

wait "$RECV" || { echo "demo: the receiver got nothing:"; cat "$OUT/receive.log"; exit 1; }
echo "== myoface receive (127.0.0.1:$PORT) got:"
cat "$OUT/receive.log"
echo "== outputs in $OUT/:"
ls -l "$OUT"
