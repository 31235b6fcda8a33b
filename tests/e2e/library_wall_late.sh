#!/usr/bin/env bash
# e2e.library_wall_late: a wall larger than the master's frame that joins the running session
# late (issue 8/9). As e2e.library_wall_large: library.js (--set probe=1: from frame 2 on time
# stands still; frames 4 and later show the library with the character hidden, its VLF, shadow
# and mirror passes drawn every frame) streamed from a 128 x 128 master frame through `glcave
# run` to the front wall of configs/demo-4wall.json, mono, 256 x 256, the head fixed. A second
# slave of the front wall ("late", in no barrier) starts once the early wall has dumped frame 8:
# it joins through the master's state journal, whose render targets (the screen-sized images)
# come with the master's read-back pixels at 128 x 128. The slave must still allocate them at
# the wall's size (docs/cave-config.md "Offscreen passes at the wall's resolution", late join),
# so its frames must be as close to the wall-sized direct render ("big", glcave-host
# --wall-view at 256 x 256, frame 4) as the early wall's are, by library_wall_large's wall-vs-big
# tolerance: in every frame of the late wall from the one it joined at, at most 0.5 % of the
# pixels off by more than 8 levels (of 255), the median difference 0, and at most a tenth as
# many pixels off as the master-sized render scaled 2x ("small") is. Also checked: the late
# slave joined late, allocated screen-sized images at the wall's size and resampled the
# journal's pixels into them (its summary's offscreen_scaled and offscreen_restored), and
# dumped at least 4 frames; the early wall meets the same tolerance on the same frames.
# Usage: library_wall_late.sh GLCAVE GLCAVE_SLAVE GLCAVE_HOST PLUGIN_DIR SCENES_DIR
#        CONFIG_TEMPLATE [FRAMES (40)]
set -euo pipefail
glcave=$1
slave=$2
host=$3
plugins=$4
scenes=$5
template=$6
frames=${7:-40}
here=$(dirname "$0")
source "$here/lib.sh"
start_xvfb
"$here/front_wall_config.py" "$template" "$(run_group 77)" "$(run_port 47660)" >"$work/wall.json"
common=(--plugin-path "$plugins" --set dir="$scenes" --set probe=1 --set eye=0.7,1.6,1.3
        --set target=0.7,1.6,-1.5)
late_wall_run 20000 "$host" "$scenes/library.js" --frames "$frames" --size 128x128 "${common[@]}" \
  --set out="$work/library.vlf"
[ "${scaled:-0}" -gt 0 ] || fail "the late slave allocated no screen-sized image at the wall's size"
reference() {  # NAME SIZE
  "$host" "$scenes/library.js" --headless --frames 4 --size "$2" "${common[@]}" \
    --set vlf="$work/library.vlf" --wall-view "$work/wall.json:front:centre" --dump "$work/$1" \
    >"$work/$1.log" 2>&1 || { cat "$work/$1.log"; return 1; }
}
reference big 256x256 & p1=$!
reference small 128x128 & p2=$!
wait "$p1" || fail "the 256 x 256 reference failed"
wait "$p2" || fail "the 128 x 128 reference failed"
python3 - "$here" "$work" <<'PY' || fail "the late wall is off by more than the stated tolerances (above)"
import os, re, sys
sys.path.insert(0, sys.argv[1])
import library_scene as L
work = sys.argv[2]
n = 256 * 256
def png(path):
    return L.read_png(path)
def up2(img):
    return [[p for p in row for _ in (0, 1)] for row in img for _ in (0, 1)]
def diffs(a, b):
    return [max(abs(p[0] - q[0]), abs(p[1] - q[1]), abs(p[2] - q[2]))
            for ra, rb in zip(a, b) for p, q in zip(ra, rb)]
big, small = png(f"{work}/big/frame_000004.png"), up2(png(f"{work}/small/frame_000004.png"))
off_sb = sum(x > 8 for x in diffs(small, big))
print(f"small x2 against big (frame 4): {off_sb} px off by > 8 ({100 * off_sb / n:.2f} %)")
late = sorted(int(m.group(1)) for f in os.listdir(f"{work}/late")
              if (m := re.fullmatch(r"frame_(\d+)\.png", f)))
bad = []
if len(late) < 4:
    bad.append(f"the late wall dumped {len(late)} frames (fewer than 4)")
elif late[0] <= 4:
    bad.append(f"the late wall's first frame is {late[0]}: it did not join late")
for who in ("late", "run/front"):
    worst = None
    for f in late:
        img = png(f"{work}/{who}/frame_{f:06d}.png")
        assert len(img) == 256 and len(img[0]) == 256, "sizes"
        wb = diffs(img, big)
        off, med = sum(x > 8 for x in wb), sorted(wb)[n // 2]
        if worst is None or off > worst[1]:
            worst = (f, off, med, max(wb))
        if off > 0.005 * n or med > 0 or off > 0.1 * off_sb:
            bad.append(f"{who} frame {f}: against the wall-sized render, {off} pixels off, median "
                       f"{med} (the master-sized render scaled: {off_sb})")
    f, off, med, mx = worst
    print(f"{who}: frames {late[0]}-{late[-1]} against big's frame 4: at most {off} px off by > 8 "
          f"({100 * off / n:.2f} %, frame {f}, median {med}, max {mx})")
for b in bad[:8]:
    print("FAIL:", b)
sys.exit(1 if bad else 0)
PY
echo "library_wall_late: a 256 x 256 wall joining a 128 x 128 master late renders its offscreen passes at its own size"
