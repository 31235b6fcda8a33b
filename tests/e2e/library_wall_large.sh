#!/usr/bin/env bash
# e2e.library_wall_large: a CAVE wall larger than the master's frame. library.js (--set probe=1:
# frame 2 the character drawn, 3 only its shadow and reflection, 4 hidden) streamed from a
# 128 x 128 master frame to the front wall of configs/demo-4wall.json, mono, at 256 x 256, the
# head fixed at the world origin (0.2, 1.6, 0.3) looking along -z, against two direct renders of
# that wall (glcave-host --wall-view CONFIG:front:centre, no shim, no slave):
#   big:   at the wall's own size, 256 x 256: what the wall should show;
#   small: at the master's size, 128 x 128, scaled 2x (nearest): what a wall shows whose every
#          screen-sized pass (the VLF's G-buffer, the receivers' copy of the frame, the mirror's
#          images) has the master's size, as it did before the slave allocated them at the
#          wall's size (GLCAVE_SCALE_OFFSCREEN=0 still does; docs/cave-config.md "Offscreen
#          passes at the wall's resolution").
# Metric per frame: the pixels whose largest channel differs by more than 8 levels (of 255).
# What is measured: the wall against big and against small, and small against big (the error
# of master-sized passes). Checks (the stated tolerances; measured: the wall equals big, 0
# pixels off, largest difference 0, in every frame; small is off from big in 5.85-6.13 %):
#   1. the slave allocated screen-sized images at the wall's size (its summary's
#      offscreen_scaled is not 0);
#   2. against big, at most 0.5 % of the pixels are off in every frame, the median difference
#      is 0, and the wall is off in at most a tenth as many pixels as small scaled is (the
#      passes at the master's size: 5.5-6.1 % off, which fails both);
#   3. the character's own pixels (big's frame 2 against 3, more than 500): the wall is off
#      from big in at most 0.75 x as many as small scaled (measured 0 against 312);
#   4. the shadow's and the reflection's pixels (big's frame 3 against 4, > 2 levels, more
#      than 500): the wall is off from big in at most a quarter as many as small scaled
#      (measured 0 against 369; with the passes at the master's size 333).
# Usage: library_wall_large.sh GLCAVE GLCAVE_HOST PLUGIN_DIR SCENES_DIR CONFIG_TEMPLATE
set -euo pipefail
glcave=$1
host=$2
plugins=$3
scenes=$4
template=$5
here=$(dirname "$0")
source "$here/lib.sh"
start_xvfb
"$here/front_wall_config.py" "$template" "$(run_group 76)" "$(run_port 47650)" >"$work/wall.json"
common=(--plugin-path "$plugins" --set dir="$scenes" --set probe=1 --set eye=0.7,1.6,1.3
        --set target=0.7,1.6,-1.5)
"$glcave" run --config "$work/wall.json" --frames 4 --dump "$work/run" -- "$host" \
  "$scenes/library.js" --frames 4 --size 128x128 "${common[@]}" --set out="$work/library.vlf" \
  >"$work/run.log" 2>&1 || { cat "$work/run.log"; fail "glcave run failed"; }
grep -q "swap lock over 4 frames" "$work/run.log" || { cat "$work/run.log"; fail "the wall did not swap every frame"; }
scaled=$(grep -o "offscreen_scaled=[0-9]*" "$work/run/front.txt" | cut -d= -f2)
echo "the slave allocated ${scaled:-no} screen-sized offscreen images at the wall's size"
[ "${scaled:-0}" -gt 0 ] || fail "the slave allocated no screen-sized image at the wall's size"
reference() {  # NAME SIZE
  "$host" "$scenes/library.js" --headless --frames 4 --size "$2" "${common[@]}" \
    --set vlf="$work/library.vlf" --wall-view "$work/wall.json:front:centre" --dump "$work/$1" \
    >"$work/$1.log" 2>&1 || { cat "$work/$1.log"; return 1; }
}
reference big 256x256 & p1=$!
reference small 128x128 & p2=$!
wait "$p1" || fail "the 256 x 256 reference failed"
wait "$p2" || fail "the 128 x 128 reference failed"
python3 - "$here" "$work" <<'PY' || fail "the large wall is off by more than the stated tolerances (above)"
import sys
sys.path.insert(0, sys.argv[1])
import library_scene as L
work = sys.argv[2]
def png(d, f):
    return L.read_png(f"{work}/{d}/frame_{f:06d}.png")
