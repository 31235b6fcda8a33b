#!/usr/bin/env bash
# The library scene (scripts/scenes/library.js: VLF, character, soft shadows, mirror, falling
# books) on the 4 walls of configs/demo-4wall.json in side-by-side stereo, the head walking a
# recorded path through the CAVE (a tracker log written here: an arc around the centre at
# 1.6 m, the head turning to look along it, 40 s: the run at 120 frames), the character's arms on the scene's
# recorded hand paths. Prints:
#   - the master's per-pass times (vlf, update, irradiance, shadow, reflection, total; the
#     scene's vlf.timings: median and max/median);
#   - each wall's eye passes timed to glFinish (glcave run --pass-times: median, max);
#   - each wall's frame interval from its swap log: median and max/median over the path
#     (the first 3 frames, the bake and warm-up, left out).
# A benchmark, not a test: run by hand, numbers into docs/vlf-dynamic.md.
# Usage: tests/bench/library_cave_bench.sh [BUILD (build)] [FRAMES (120)] [WALL WxH (256x128)]
set -euo pipefail
build=${1:-build}
frames=${2:-120}
res=${3:-256x128}
work=$(mktemp -d)
trap 'kill $xvfb 2>/dev/null || true; rm -rf "$work"' EXIT
n=$((RANDOM % 200 + 300))
Xvfb ":$n" -screen 0 1280x1024x24 -nolisten tcp >/dev/null 2>&1 &
xvfb=$!
sleep 1
python3 - configs/demo-4wall.json "$work" "$res" >"$work/cave.json" <<'PY'
import json, math, re, sys
c = json.loads(re.sub(r"^\s*//.*$", "", open(sys.argv[1]).read(), flags=re.M))
work, (w, h) = sys.argv[2], map(int, sys.argv[3].split("x"))
c["net"]["port"] = 44680
# The head: an arc of radius 0.5 m around (0.2, 1.6, 0.3) over 40 s, looking along it.
with open(work + "/head.csv", "w") as f:
    f.write("t,x,y,z,qw,qx,qy,qz\n")
    for k in range(401):
        t = k * 0.1
        a = -1.2 + 2.4 * t / 40.0
        x, z = 0.2 + 0.5 * math.sin(a), 0.3 + 0.5 * (math.cos(a) - 1)
        yaw = a * 0.5  # turning with the walk, half as fast
        f.write("%.2f,%.4f,1.6,%.4f,%.6f,0,%.6f,0\n" % (t, x, z, math.cos(yaw / 2), math.sin(yaw / 2)))
c["tracker"] = {"source": "log", "file": work + "/head.csv", "quaternion_order": "wxyz"}
c["world"] = {"origin": [0.2, 1.6, 0.3], "scale": 1}
for wall in c["walls"]:
    wall["stereo"], wall["resolution"] = "side-by-side", [w, h]
print(json.dumps(c, indent=1))
PY
DISPLAY=":$n" "$build/tools/glcave" run --config "$work/cave.json" --frames "$frames" \
  --pass-times --dump "$work/run" -- "$build/scripts/glcave-host" scripts/scenes/library.js \
  --frames "$frames" --size 320x240 --plugin-path "$build/tests/plugins" --set dir=scripts/scenes \
  --set out="$work/library.vlf" --set report=$((frames - 2)) --set eye=0.7,1.6,1.3 \
  --set target=0.7,1.6,-1.5 >"$work/run.log" 2>&1 || { tail -20 "$work/run.log"; exit 1; }
grep -E "library: per-pass|^  wall|swap lock|streamed" "$work/run.log" | sed 's/^/  /'
python3 - "$work/run" <<'PY'
import glob, os, statistics, sys
for f in sorted(glob.glob(sys.argv[1] + "/swap-*.log")):
    rows = [l.split() for l in open(f) if len(l.split()) == 2]
    t = [int(r[1]) for r in rows][3:]
    d = [(b - a) / 1000.0 for a, b in zip(t, t[1:])]
    if len(d) < 2:
        continue
    m = statistics.median(d)
    print("  %-14s frame interval over the path: median %.1f ms, max %.1f ms, max/median %.2f (%d frames)"
          % (os.path.basename(f)[5:-4], m, max(d), max(d) / m, len(d)))
PY
