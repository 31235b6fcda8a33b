#!/usr/bin/env bash
# The GLFW window back end (docs/slave-display.md): on an X display (Xvfb here), recordings of
# glxgears (GLX, fixed function) and es2gears_x11 (GLES 2: the window reopens as GLES) replay
# into a window as into the headless EGL display. Usually every pixel is equal; llvmpipe
# rounds a few differently between a GLX window and an EGL pbuffer now and then, by 1 in a
# channel, or covers a silhouette pixel in one and not the other (one pixel of 90 000 off by
# 191 in a CI run). So: every pixel within 1, except at most 16 per frame, and PSNR >= 45 dB;
# a wrong matrix, colour or missing draw changes thousands of pixels. Then
# `glcave run --window` puts the four walls of the cube in four windows, each wall equal to
# the headless run's.
# Usage: window_backend.sh GLCAVE CAVE_LINES CONFIG_TEMPLATE
set -euo pipefail
glcave=$1
app=$2
template=$3
here=$(dirname "$0")
source "$here/lib.sh"
start_xvfb

for prog in glxgears es2gears_x11; do
  command -v "$prog" >/dev/null || { echo "($prog not installed: skipped)"; continue; }
  "$glcave" record -o "$work/$prog.glcs" --frames 5 -- "$prog" >"$work/$prog-rec.log" 2>&1 ||
    { cat "$work/$prog-rec.log"; fail "recording $prog failed"; }
  for b in egl glfw; do
    "$glcave" replay "$work/$prog.glcs" --backend "$b" --dump "$work/$prog-$b" \
      >"$work/$prog-$b.log" 2>&1 || { cat "$work/$prog-$b.log"; fail "$prog: replay on $b failed"; }
  done
  echo -n "$prog, window against headless: "
  "$glcave" compare "$work/$prog-egl" "$work/$prog-glfw" --max-diff 1 --max-pixels 16 \
    --min-psnr 45 ||
    fail "$prog: the window's frames differ from the headless ones"
done
grep -q "glfw display reopened as GLES" "$work/es2gears_x11-glfw.log" 2>/dev/null ||
  ! command -v es2gears_x11 >/dev/null || fail "es2gears: the window did not reopen as GLES"

"$here/cave_config.py" "$template" --group "$(run_group 70)" --port "$(run_port 45500)" \
  --head 0.3,1.6,0.2 --world 0,0,0,1 --resolution 256x256 >"$work/cave.json"
for mode in headless window; do
  flag=()
  [ "$mode" = window ] && flag=(--window)
  "$glcave" run --config "$work/cave.json" --frames 3 "${flag[@]}" --dump "$work/run-$mode" \
    -- "$app" 3 >"$work/run-$mode.log" 2>&1 || { cat "$work/run-$mode.log"; fail "glcave run ($mode) failed"; }
done
grep -q "(glfw backend" "$work/run-window/front.log" || fail "--window: the slaves did not use the window back end"
for wall in front left right floor; do
  echo -n "glcave run --window, $wall: "
  "$glcave" compare "$work/run-headless/$wall" "$work/run-window/$wall" --max-diff 1 \
    --max-pixels 16 --min-psnr 45 ||
    fail "wall $wall in a window differs from headless"
done
echo "window_backend: glxgears, es2gears and the 4-wall cube draw the same in windows as headless"
