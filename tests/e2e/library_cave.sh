#!/usr/bin/env bash
# e2e.library_cave: scripts/scenes/library.js through `glcave run` on the 4-wall cube in
# side-by-side stereo (the VLF, the character, the falling books, their shadows and mirror
# images streamed to four slaves). Checks: the run exits 0 (the host ends inside eglSwapBuffers
# there, where the plugins' exit-time GL deletes once crashed it), every node swapped every
# frame, the walls show different views, and the character is on the front wall: with
# --set probe=3 frame 4 shows it drawn and frame 6 hidden, which must differ there.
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
grep -m1 "per-pass ms" "$work/run.log" || true
echo "library_cave: the library scene on 4 walls in side-by-side stereo, the character on the front wall"
