#!/usr/bin/env bash
# Shader programs on the CAVE (docs/cave-config.md "Shader programs"): tests/apps/
# cave_lines_glsl draws cave_lines' scene with GLSL, its camera in a "Projection" uniform
# (proj) or in one combined "ModelViewProjectionMatrix" (mvp, reprojected with the program's
# projection from the config; camera: the same, the projection told by glcaveCameraMatrices). Through `glcave run` on the 4-wall cube, for two head
# positions: the lines meet the front/left and front/floor seams (seam_check), and every wall
# equals the fixed-function cave_lines' wall within 1 (float rounding of the two pipelines).
# Then mvp in side-by-side stereo equals its two separate eye images.
# Usage: cave_shader_seams.sh GLCAVE CAVE_LINES CAVE_LINES_GLSL SEAM_CHECK STEREO_CHECK CONFIG
set -euo pipefail
glcave=$1
ff_app=$2
app=$3
seams=$4
stereo=$5
template=$6
here=$(dirname "$0")
source "$here/lib.sh"
start_xvfb

config() {  # config HEAD MODE W H [program-projection] > file
  local proj=()
  [ -n "${5:-}" ] && proj=(--program-projection 90,0.1,100)
  "$here/cave_config.py" "$template" --group "$(run_group 69)" --port "$(run_port 45400)" \
    --head "$1" --world 0,0,0,1 --stereo "$2" --resolution "$3x$4" "${proj[@]}"
}
run() {  # run NAME CONFIG APP ARGS...
  local name=$1 cfg=$2
  shift 2
  "$glcave" run --config "$cfg" --frames 3 --dump "$work/$name" -- "$@" >"$work/$name.log" 2>&1 ||
    { cat "$work/$name.log"; fail "glcave run failed: $name"; }
}

for head in "0,1.7,0" "0.6,1.5,0.7"; do
  h=${head//[,.]/_}
  config "$head" mono 320 320 >"$work/ff-$h.json"
  config "$head" mono 320 320 projection >"$work/mvp-$h.json"
  run "ff-$h" "$work/ff-$h.json" "$ff_app" 3
  run "proj-$h" "$work/ff-$h.json" "$app" proj 3
  run "mvp-$h" "$work/mvp-$h.json" "$app" mvp 3
  run "camera-$h" "$work/ff-$h.json" "$app" camera 3  # no program.projection: it says it
  for m in proj mvp camera; do
    d=$work/$m-$h
    echo "$m, head ($head):"
    "$seams" "$d/left/frame_000003.png" "$d/front/frame_000003.png" "$d/floor/frame_000003.png" |
      sed 's/^/  /'
    [ "${PIPESTATUS[0]}" -eq 0 ] || fail "$m: the lines do not meet at the seams for head $head"
    for wall in front left right floor; do
      "$glcave" compare "$work/ff-$h/$wall" "$d/$wall" --max-diff 1 --ignore-alpha >/dev/null ||
        fail "$m, head $head: wall $wall differs from the fixed-function program's"
    done
  done
done
grep -q "program's own projection is unknown" "$work"/mvp-*/front.log "$work"/camera-*/front.log &&
  fail "mvp/camera: the program's projection was not used"

# Without the program's projection the combined matrix cannot be reprojected: said, once.
config "0,1.7,0" mono 320 320 >"$work/noproj.json"
run noproj "$work/noproj.json" "$app" mvp 3
grep -q "program's own projection is unknown" "$work/noproj/front.log" ||
  fail "mvp without program.projection: no message"

config "0.6,1.5,0.7" separate 256 256 projection >"$work/sep.json"
config "0.6,1.5,0.7" side-by-side 512 256 projection >"$work/sbs.json"
run sep "$work/sep.json" "$app" mvp 3
run sbs "$work/sbs.json" "$app" mvp 3
for wall in front left floor; do
  echo -n "mvp, $wall, side-by-side: "
  "$stereo" side-by-side "$work/sbs/$wall/frame_000003.png" \
    "$work/sep/$wall-left/frame_000003.png" "$work/sep/$wall-right/frame_000003.png" \
    --max-differing 8 ||
    fail "mvp: the side-by-side $wall is not its two separate eye images"
done
echo "cave_shader_seams: projection and combined-matrix programs meet the seams, match the fixed-function walls, and split into eyes"
