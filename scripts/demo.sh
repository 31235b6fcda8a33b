#!/usr/bin/env bash
# The glcave demo: a local 4-wall CAVE (front, left, right, floor) on loopback multicast.
#
#  1. glxgears, unmodified, runs under the shim on a private Xvfb; its GL calls stream (NOGLP
#     over FDP multicast) to four headless slaves, one per wall of configs/demo-4wall.json.
#     Each wall replays the frames with its own head-tracked off-axis projection while the
#     head walks a circle. Every wall's frames go to out/<wall>/, the unfolded CAVE picture of
#     the last frame to out/cave.png.
#  2. The project's best scene: glcave-host runs scripts/scenes/vlf_cornell.js, the Cornell box
#     with global illumination from the Virtual Light Field (baked in about a second, drawn by
#     the VLF plugin with GL 3.3) under the shim; it tells the walls its camera
#     (glcaveCameraMatrices), so the box surrounds the tracked head across the four walls, in
#     side-by-side stereo. Frames to out/cornell/<wall>/, the unfolded picture to
#     out/cornell/cave.png.
#  3. The library (scripts/scenes/library.js): a VLF-lit room of bookshelves with a large
#     mirror, a walking character lit by the VLF's irradiance volume, casting soft shadows and
#     reflected in the mirror, books falling off a shelf (Bullet); on the 4 walls, mono, the
#     room placed around the tracked head (the character walks from the front wall onto the
#     floor wall).
#     Frames to out/library/<wall>/, the unfolded picture to out/library/cave.png.
#  4. The swap barrier at scale: a master and four walls exchange 600 frames of synthetic GL
#     commands and swap together; frame, bandwidth and sync figures are printed.
#
# Usage: scripts/demo.sh [--frames N] [--codec none|lz4|zlib:N|zstd:N]
set -euo pipefail
cd "$(dirname "$0")/.."

frames=120
codec=lz4
while [ $# -gt 0 ]; do
  case "$1" in
    --frames) frames=$2; shift 2 ;;
    --codec) codec=$2; shift 2 ;;
    -h|--help) sed -n '2,22p' "$0"; exit 0 ;;
    *) echo "demo.sh: unknown option '$1' (try --help)" >&2; exit 2 ;;
  esac
done

scripts/setup.sh --no-asan --no-fuzz

out=out
rm -rf "$out"
mkdir -p "$out"
pids=()
xvfb=
trap 'for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; [ -n "$xvfb" ] && kill "$xvfb" 2>/dev/null || true' EXIT
kv() { tr ' ' '\n' <"$1" | sed -n "s/^$2=//p" | head -1; }

# ---- 1. glxgears on the CAVE ------------------------------------------------------------
n=$((150 + $$ % 300))
while [ -e "/tmp/.X$n-lock" ]; do n=$((n + 1)); done
Xvfb ":$n" -nolisten tcp -screen 0 640x480x24 >"$out/xvfb.log" 2>&1 &
xvfb=$!
for _ in $(seq 100); do [ -S "/tmp/.X11-unix/X$n" ] && break; sleep 0.1; done
echo "glcave demo 1/4: glxgears on the 4-wall CAVE of configs/demo-4wall.json ($frames frames, head walking a circle)"
DISPLAY=":$n" GLCAVE_CODEC="$codec" build/tools/glcave run --config configs/demo-4wall.json \
  --frames "$frames" --dump "$out" -- glxgears 2>&1 | grep -E "^glcave|^  wall" | sed 's/^/  /'

# ---- 2. the Cornell box of glcave-host on the CAVE, side-by-side stereo -------------------
echo
echo "glcave demo 2/4: the VLF Cornell box (glcave-host scripts/scenes/vlf_cornell.js) on the same 4 walls, side-by-side stereo, head walking a circle"
python3 - configs/demo-4wall.json >"$out/cornell.json" <<'PY'
import json, re, sys
c = json.loads(re.sub(r"^\s*//.*$", "", open(sys.argv[1]).read(), flags=re.M))
c["net"]["port"] = c["net"]["port"] + 2
c["world"] = {"origin": [0, 1.0, 2.5], "scale": 1}  # the box around the CAVE, 1 unit a metre
for w in c["walls"]:
    w["stereo"], w["resolution"] = "side-by-side", [512, 256]
