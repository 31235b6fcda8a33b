#!/usr/bin/env bash
# An orthographic host camera on the CAVE (docs/scripting.md "Orthographic cameras"): the host
# tells the walls its view and its orthographic projection (glcaveCameraMatrices); each wall
# undoes that projection in the combined viewProjection uniform and draws its own head-tracked
# perspective view. So scripts/tests/cave_ortho.js run with a perspective and with an
# orthographic camera (same view) must give different host frames but the same wall frames,
# and no wall may fall back to the program's camera.
# Usage: host_cave_ortho.sh GLCAVE GLCAVE_HOST CONFIG_TEMPLATE
# (GLCAVE_E2E_PORT overrides the UDP port the run would pick.)
set -euo pipefail
glcave=$1
host=$2
template=$3
here=$(dirname "$0")
scene=$(cd "$here/../../scripts/tests" && pwd)/cave_ortho.js
source "$here/lib.sh"
start_xvfb
"$here/cave_config.py" "$template" --group "$(run_group 74)" --port "${GLCAVE_E2E_PORT:-$(run_port 45950)}" \
  --head 0.2,1.6,0.3 --world 0,1.0,2.5,1 --resolution 160x160 >"$work/cave.json"
for ortho in 0 1; do
  "$glcave" run --config "$work/cave.json" --frames 3 --dump "$work/run$ortho" -- \
    "$host" "$scene" --frames 3 --size 320x240 --set ortho=$ortho --dump "$work/host$ortho" \
    >"$work/run$ortho.log" 2>&1 || { cat "$work/run$ortho.log"; fail "glcave run (ortho=$ortho) failed"; }
  grep -q "swap lock over 3 frames" "$work/run$ortho.log" ||
    { cat "$work/run$ortho.log"; fail "ortho=$ortho: not every wall swapped every frame"; }
  if grep -l "projection is unknown" "$work/run$ortho"/*.log; then
    fail "ortho=$ortho: a wall did not get the host's camera"
  fi
done
if "$glcave" compare "$work/host0" "$work/host1" --ignore-alpha >/dev/null 2>&1; then
  fail "the host's perspective and orthographic frames are the same"
fi
walls=0
for d in "$work"/run0/*/; do
  w=$(basename "$d")
  ls "$d"/*.png >/dev/null 2>&1 || continue
  # Rounding: P^-1 (P V) is V to float precision, which may move an edge pixel or two.
  "$glcave" compare "$work/run0/$w" "$work/run1/$w" --ignore-alpha --max-diff 8 --max-pixels 16 ||
    fail "wall $w: the orthographic camera's frames differ from the perspective camera's"
  walls=$((walls + 1))
done
[ "$walls" -ge 4 ] || fail "only $walls walls dumped frames"
# Not equal because empty: the walls show the scene, each its own part.
if "$glcave" compare "$work/run1/front" "$work/run1/left" --ignore-alpha >/dev/null 2>&1; then
  fail "walls front and left show the same image"
fi
echo "host_cave_ortho: $walls walls equal under a perspective and an orthographic host camera; the host's frames differ"