def up2(img):
    return [[p for p in row for _ in (0, 1)] for row in img for _ in (0, 1)]
def d(p, q):
    return max(abs(p[0] - q[0]), abs(p[1] - q[1]), abs(p[2] - q[2]))
def diffs(a, b):
    return [d(p, q) for ra, rb in zip(a, b) for p, q in zip(ra, rb)]
bad = []
n = 256 * 256
for f in (2, 3, 4):
    wall, big, small = png("run/front", f), png("big", f), up2(png("small", f))
    assert len(wall) == 256 and len(wall[0]) == 256 and len(big[0]) == 256, "sizes"
    wb, ws, sb = diffs(wall, big), diffs(wall, small), diffs(small, big)
    med = sorted(wb)[n // 2]
    off_b, off_s, off_sb = (sum(x > 8 for x in v) for v in (wb, ws, sb))
    print(f"frame {f}: wall against big {off_b} px off by > 8 ({100 * off_b / n:.2f} %, median "
          f"{med}, max {max(wb)}); against small x2 {off_s} ({100 * off_s / n:.2f} %); small x2 "
          f"against big {off_sb} ({100 * off_sb / n:.2f} %)")
    if off_b > 0.005 * n or med > 0 or off_b > 0.1 * off_sb:
        bad.append(f"frame {f}: against the wall-sized render, {off_b} pixels off, median {med} "
                   f"(the master-sized render scaled: {off_sb})")
# The character's own pixels (big, frame 2 against 3).
b2, b3, w2, s2 = png("big", 2), png("big", 3), png("run/front", 2), up2(png("small", 2))
own = [(y, x) for y in range(256) for x in range(256) if d(b2[y][x], b3[y][x]) > 8]
ow = sum(d(w2[y][x], b2[y][x]) > 8 for y, x in own)
osm = sum(d(s2[y][x], b2[y][x]) > 8 for y, x in own)
print(f"the character's {len(own)} own pixels: wall off from big in {ow}, small x2 in {osm}")
if len(own) < 500:
    bad.append(f"the character covers only {len(own)} pixels of the big reference")
elif ow > 0.75 * osm:
    bad.append(f"on the character the wall ({ow} off) is not drawn at its size (small x2: {osm})")
# The shadow's and the reflection's pixels (big, frame 3 against 4): the receivers' copy of the
# frame and the mirror's images at the wall's size.
b4, w3, s3 = png("big", 4), png("run/front", 3), up2(png("small", 3))
dyn = [(y, x) for y in range(256) for x in range(256) if d(b3[y][x], b4[y][x]) > 2]
dw = sum(d(w3[y][x], b3[y][x]) > 8 for y, x in dyn)
ds = sum(d(s3[y][x], b3[y][x]) > 8 for y, x in dyn)
print(f"the shadow's and reflection's {len(dyn)} pixels (> 2 levels): wall off from big by > 8 in "
      f"{dw}, small x2 in {ds}")
if len(dyn) < 500:
    bad.append(f"the shadow and reflection change only {len(dyn)} pixels of the big reference")
elif dw > 0.25 * ds:
    bad.append(f"on the shadow and reflection the wall ({dw} off) is not drawn at its size "
               f"(small x2: {ds})")
for b in bad:
    print("FAIL:", b)
sys.exit(1 if bad else 0)
PY
echo "library_wall_large: a 256 x 256 wall from a 128 x 128 master renders its offscreen passes at its own size"