print(json.dumps(c, indent=1))
PY
DISPLAY=":$n" GLCAVE_CODEC="$codec" build/tools/glcave run --config "$out/cornell.json" \
  --frames 60 --dump "$out/cornell" -- build/scripts/glcave-host scripts/scenes/vlf_cornell.js \
  --set out="$out/vlf_cornell.vlf" --frames 60 --size 320x240 2>&1 |
  grep -E "^glcave|^  wall|VLF Cornell" | sed 's/^/  /'

# ---- 3. the library: dynamic character, shadows, mirror, falling books -------------------
echo
echo "glcave demo 3/4: the library (glcave-host scripts/scenes/library.js) on the 4 walls (mono)"
python3 - configs/demo-4wall.json >"$out/library.json" <<'PY'
import json, re, sys
c = json.loads(re.sub(r"^\s*//.*$", "", open(sys.argv[1]).read(), flags=re.M))
c["net"]["port"] = c["net"]["port"] + 4
c["tracker"] = {"source": "fixed", "position": [0.2, 1.6, 0.3]}
# The program's camera (eye 0.7, 1.6, 1.3 in the room) at the tracked head: the room upright
# around the viewer, 1 unit a metre (docs/cave-config.md, world.origin).
c["world"] = {"origin": [0.2, 1.6, 0.3], "scale": 1}
for w in c["walls"]:
    w["resolution"] = [256, 256]
print(json.dumps(c, indent=1))
PY
DISPLAY=":$n" GLCAVE_CODEC="$codec" build/tools/glcave run --config "$out/library.json" \
  --frames 24 --dump "$out/library" -- build/scripts/glcave-host scripts/scenes/library.js \
  --frames 24 --size 320x240 --plugin-path build/tests/plugins --set dir=scripts/scenes \
  --set out="$out/library.vlf" --set report=20 --set eye=0.7,1.6,1.3 --set target=0.7,1.6,-1.5 2>&1 |
  grep -E "^glcave|^  wall|per-pass|library" | sed 's/^/  /'
kill "$xvfb" 2>/dev/null || true
xvfb=

# ---- 3. the swap barrier with four walls --------------------------------------------------
tool=build/tools/glcave-stream
walls=(front left right floor)
net=(--group 239.255.60.1 --port 44600 --interface 127.0.0.1)
sync=$out/sync
mkdir -p "$sync"
echo
echo "glcave demo 4/4: master + ${#walls[*]} walls swap-locked over FDP, 600 frames of synthetic GL commands, codec $codec"
for w in "${walls[@]}"; do
  timeout 300 "$tool" wall "${net[@]}" --name "$w" --nodes master,front,left,right,floor \
    --swap-log "$sync/swap-$w.log" >"$sync/$w.txt" 2>"$sync/$w.log" &
  pids+=($!)
done
timeout 300 "$tool" master "${net[@]}" --walls front,left,right,floor --frames 600 \
  --codec "$codec" --swap-log "$sync/swap-master.log" >"$sync/master.txt" 2>"$sync/master.log"
for p in "${pids[@]}"; do wait "$p"; done
pids=()
"$tool" spread "$sync"/swap-*.log >"$sync/spread.txt"

m=$sync/master.txt
echo "  frames:    $(kv $m frames) in $(kv $m seconds) s = $(kv $m fps) frames/s, $(kv $m commands) GL commands"
echo "  bandwidth: $(kv $m raw_MB) MB of commands -> $(kv $m compressed_MB) MB with $(kv $m codec) (ratio $(kv $m ratio));"
echo "             $(kv $m wire_MB) MB on the wire, $(kv $m wire_MBps) MB/s, one multicast copy for all walls; $(kv $m retransmits) repairs"
s=$sync/spread.txt
echo "  sync:      swap-time spread across the 5 nodes: median $(kv $s median_ms) ms, p99 $(kv $s p99_ms) ms, max $(kv $s max_ms) ms"
echo "             barrier wait at the master: median $(kv $m barrier_wait_ms_p50) ms, p99 $(kv $m barrier_wait_ms_p99) ms"
echo
echo "written: $out/cave.png (glxgears, unfolded CAVE), $out/<wall>/frame_*.png (each wall),"
echo "         $out/cornell/cave.png and $out/cornell/<wall>/ (the VLF Cornell box, side-by-side stereo),"
echo "         $out/library/cave.png and $out/library/<wall>/ (the library), $out/sync/ (swap logs)"
