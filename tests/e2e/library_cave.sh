#!/usr/bin/env bash
# e2e.library_cave: scripts/scenes/library.js through `glcave run` on the 4-wall cube in
# side-by-side stereo (the VLF, the character, the falling books, their shadows and mirror
# images streamed to four slaves). Checks: the run exits 0 (the host ends inside eglSwapBuffers
# there, where the plugins' exit-time GL deletes once crashed it), every node swapped every
# frame, the walls show different views, the character is on the front wall (with --set
# probe=3 frame 4 shows it drawn, 5 only its shadow and reflection, 6 hidden) and its shadow
# lies at its feet on the floor wall.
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
"$here/cave_config.py" "$template" --group "$(run_group 85)" --port "$(run_port 48500)" \
  --head 0.2,1.6,0.3 --world 0.5,0,1.0,1 --stereo side-by-side --resolution 256x128 \
  >"$work/cave.json"
"$glcave" run --config "$work/cave.json" --frames 6 --dump "$work/run" -- \
  "$host" "$scenes/library.js" --frames 6 --size 320x240 --plugin-path "$plugins" \
  --set dir="$scenes" --set out="$work/library.vlf" --set probe=3 --set report=3 >"$work/run.log" 2>&1 ||
  { cat "$work/run.log"; fail "glcave run of the library scene failed"; }
grep -q "swap lock over 6 frames, 5 nodes" "$work/run.log" || { cat "$work/run.log"; fail "not every wall swapped every frame"; }
for pair in "front left" "front right" "front floor"; do
  set -- $pair
  if "$glcave" compare "$work/run/$1" "$work/run/$2" --ignore-alpha >/dev/null 2>&1; then
    fail "walls $1 and $2 show the same image"
  fi
done
mkdir -p "$work/drawn" "$work/hidden"
cp "$work/run/front/frame_000004.png" "$work/drawn/f.png"
cp "$work/run/front/frame_000006.png" "$work/hidden/f.png"
if "$glcave" compare "$work/drawn" "$work/hidden" --ignore-alpha --max-diff 4 >/dev/null 2>&1; then
  fail "the character does not show on the front wall (frames 4 and 6 equal)"
fi
# The character's shadow on the floor wall lies around its feet: the pixels frame 5 (shadow and
# reflection only) darkens against frame 6 (hidden) are centred within 20 px of the character's
# own pixels there (frame 4 against 5). With the shadow maps reprojected as a camera by the
# slave the shadow landed 48 px away.
python3 - "$here" "$work/run/floor" <<'PY' || fail "the character's shadow is not at its feet on the floor wall"
import sys
sys.path.insert(0, sys.argv[1])
import library_scene as L
d = sys.argv[2] + "/"
a, b, c = (L.read_png(d + f"frame_00000{k}.png") for k in (4, 5, 6))
L.W, L.H = len(a[0]), len(a)
own = L.diff(a, b, 2)
dark = [p for p in L.diff(b, c, 2) if L.lum(b[p[1]][p[0]]) < L.lum(c[p[1]][p[0]])]
if len(own) < 50 or len(dark) < 200:
    sys.exit(f"floor wall: {len(own)} own pixels (< 50) or {len(dark)} darkened (< 200)")
co, cd = L.centroid(own), L.centroid(dark)
dist = ((co[0] - cd[0]) ** 2 + (co[1] - cd[1]) ** 2) ** 0.5
print(f"floor wall: character at ({co[0]:.1f}, {co[1]:.1f}), {len(dark)} pixels darkened around "
      f"({cd[0]:.1f}, {cd[1]:.1f}), {dist:.1f} px apart")
sys.exit(0 if dist < 20 else 1)
PY
grep -m1 "per-pass ms" "$work/run.log" || true
echo "library_cave: the library scene on 4 walls in side-by-side stereo, the character on the front wall"
