#!/usr/bin/env bash
# e2e.library_walls_ref: the library scene (scripts/scenes/library.js) streamed to the 4 walls of
# configs/demo-4wall.json in side-by-side stereo with the config's eye separation (0.065 m), at
# three head poses of the recorded head path (tests/bench/library_cave_bench.sh's arc: t = 0,
# 20 and 40 s, the head turned along it), each wall's eye compared with a reference drawn by
# glcave-host directly (no shim, no slave): --wall-view CONFIG:WALL:EYE gives the host, and the
# VLF plugin's every pass (the VLF, the character lit by the volume, its soft shadow, its mirror
# image), that wall's Kooima projection for that eye (scripts/host/wall_reference.h; the slave's
# own functions). The master frame is 128 x 128, each wall's eye 128 x 128, so the VLF's
# G-buffer and the mirror's offscreen images have the same size in both.
# Frames (--set probe=1): 2 the character drawn, 3 only its shadow and reflection.
# Metric per wall, eye, head and frame: the pixels whose largest channel differs by more than 8
# levels, and the largest difference; the check: at most 0.2 % of the pixels (33 of 16 384)
# off by more than 8 levels. That it can fail: the same comparison with the eyes swapped (the
# streamed left eye against the right eye's reference) must find, summed over the walls, at
# least 20 x as many pixels off, and 500 or more.
# The streamed runs at the turned heads 0 and 2 take the head from the same fixed tracker as
# the references (glcave run passes its position and orientation, GLCAVE_HEAD=x,y,z,w,qx,qy,qz;
# before, the orientation was dropped, which this test found: docs/vlf-dynamic.md), the run at
# head 1 from a one-pose tracker log.
# Usage: library_walls_ref.sh GLCAVE GLCAVE_HOST PLUGIN_DIR SCENES_DIR CONFIG_TEMPLATE
#          [--heads "K ..."] [--min-own N] [--ball X,Y,Z,R,MIN] [KEY=VALUE ...]
# --heads: which of the three head poses (default "0 1 2"; with fewer, the --wall-view bad-input
# checks are left to the full run); --min-own N: the character's own pixels (reference frame 2
# against 3, summed over the walls and eyes) must be at least N, so a character that is not on
# the walls fails; KEY=VALUE: more library.js settings for every run (e2e.library_walls_bcn:
# character=bcn, character_file=...; a character file that does not exist skips the test).
# --ball: a curved mirror (e2e.library_walls_curved): the scene's folder copied with a mirror
# ball (centre X,Y,Z, radius R, 128 faces, the mirror's material) added to library.obj, so the
# VLF plugin's curved-mirror pass (its cube map of the dynamic objects, the ball's triangles
# looking it up) runs on every wall; and in head 1's front-wall references (that head is at
# world.origin, so the program's camera is the head: the ball's disc is computed here) at least
# MIN pixels of the ball's disc change from frame 3 (the character reflected) to the hidden
# frame 4, counted over both eyes: the character is in the ball, not only in the flat mirror.
set -euo pipefail
glcave=$1
host=$2
plugins=$3
scenes=$4
template=$5
shift 5
heads="0 1 2"
min_own=0
ball=
extra=()
while [ $# -gt 0 ]; do
  case $1 in
    --heads) heads=$2; shift 2 ;;
    --min-own) min_own=$2; shift 2 ;;
    --ball) ball=$2; shift 2 ;;
    *) extra+=(--set "$1"); shift ;;
  esac
done
here=$(dirname "$0")
source "$here/lib.sh"
for e in "${extra[@]}"; do
  case $e in character_file=*) [ -f "${e#*=}" ] || skip "${e#*=} is missing (Debian's assimp-testmodels)" ;; esac
