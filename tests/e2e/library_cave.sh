#!/usr/bin/env bash
# e2e.library_cave: scripts/scenes/library.js through `glcave run` (the VLF, the character, the
# books, their shadows and mirror images streamed to the slaves), with --set probe=1: frame 2
# shows the character drawn, 3 only its shadow and reflection, 4 hidden. (Time stands still
# from frame 1 on, and frame 1 steps by the host's fixed first dt, so every run shows the same
# state; the books stay on their shelf.)
#
# Walls: the 4-wall cube (configs/demo-4wall.json) in side-by-side stereo at 256 x 128, and a
# reference wall "ref", side-by-side at 640 x 240 (2 x the master's 160 x 120 per eye), 1 m in
# front of the head, so that each eye's off-axis frustum is a desktop camera's (55 degrees, 4:3).
# The eye separation is 0 and the head is 0.3 m to the right of the program's camera
# (world.origin, docs/cave-config.md): each eye of "ref" must show what the desktop renderer
# draws from the scene's camera moved 0.3 m to its right (glcave-host --headless, the same
# .vlf), at the eye's 320 x 240 (the slave draws the screen-sized passes at the wall's size too,
# docs/cave-config.md "Offscreen passes at the wall's resolution"). That checks every pass the slaves reproject, at another viewport size, in the
# right eye at another viewport origin, and from another eye than the master's: the VLF (its
# mirror's view-dependent radiance), the character, its soft shadow, its reflection.
# Checks: the run exits 0 (the host ends inside eglSwapBuffers there, where the plugins' exit-time
# GL deletes once crashed it), every node swapped every frame, the cube's walls show different
# views, both eyes of every wall are the same image (separation 0), the upper half of the front,
# left and right walls is not black (the room's walls and ceiling are there), the character is on
# the front wall and its shadow lies at its feet there, and "ref" matches the desktop (above).
# Usage: library_cave.sh GLCAVE GLCAVE_HOST PLUGIN_DIR SCENES_DIR CONFIG_TEMPLATE
set -euo pipefail
glcave=$1
host=$2
plugins=$3
scenes=$4
template=$5
here=$(dirname "$0")
source "$here/lib.sh"
start_xvfb
python3 - "$template" "$(run_group 85)" "$(run_port 48500)" "$work/camera" >"$work/cave.json" <<'PY'
import json, math, re, sys
c = json.loads(re.sub(r"^\s*//.*$", "", open(sys.argv[1]).read(), flags=re.M))
c["net"]["group"], c["net"]["port"] = sys.argv[2], int(sys.argv[3])
head, shift = [0.2, 1.6, 0.3], 0.3
c["tracker"] = {"source": "fixed", "position": head}
# world.origin is where the program's camera (its eye) is in the CAVE (docs/cave-config.md):
# 0.3 m to the left of the head, so the walls show the room from 0.3 m right of the camera.
c["world"] = {"origin": [head[0] - shift, head[1], head[2]], "scale": 1}
c["eye_separation"] = 0.0
for w in c["walls"]:
    w["stereo"], w["resolution"] = "side-by-side", [256, 128]
# The reference wall: 1 m in front of the head, spanning the camera's 55 x (55 at 4:3) degrees.
h = math.tan(math.radians(55 / 2)); w = h * 4 / 3
x, y, z = head
c["walls"].append({"name": "ref", "lower_left": [x - w, y - h, z - 1],
                   "lower_right": [x + w, y - h, z - 1], "upper_left": [x - w, y + h, z - 1],
                   "resolution": [640, 240], "stereo": "side-by-side"})
c["nodes"].append({"name": "ref-node", "walls": ["ref"]})
json.dump(c, sys.stdout, indent=1)
# The desktop camera that sees what "ref" sees: library.js's eye and target moved along the
# camera's right axis (its view has no roll: right = forward x up).
eye, target = (1.6, 1.5, 2.3), (-0.6, 1.0, -1.5)
f = [t - e for t, e in zip(target, eye)]
r = [-f[2], 0.0, f[0]]
n = math.sqrt(sum(v * v for v in r))
move = [shift * v / n for v in r]
with open(sys.argv[4], "w") as out:
    out.write(",".join(f"{e + m:.6f}" for e, m in zip(eye, move)) + " " +
              ",".join(f"{t + m:.6f}" for t, m in zip(target, move)) + "\n")
