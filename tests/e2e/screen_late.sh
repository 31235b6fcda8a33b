#!/usr/bin/env bash
# e2e.screen_late: the resampled contents of a late wall's screen-sized image (issue 8/9).
# tests/apps/screen_once draws a pattern into a 128 x 128 texture (its window's size, allocated
# without pixels) in frame 0 only and shows it on the window in every frame. `glcave run`
# streams it to the front wall of configs/demo-4wall.json at 256 x 256, mono, the head fixed:
# that wall allocates the texture at 256 x 256 and draws the pattern into it at its own
# resolution. A second slave of the front wall ("late", in no barrier) starts once the early
# wall has dumped frame 8: the texture is never drawn into again, so all it has of the pattern
# is the master's 128 x 128 read-back in the state journal, which it resamples (bilinear) onto
# its 256 x 256 image (WallView::uploadResampled). Its frames must match the early wall's
# frames of the same numbers but at the pattern's edges, where the bilinear resampling blends
# two master pixels over two wall pixels (25 % / 75 %) that the early wall drew sharp: every
# pixel off by more than 8 levels (of 255) lies within 2 pixels of an edge of the early
# wall's image (a pixel there differs from it by more than 8), at most MAX_OFF (default 3200
# of 65536) are, and the median difference is 0. Also checked: the late slave joined late and
# resampled the journal's pixels (offscreen_restored > 0), and the test rejects a late wall
# that lost the image: black frames (what the undefined image shows on Mesa) against the
# early ones fail both bounds.
# Usage: screen_late.sh GLCAVE GLCAVE_SLAVE SCREEN_ONCE CONFIG_TEMPLATE [MAX_OFF (3200)]
set -euo pipefail
glcave=$1
slave=$2
app=$3
template=$4
max_off=${5:-3200}
here=$(dirname "$0")
source "$here/lib.sh"
start_xvfb
python3 - "$template" "$(run_group 78)" "$(run_port 47870)" >"$work/wall.json" <<'PY'
import json, re, sys
c = json.loads(re.sub(r"^\s*//.*$", "", open(sys.argv[1]).read(), flags=re.M))
c["net"]["group"], c["net"]["port"] = sys.argv[2], int(sys.argv[3])
c["walls"] = [w for w in c["walls"] if w["name"] == "front"]
c["walls"][0]["resolution"] = [256, 256]
c["walls"][0]["stereo"] = "mono"
c["nodes"] = [{"name": "front-node", "walls": ["front"]}]
c["tracker"] = {"source": "fixed", "position": [0, 1.6, 0]}
json.dump(c, sys.stdout, indent=1)
PY
frames=60
late_wall_run 10000 "$app" "$frames" 40
[ "${restored:-0}" -gt 0 ] || fail "the late slave resampled no read-back onto a wall-sized image"
python3 - "$here" "$work" "$max_off" <<'PY' || fail "the late wall's frames differ from the early wall's by more than the tolerance (above)"
import os, re, sys
sys.path.insert(0, sys.argv[1])
import library_scene as L
work, max_off = sys.argv[2], int(sys.argv[3])
n = 256 * 256
def diffs(a, b):
    return [max(abs(p[0] - q[0]), abs(p[1] - q[1]), abs(p[2] - q[2]))
            for ra, rb in zip(a, b) for p, q in zip(ra, rb)]
def d1(p, q):
    return max(abs(p[0] - q[0]), abs(p[1] - q[1]), abs(p[2] - q[2]))
def away_from_edges(a, d):
    """Pixels off by > 8 (d: diffs against a) with no pixel of a within 2 px differing > 8."""
    out = 0
    for i, x in enumerate(d):
        if x <= 8:
            continue
        y0, x0 = divmod(i, 256)
        if not any(d1(a[y0][x0], a[y][x]) > 8 for y in range(max(0, y0 - 2), min(256, y0 + 3))
                   for x in range(max(0, x0 - 2), min(256, x0 + 3))):
            out += 1
    return out
def judge(a, b):
    d = diffs(a, b)
    return sum(x > 8 for x in d), sorted(d)[n // 2], max(d), away_from_edges(a, d)
late = sorted(int(m.group(1)) for f in os.listdir(f"{work}/late")
              if (m := re.fullmatch(r"frame_(\d+)\.png", f)))
bad = []
if len(late) < 4:
    bad.append(f"the late wall dumped {len(late)} frames (fewer than 4)")
elif late[0] <= 8:
    bad.append(f"the late wall's first frame is {late[0]}: it did not join late")
worst, black_off = None, None
for f in late:
    early_path = f"{work}/run/front/frame_{f:06d}.png"
    if not os.path.exists(early_path):
        bad.append(f"the early wall has no frame {f}")
        continue
    a, b = L.read_png(early_path), L.read_png(f"{work}/late/frame_{f:06d}.png")
    assert len(a) == 256 and len(a[0]) == 256 and len(b) == 256 and len(b[0]) == 256, "sizes"
    off, med, mx, away = judge(a, b)
    if worst is None or off > worst[1]:
        worst = (f, off, med, mx, away)
    if off > max_off or med > 0 or away > 0:
        bad.append(f"frame {f}: {off} pixels off by > 8 ({away} away from the edges), median {med}")
    if black_off is None:
        black_off = judge(a, [[(0, 0, 0)] * 256 for _ in range(256)])
if worst:
    f, off, med, mx, away = worst
    print(f"late against early, frames {late[0]}-{late[-1]}: at most {off} px off by > 8 "
          f"({100 * off / n:.2f} %, frame {f}, median {med}, max {mx}), {away} of them away from "
          f"the early image's edges; bound {max_off}, 0 away")
if black_off is not None:
    off, med, mx, away = black_off
    print(f"black (a lost image) against early: {off} px off by > 8, {away} away from the edges")
    if off <= max_off or away == 0:
        bad.append(f"the bounds would not reject a lost image ({off} px off, {away} away)")
for b in bad[:8]:
    print("FAIL:", b)
sys.exit(1 if bad else 0)
PY
echo "screen_late: a 256 x 256 wall joining a 128 x 128 master late shows the resampled image"