done
start_xvfb
if [ -n "$ball" ]; then
  mkdir "$work/scenes"
  for f in "$scenes"/*; do ln -s "$(realpath "$f")" "$work/scenes/"; done
  rm "$work/scenes/library.obj"
  python3 - "$scenes/library.obj" "$ball" >"$work/scenes/library.obj" <<'PY'
import math, sys
text = open(sys.argv[1]).read()
cx, cy, cz, r = (float(v) for v in sys.argv[2].split(",")[:4])
nv = sum(1 for line in text.splitlines() if line.startswith("v "))
# An octahedron subdivided twice onto the sphere: 128 faces, counter-clockwise seen from outside.
def norm(p):
    n = math.sqrt(sum(c * c for c in p))
    return tuple(c / n for c in p)
def mid(a, b):
    return norm(tuple(x + y for x, y in zip(a, b)))
tris = []
for sx in (-1, 1):
    for sy in (-1, 1):
        for sz in (-1, 1):
            t = [(sx, 0, 0), (0, sy, 0), (0, 0, sz)]
            if sx * sy * sz < 0:
                t[1], t[2] = t[2], t[1]
            tris.append(t)
for _ in range(2):
    tris = [u for a, b, c in tris for u in
            ([a, mid(a, b), mid(c, a)], [mid(a, b), b, mid(b, c)], [mid(c, a), mid(b, c), c],
             [mid(a, b), mid(b, c), mid(c, a)])]
out = [text.rstrip("\n"), "g mirrorBall", "usemtl mirror"]
for t in tris:
    for p in t:
        out.append("v %.6f %.6f %.6f" % (cx + r * p[0], cy + r * p[1], cz + r * p[2]))
for k in range(len(tris)):
    out.append("f %d %d %d" % (nv + 3 * k + 1, nv + 3 * k + 2, nv + 3 * k + 3))
print("\n".join(out))
PY
  scenes=$work/scenes
fi
python3 - "$template" "$(run_group 76)" "$(run_port 47600)" "$work" <<'PY'
import json, math, re, sys
c = json.loads(re.sub(r"^\s*//.*$", "", open(sys.argv[1]).read(), flags=re.M))
c["net"]["group"], c["net"]["port"] = sys.argv[2], int(sys.argv[3])
work = sys.argv[4]
c["world"] = {"origin": [0.2, 1.6, 0.3], "scale": 1}
for w in c["walls"]:
    w["stereo"], w["resolution"] = "side-by-side", [256, 128]
for k, t in enumerate((0.0, 20.0, 40.0)):
    # library_cave_bench.sh's head path: an arc of 0.5 m around (0.2, 1.6, 0.3) over 40 s.
    a = -1.2 + 2.4 * t / 40.0
    x, z = 0.2 + 0.5 * math.sin(a), 0.3 + 0.5 * (math.cos(a) - 1)
    yaw = a * 0.5
    q = [math.cos(yaw / 2), 0.0, math.sin(yaw / 2), 0.0]
    c["tracker"] = {"source": "fixed", "position": [x, 1.6, z], "orientation": q,
                    "quaternion_order": "wxyz"}
    json.dump(c, open(f"{work}/ref{k}.json", "w"), indent=1)
    with open(f"{work}/head{k}.csv", "w") as f:
        f.write("t,x,y,z,qw,qx,qy,qz\n")
        for tt in (0, 3600):
            f.write("%d,%.6f,1.6,%.6f,%.9f,0,%.9f,0\n" % (tt, x, z, q[0], q[2]))
    if k == 1:
        c["tracker"] = {"source": "log", "file": f"{work}/head{k}.csv", "quaternion_order": "wxyz"}
    json.dump(c, open(f"{work}/stream{k}.json", "w"), indent=1)
