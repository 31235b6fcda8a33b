#!/usr/bin/env bash
# CAVE seams, measured from images: tests/apps/cave_lines draws a line crossing the
# front/left seam and one crossing the front/floor seam; with `glcave run` on the 4-wall cube
# the lines must meet each seam at the same row (or column) on both walls, within 2 pixels,
# for several head positions (centred, off-centre, crouching near a corner).
# Then in stereo ("separate": a slave per eye): both eyes meet the seams, and their images
# differ (parallax).
# Usage: cave_seams.sh GLCAVE CAVE_LINES SEAM_CHECK CONFIG_TEMPLATE [GLCAVE_COMPARE]
set -euo pipefail
glcave=$1
app=$2
check=$3
template=$4
compare=${5:-}
here=$(dirname "$0")
source "$here/lib.sh"
start_xvfb

heads=("0,1.7,0" "0.6,1.5,0.7" "-0.9,1.1,-0.8")
for head in "${heads[@]}"; do
  name=head_${head//[,.-]/_}
  sed -e "s/\"group\": \"[^\"]*\"/\"group\": \"$(run_group 67)\"/" \
      -e "s/\"port\": [0-9]*/\"port\": $(run_port 45200)/" \
      -e "s|\"tracker\": { \"source\": \"path\" }|\"tracker\": { \"source\": \"fixed\", \"position\": [$head] }|" \
      -e "s|\"world\": {[^}]*}|\"world\": { \"origin\": [0, 0, 0], \"scale\": 1 }|" \
      "$template" >"$work/$name.json"
  "$glcave" run --config "$work/$name.json" --frames 3 --dump "$work/$name" -- "$app" 3 \
    >"$work/$name.log" 2>&1 || { cat "$work/$name.log"; fail "glcave run failed for head $head"; }
  f=$work/$name
  echo "head ($head):"
  "$check" "$f/left/frame_000003.png" "$f/front/frame_000003.png" "$f/floor/frame_000003.png" |
    sed 's/^/  /'
  [ "${PIPESTATUS[0]}" -eq 0 ] || fail "the lines do not meet at the seams for head $head"
done
# Stereo, separate images per eye.
name=stereo
sed -e 's/"resolution": \[384, 384\] }/"resolution": [384, 384], "stereo": "separate" }/' \
  "$work/head_0_1_7_0.json" >"$work/$name.json"
"$glcave" run --config "$work/$name.json" --frames 3 --dump "$work/$name" -- "$app" 3 \
  >"$work/$name.log" 2>&1 || { cat "$work/$name.log"; fail "glcave run failed in stereo"; }
grep -q "swap lock over 3 frames, 9 nodes" "$work/$name.log" || fail "not all 8 eye slaves and the master swapped"
for eye in left right; do
  f=$work/$name
  echo "stereo, $eye eye:"
  "$check" "$f/left-$eye/frame_000003.png" "$f/front-$eye/frame_000003.png" \
    "$f/floor-$eye/frame_000003.png" | sed 's/^/  /'
  [ "${PIPESTATUS[0]}" -eq 0 ] || fail "the $eye eye's lines do not meet at the seams"
done
if [ -n "$compare" ] && "$compare" "$work/$name/front-left" "$work/$name/front-right" --ignore-alpha >/dev/null 2>&1; then
  fail "the two eyes see the same image"
fi
echo "cave_seams: lines meet at the front/left and front/floor seams within 2 px for ${#heads[@]} heads, and for both eyes in stereo"