PY
"$glcave" run --config "$work/cave.json" --frames 4 --dump "$work/run" -- "$host" \
  "$scenes/library.js" --frames 4 --size 160x120 --plugin-path "$plugins" --set dir="$scenes" \
  --set out="$work/library.vlf" --set probe=1 --set report=3 >"$work/run.log" 2>&1 ||
  { cat "$work/run.log"; fail "glcave run of the library scene failed"; }
read -r eye target <"$work/camera"
"$host" "$scenes/library.js" --headless --frames 4 --size 320x240 --plugin-path "$plugins" \
  --set dir="$scenes" --set vlf="$work/library.vlf" --set probe=1 --set eye="$eye" \
  --set target="$target" --dump "$work/desktop" >"$work/desktop.log" 2>&1 ||
  { cat "$work/desktop.log"; fail "the desktop render of the moved camera failed"; }
grep -q "swap lock over 4 frames, 6 nodes" "$work/run.log" || { cat "$work/run.log"; fail "not every wall swapped every frame"; }
for pair in "front left" "front right" "front floor"; do
  set -- $pair
  if "$glcave" compare "$work/run/$1" "$work/run/$2" --ignore-alpha >/dev/null 2>&1; then
    fail "walls $1 and $2 show the same image"
  fi
done
python3 - "$here" "$work" <<'PY' || fail "the library on the walls differs from the desktop render (above)"
import sys
sys.path.insert(0, sys.argv[1])
import library_scene as L
work = sys.argv[2]
bad = []
def frame(d, k):
    return L.read_png(f"{work}/{d}/frame_{k:06d}.png")
def halves(img):
    w = len(img[0]) // 2
    return [r[:w] for r in img], [r[w:] for r in img]
def lum(p):
    return L.lum(p)