PY
# --wall-view's bad input: one line naming what is wrong, exit status 2, no frame drawn.
if [ "$heads" = "0 1 2" ]; then
python3 -c "import json; c = json.load(open('$work/ref0.json')); c['tracker']['position'] = [0, 1.6, -2]; json.dump(c, open('$work/behind.json', 'w'))"
bad_view() {  # SPEC EXPECTED-TEXT
  local rc=0
  "$host" "$scenes/library.js" --headless --frames 1 --wall-view "$1" >"$work/bad.log" 2>&1 || rc=$?
  [ "$rc" = 2 ] || { cat "$work/bad.log"; fail "--wall-view $1: exit status $rc, not 2"; }
  [ "$(wc -l <"$work/bad.log")" = 1 ] && grep -q "^glcave-host: --wall-view .*$2" "$work/bad.log" ||
    { cat "$work/bad.log"; fail "--wall-view $1: not one line saying '$2'"; }
}
bad_view "front" "expected CONFIG:WALL:EYE"
bad_view "$work/ref0.json:front:middle" "eye 'middle' is not left, right or centre"
bad_view "$work/none.json:front:left" "none.json"
bad_view "$work/ref0.json:ceiling:left" "has no wall 'ceiling'"
bad_view "$work/stream1.json:front:left" "the tracker source is 'log'"
bad_view "$work/behind.json:front:left" "eye behind the screen"
fi
common=(--size 128x128 --plugin-path "$plugins" --set dir="$scenes" --set probe=1
        --set eye=0.7,1.6,1.3 --set target=0.7,1.6,-1.5 "${extra[@]}")
first=${heads%% *}
for k in $heads; do
  if [ "$k" = "$first" ]; then bake=(--set out="$work/library.vlf"); else bake=(--set vlf="$work/library.vlf"); fi
  "$glcave" run --config "$work/stream$k.json" --frames 3 --dump "$work/run$k" -- "$host" \
    "$scenes/library.js" --frames 3 "${common[@]}" "${bake[@]}" >"$work/run$k.log" 2>&1 ||
    { cat "$work/run$k.log"; fail "glcave run at head $k failed"; }
  grep -q "swap lock over 3 frames" "$work/run$k.log" || { cat "$work/run$k.log"; fail "head $k: not every wall swapped every frame"; }
