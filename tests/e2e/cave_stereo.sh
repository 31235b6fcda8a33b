#!/usr/bin/env bash
# Stereo inside one slave (docs/cave-config.md "Stereo"): side-by-side, top-bottom and
# red-cyan anaglyph walls replay each frame once per eye. Each is checked pixel for pixel
# against the same walls drawn by one slave per eye ("separate"), with an off-centre head so
# the eyes differ: tests/apps/cave_lines on the 4-wall cube through `glcave run`. Up to 8
# pixels may differ (of 65536-131072): an eye in the upper or right half goes through an
# offset viewport, and llvmpipe has once flipped one pixel on a triangle edge there.
# Usage: cave_stereo.sh GLCAVE CAVE_LINES STEREO_CHECK CONFIG_TEMPLATE GLCAVE_COMPARE
set -euo pipefail
glcave=$1
app=$2
check=$3
template=$4
compare=$5
here=$(dirname "$0")
source "$here/lib.sh"
start_xvfb

# config MODE WIDTH HEIGHT > file: the template with a fixed off-centre head, this run's
# network, and every wall in MODE at WIDTH x HEIGHT.
config() {
  "$here/cave_config.py" "$template" --group "$(run_group 68)" --port "$(run_port 45300)" \
    --head 0.45,1.55,0.35 --world 0,0,0,1 --stereo "$1" --resolution "$2x$3"
}

run() {  # run NAME MODE W H
  config "$2" "$3" "$4" >"$work/$1.json"
  "$glcave" run --config "$work/$1.json" --frames 3 --dump "$work/$1" -- "$app" 3 \
    >"$work/$1.log" 2>&1 || { cat "$work/$1.log"; fail "glcave run failed in $2 stereo"; }
}

run separate separate 256 256
# The two eyes must differ, or the checks below prove nothing.
if "$compare" "$work/separate/front-left" "$work/separate/front-right" --ignore-alpha \
  >/dev/null 2>&1; then
  fail "the two eyes see the same image"
fi
run sbs side-by-side 512 256
run tb top-bottom 256 512
run ana anaglyph 256 256
for wall in front left right floor; do
  L=$work/separate/$wall-left/frame_000003.png
  R=$work/separate/$wall-right/frame_000003.png
  for m in "sbs side-by-side" "tb top-bottom" "ana anaglyph"; do
    set -- $m
    echo -n "$wall, $2: "
    "$check" "$2" "$work/$1/$wall/frame_000003.png" "$L" "$R" --max-differing 8 ||
      fail "$wall: the $2 image is not the two separate eye images"
  done
done
grep -q "swap lock over 3 frames, 5 nodes" "$work/sbs.log" ||
  fail "side-by-side: not one slave per wall in the swap lock"
echo "cave_stereo: side-by-side, top-bottom and anaglyph walls equal the separate eye images on 4 walls"

# Programs that create objects (glxgears: display lists; es2gears: shaders, programs,
# buffers) recorded once, then replayed as the front wall in each mode: the second eye must
# reuse the first eye's names (counted by glcave replay) and the images must agree.
for prog in glxgears es2gears_x11; do
  command -v "$prog" >/dev/null || { echo "($prog not installed: skipped)"; continue; }
  "$glcave" record -o "$work/$prog.glcs" --frames 4 -- "$prog" >"$work/$prog-rec.log" 2>&1 ||
    { cat "$work/$prog-rec.log"; fail "recording $prog failed"; }
  for m in "separate 256 256" "side-by-side 512 256" "top-bottom 256 512" "anaglyph 256 256"; do
    set -- $m
    config "$1" "$2" "$3" >"$work/$prog-$1.json"
    eyes=centre
    [ "$1" = separate ] && eyes="left right"
    for eye in $eyes; do
      "$glcave" replay "$work/$prog.glcs" --config "$work/$prog-$1.json" --wall front \
        --eye "$eye" --head 0.45,1.55,0.35 --dump "$work/$prog-$1-$eye" \
        >"$work/$prog-$1-$eye.log" 2>&1 || { cat "$work/$prog-$1-$eye.log"; fail "$prog: replay in $1 failed"; }
    done
    if [ "$1" != separate ]; then
      reused=$(sed -n 's/^stereo passes: \([0-9]*\) names reused.*/\1/p' "$work/$prog-$1-centre.log")
      [ "${reused:-0}" -gt 0 ] || fail "$prog, $1: the second eye reused no names (log: $(cat "$work/$prog-$1-centre.log"))"
      grep -q " 0 unanswered creations" "$work/$prog-$1-centre.log" ||
        fail "$prog, $1: the second eye created names the first did not"
      for f in 1 4; do
        echo -n "$prog, $1, frame $f: "
        "$check" "$1" "$work/$prog-$1-centre/frame_00000$f.png" \
          "$work/$prog-separate-left/frame_00000$f.png" "$work/$prog-separate-right/frame_00000$f.png" \
          --max-differing 8 ||
          fail "$prog: the $1 image is not the two separate eye images"
      done
    fi
  done
done