# 1. Every wall's two eyes are the same image (the eyes are at one place); the upper half of the
#    front, left and right walls is not black (the room's walls and ceiling are seen there).
worst_eyes = 0
for wall in ("front", "left", "right", "floor"):
    for k in (2, 4):
        a, b = halves(frame(f"run/{wall}", k))
        # (> 16 levels: the penumbra's jitter hashes the pixel's place on the wall, so the eyes'
        # noise differs by a few levels there)
        differ = sum(1 for ra, rb in zip(a, b) for pa, pb in zip(ra, rb)
                     if max(abs(u - v) for u, v in zip(pa, pb)) > 16)
        worst_eyes = max(worst_eyes, differ)
        if differ > 8:
            bad.append(f"{wall} frame {k}: the right eye differs from the left in {differ} pixels")
    if wall != "floor":
        top = a[:len(a) // 2]
        black = sum(1 for r in top for p in r if lum(p) < 4) / (len(top) * len(top[0]))
        print(f"{wall}: {100 * black:.1f} % of the upper half black")
        if black > 0.02:
            bad.append(f"{wall}: {100 * black:.1f} % of the upper half is black (> 2 %)")

print(f"cube walls: the eyes differ in at most {worst_eyes} pixels (by > 16 levels)")

# 2. The character on the front wall (frame 2 against 3), its shadow at its feet (3 against 4):
#    with the shadow maps reprojected as a camera the shadow landed away from the feet.
a, b, c = (halves(frame("run/front", k))[0] for k in (2, 3, 4))
L.W, L.H = len(a[0]), len(a)
own = L.diff(a, b, 2)
dark = [p for p in L.diff(b, c, 2) if lum(b[p[1]][p[0]]) < lum(c[p[1]][p[0]])]
if len(own) < 50 or len(dark) < 30:
    bad.append(f"front wall: {len(own)} own pixels (< 50) or {len(dark)} darkened (< 30)")
else:
    co, cd = L.centroid(own), L.centroid(dark)
    feet = max(p[1] for p in own)
    print(f"front wall: character at ({co[0]:.1f}, {co[1]:.1f}), feet at row {feet}, "
          f"{len(dark)} pixels darkened around ({cd[0]:.1f}, {cd[1]:.1f})")
    if abs(cd[0] - co[0]) > 20 or abs(cd[1] - feet) > 12:
        bad.append("front wall: the shadow is not at the character's feet")

# 3. Each eye of "ref" against the desktop frame at the eye's size: every pass, the VLF's
#    G-buffer included, is drawn at the wall's size.
for k in (2, 3, 4):
    m = frame("desktop", k)
    L.W, L.H = len(m[0]), len(m)
    up = m
    for eye, img in zip(("left", "right"), halves(frame("run/ref", k))):
        d = [max(abs(u - v) for u, v in zip(p, q)) for ra, rb in zip(img, up) for p, q in zip(ra, rb)]
        far = sum(1 for v in d if v > 24) / len(d)
        d.sort()
        print(f"ref {eye} eye, frame {k}: median |diff| {d[len(d) // 2]}, 99th percentile "
              f"{d[99 * len(d) // 100]}, {100 * far:.2f} % of the pixels off by > 24")
        if d[len(d) // 2] > 1 or far > 0.01:
            bad.append(f"ref {eye} eye, frame {k}: not the desktop's image")
        # Without the character (frame 4) nearly every pixel is exact: the mirror's radiance
        # looked up from the master's eye instead of the wall's puts the 99th percentile at 9.
        if k == 4 and d[99 * len(d) // 100] > 4:
            bad.append(f"ref {eye} eye, frame 4: the view-dependent radiance is not the desktop's")
# The shadow and the reflection in particular: the pixels the desktop's frame 3 darkens (against
# 4), and those it brightens (the character in the mirror), change the same way on "ref" (a
# shadow drawn black, or a reflection missing, fails this while the rest of the image matches).
m5, m6 = (frame("desktop", k) for k in (3, 4))
r5, r6 = (halves(frame("run/ref", k)) for k in (3, 4))
for e, eye in enumerate(("left", "right")):
    shadow = refl = 0
    n_shadow = n_refl = 0
    depth_m = depth_r = 0.0
    for y in range(len(m5)):
        for x in range(len(m5[0])):
            lm5, lm6 = lum(m5[y][x]), lum(m6[y][x])
            if abs(lm5 - lm6) < 6:
                continue
            # the wall pixels of this desktop pixel (the same size: one)
            sc = len(r5[e][0]) // len(m5[0])
            rs = [(r5[e][sc * y + j][sc * x + i], r6[e][sc * y + j][sc * x + i])
                  for j in range(sc) for i in range(sc)]
            lr5 = sum(lum(p) for p, _ in rs) / len(rs)
            lr6 = sum(lum(q) for _, q in rs) / len(rs)
            if lm5 < lm6:  # darkened: the shadow (or a dimmer reflection)
                n_shadow += 1
                depth_m += lm6 - lm5
                depth_r += lr6 - lr5
                shadow += lr5 < lr6 - 3
            else:
                n_refl += 1
                refl += lr5 > lr6 + 3
    ratio = depth_r / depth_m if depth_m else 0
    print(f"ref {eye} eye: {shadow} of {n_shadow} darkened desktop pixels darkened too, mean "
          f"darkening {ratio:.2f} x the desktop's; {refl} of {n_refl} brightened ones brightened")
    if n_shadow < 40 or shadow < 0.8 * n_shadow or not 0.8 < ratio < 1.25:
        bad.append(f"ref {eye} eye: the character's shadow is not the desktop's")
    if n_refl < 10 or refl < 0.7 * n_refl:
        bad.append(f"ref {eye} eye: the character's reflection is not the desktop's")
for b in bad:
    print("FAIL:", b)
sys.exit(1 if bad else 0)
PY
grep -m1 "per-pass ms" "$work/run.log" || true
echo "library_cave: the library scene on 4 walls in side-by-side stereo, and on a reference wall equal to the desktop render of its view"