done
# The references: 3 heads x 4 walls x 2 eyes, two at a time (with the ball to frame 4, hidden).
ref_frames=3
[ -n "$ball" ] && ref_frames=4
refs=()
for k in $heads; do for w in front left right floor; do for e in left right; do refs+=("$k:$w:$e"); done; done; done
reference() {
  local k=${1%%:*} rest=${1#*:}
  local w=${rest%%:*} e=${rest#*:}
  "$host" "$scenes/library.js" --headless --frames "$ref_frames" "${common[@]}" --set vlf="$work/library.vlf" \
    --wall-view "$work/ref$k.json:$w:$e" --dump "$work/ref$k-$w-$e" >"$work/ref$k-$w-$e.log" 2>&1 ||
    { cat "$work/ref$k-$w-$e.log"; return 1; }
}
for ((i = 0; i < ${#refs[@]}; i += 2)); do
  reference "${refs[i]}" & p1=$!
  reference "${refs[i + 1]}" & p2=$!
  wait "$p1" || fail "the reference ${refs[i]} failed"
  wait "$p2" || fail "the reference ${refs[i + 1]} failed"
done
python3 - "$here" "$work" "$heads" "$min_own" "$ball" <<'PY' || fail "a streamed wall differs from its reference (above)"
import math, sys
sys.path.insert(0, sys.argv[1])
import library_scene as L
work = sys.argv[2]
heads = [int(k) for k in sys.argv[3].split()]
min_own = int(sys.argv[4])
bad = []
def off(img, ref, x0):
    n, top = 0, 0
    for ri, rr in zip(img, ref):
        for p, q in zip(ri[x0:x0 + len(rr)], rr):
            d = max(abs(p[0] - q[0]), abs(p[1] - q[1]), abs(p[2] - q[2]))
            n += d > 8
            top = max(top, d)
    return n, top
worst = own = 0
for k in heads:
    right_total = swapped_total = 0
    for wall in ("front", "left", "right", "floor"):
        for f in (2, 3):
            img = L.read_png(f"{work}/run{k}/{wall}/frame_{f:06d}.png")
            half = len(img[0]) // 2
            ref = {e: L.read_png(f"{work}/ref{k}-{wall}-{e}/frame_{f:06d}.png") for e in ("left", "right")}
            line = []
            for e, x0, other in (("left", 0, "right"), ("right", half, "left")):
                n, top = off(img, ref[e], x0)
                s, _ = off(img, ref[other], x0)
                right_total += n
                swapped_total += s
                worst = max(worst, n)
                line.append(f"{e} eye {n} px off by > 8 (max {top}), {s} against the other eye's")
                if n > 0.002 * half * len(img):
                    bad.append(f"head {k}, {wall} wall, frame {f}, {e} eye: {n} pixels off by > 8 levels")
            print(f"head {k} {wall:5s} frame {f}: " + "; ".join(line))
        for e in ("left", "right"):  # the character's own pixels: drawn (2) against not (3)
            a, b = (L.read_png(f"{work}/ref{k}-{wall}-{e}/frame_{f:06d}.png") for f in (2, 3))
            own += sum(max(abs(p[0] - q[0]), abs(p[1] - q[1]), abs(p[2] - q[2])) > 8
                       for ra, rb in zip(a, b) for p, q in zip(ra, rb))
    print(f"head {k}: {right_total} pixels off against the references, {swapped_total} with the eyes swapped")
    if swapped_total < max(500, 20 * right_total):
        bad.append(f"head {k}: the eyes swapped are not told apart ({swapped_total} against {right_total})")
print(f"worst wall eye: {worst} pixels off by > 8 levels; the character's own pixels in the references: {own}")
if own < min_own:
    bad.append(f"the character covers {own} reference pixels, fewer than {min_own}")
if sys.argv[5] and 1 in heads:
    # The ball's disc on the front wall (x -1.5..1.5, y 0..3, z -1.5 in the CAVE; 128 x 128 per
    # eye) seen from head 1's eyes, the head at world.origin (0.2, 1.6, 0.3) = the program's
    # camera (0.7, 1.6, 1.3) looking along -z unturned (library.js's eye and target above).
    bx, by, bz, br, need = (float(v) for v in sys.argv[5].split(","))
    changed = inside = 0
    for e, dx in (("left", -0.0325), ("right", 0.0325)):
        a, b = (L.read_png(f"{work}/ref1-front-{e}/frame_{f:06d}.png") for f in (3, 4))
        ex, ey, ez = 0.2 + dx, 1.6, 0.3  # the eye in the CAVE
        px, py, pz = bx - 0.7 + 0.2, by - 1.6 + 1.6, bz - 1.3 + 0.3  # the ball's centre in the CAVE
        for y in range(128):
            for x in range(128):
                # The pixel's point on the wall, and the ray from the eye through it.
                wx, wy, wz = -1.5 + 3 * (x + 0.5) / 128, 3 - 3 * (y + 0.5) / 128, -1.5
                d = (wx - ex, wy - ey, wz - ez)
                n = math.sqrt(sum(c * c for c in d))
                d = tuple(c / n for c in d)
                o = (px - ex, py - ey, pz - ez)
                t = sum(u * v for u, v in zip(o, d))
                miss2 = sum(c * c for c in o) - t * t
                if t <= 0 or miss2 > (0.9 * br) ** 2:  # the disc's inner 90 %
                    continue
                inside += 1
                p, q = a[y][x], b[y][x]
                changed += max(abs(p[0] - q[0]), abs(p[1] - q[1]), abs(p[2] - q[2])) > 8
    print(f"mirror ball on head 1's front wall: {inside} pixels of its disc (both eyes), {changed} "
          f"change by > 8 levels from frame 3 (the character reflected) to frame 4 (hidden)")
    if changed < need:
        bad.append(f"the character's reflection in the ball covers {changed} pixels, fewer than {int(need)}")
for b in bad:
    print("FAIL:", b)
sys.exit(1 if bad else 0)
PY
echo "library_walls_ref: 4 walls x 2 eyes x 3 head poses of the recorded path, streamed, against glcave-host --wall-view"
