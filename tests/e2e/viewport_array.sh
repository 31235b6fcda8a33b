#!/usr/bin/env bash
# e2e.viewport_array: viewport arrays and per-index scissor tests on walls of another size than
# the master's frame (issue 8; slave/wall_view.h). tests/apps/viewport_array draws squares
# through a geometry shader into viewports 0-3 set by glViewportIndexedf(v) and
# glViewportArrayv, cut by scissors set by glScissorIndexed(v) and glScissorArrayv and tests
# turned on and off per index (glEnablei / glDisablei), into a window-sized framebuffer object
# (a screen-sized image) and onto the window. `glcave run` streams its 128 x 128 frames to two
# walls of configs/demo-4wall.json, the head fixed: front, side-by-side at 512 x 256 (each eye
# 256 x 256, the right one at x 256), and left, mono at 256 x 256. The program's own render at
# 256 x 256 (under the shim, not streamed, GLCAVE_DUMP_MASTER) is what each eye and the mono
# wall must show: every index's viewport and scissor mapped by 2 (on the window into the eye's
# part, on the framebuffer object allocated at the eye's size from (0, 0)), each index's
# scissor test the program's (on the side-by-side window also inside the eye's half). The
# walls must equal it exactly (largest RGB difference 0) in every frame. The test also fails
# when a vector form was not streamed (the master's "not streamed" line). e2e.viewport_array
# runs the GLX / desktop GL 4.1 build, e2e.viewport_array_gles the EGL / GLES 3.2 one (the
# calls by their OES_viewport_array names, glEnableiOES / glDisableiOES).
# Usage: viewport_array.sh GLCAVE SHIM VIEWPORT_ARRAY[_GLES] CONFIG_TEMPLATE
set -euo pipefail
glcave=$1
shim=$2
app=$3
template=$4
here=$(dirname "$0")
source "$here/lib.sh"
start_xvfb
python3 - "$template" "$(run_group 79)" "$(run_port 47880)" >"$work/walls.json" <<'PY'
import json, re, sys
c = json.loads(re.sub(r"^\s*//.*$", "", open(sys.argv[1]).read(), flags=re.M))
c["net"]["group"], c["net"]["port"] = sys.argv[2], int(sys.argv[3])
walls = {w["name"]: w for w in c["walls"]}
walls["front"].update(resolution=[512, 256], stereo="side-by-side")
walls["left"].update(resolution=[256, 256], stereo="mono")
c["walls"] = [walls["front"], walls["left"]]
c["nodes"] = [{"name": "front-node", "walls": ["front"]}, {"name": "left-node", "walls": ["left"]}]
c["tracker"] = {"source": "fixed", "position": [0, 1.6, 0]}
json.dump(c, sys.stdout, indent=1)
PY
frames=6
"$glcave" run --config "$work/walls.json" --frames "$frames" --dump "$work/run" -- \
  "$app" 128 "$frames" 20 >"$work/run.log" 2>&1 || { cat "$work/run.log"; fail "glcave run failed"; }
if grep -q "not streamed" "$work/run.log"; then
  grep "not streamed" "$work/run.log"
  fail "the master did not stream every call"
fi
scaled=$(grep -ho "offscreen_scaled=[0-9]*" "$work/run/front.txt" | cut -d= -f2)
[ "${scaled:-0}" -gt 0 ] || fail "the front wall allocated no screen-sized image at its size"
mkdir -p "$work/ref"
GLCAVE_DUMP_MASTER="$work/ref" LD_PRELOAD="$shim" timeout 60 "$app" 256 "$frames" 0 \
  >"$work/ref.log" 2>&1 || { cat "$work/ref.log"; fail "the 256 x 256 reference failed"; }
python3 - "$here" "$work" "$frames" <<'PY' || fail "a wall differs from the 256 x 256 render (above)"
import os, sys
sys.path.insert(0, sys.argv[1])
import library_scene as L
work, frames = sys.argv[2], int(sys.argv[3])
def crop(img, x0):
    return [row[x0:x0 + 256] for row in img]
def off(a, b):
    d = [max(abs(p[0] - q[0]), abs(p[1] - q[1]), abs(p[2] - q[2]))
         for ra, rb in zip(a, b) for p, q in zip(ra, rb)]
    return sum(x > 0 for x in d), max(d)
bad, worst = [], {}
for f in range(1, frames + 1):
    name = f"frame_{f:06d}.png"
    paths = [f"{work}/ref/{name}", f"{work}/run/front/{name}", f"{work}/run/left/{name}"]
    missing = [p for p in paths if not os.path.exists(p)]
    if missing:
        bad.append(f"no {', '.join(missing)}")
        continue
    ref, front, left = (L.read_png(p) for p in paths)
    assert len(ref) == 256 and len(ref[0]) == 256, "the reference is not 256 x 256"
    assert len(front) == 256 and len(front[0]) == 512, "the front wall is not 512 x 256"
    assert len(left) == 256 and len(left[0]) == 256, "the left wall is not 256 x 256"
    for what, img in (("front left eye", crop(front, 0)), ("front right eye", crop(front, 256)),
                      ("left (mono)", left)):
        n, mx = off(img, ref)
        worst[what] = max(worst.get(what, (0, 0)), (n, mx))
        if n:
            bad.append(f"frame {f}, {what}: {n} pixels differ (largest {mx})")
colours = len({p[:3] for row in L.read_png(f"{work}/ref/frame_000001.png") for p in row})
print(f"reference: {colours} colours; against it over {frames} frames: " +
      ", ".join(f"{k} {n} px off (max {mx})" for k, (n, mx) in worst.items()))
if colours < 8:
    bad.append(f"the reference has {colours} colours: the program drew too little")
for b in bad[:8]:
    print("FAIL:", b)
sys.exit(1 if bad else 0)
PY
echo "viewport_array: indexed viewports and scissors on 512 x 256 side-by-side and 256 x 256 walls equal the 256 x 256 render"
