#!/usr/bin/env bash
# Occlusion queries per eye (docs/gl-stream.md "Queries and conditional rendering", issue 3):
# tests/e2e/query_cases stereo|stereo-prev on one front wall, head at (0, 1.5, 0), eyes 0.2 m
# apart, through `glcave run`: a box hidden from the left eye by an occluder but seen by the
# right one, and a red square drawn inside glBeginConditionalRender on the box's occlusion
# query. A wall in side-by-side stereo replays each frame once per eye in one slave, so each
# eye's pass runs its own query: in frames 2..4 the left eye (one slave per eye, "separate",
# and the left half of the side-by-side image) must show no red pixel and the right eye at
# least 200, and the side-by-side image must equal the two separate eye images (at most 8
# pixels apart, as in cave_stereo.sh). MODE stereo: the conditional render uses the query of
# the same frame; stereo-prev: the query of the frame before (ping-pong pairs).
# Usage: query_stereo.sh GLCAVE QUERY_CASES STEREO_CHECK MODE
set -euo pipefail
glcave=$1
app=$2
check=$3
mode=$4
here=$(dirname "$0")
source "$here/lib.sh"
start_xvfb
case "$mode" in stereo | stereo-prev) ;; *) fail "unknown MODE '$mode' (stereo or stereo-prev)" ;; esac

config() {  # config STEREO W H > file
  cat <<JSON
{ "name": "query_stereo", "eye_separation": 0.2,
  "net": { "group": "$(run_group 73)", "port": $(run_port 46100), "interface": "127.0.0.1" },
  "nodes": [ { "name": "front-node", "walls": ["front"] } ],
  "walls": [ { "name": "front", "lower_left": [-1.5, 0, -1.5], "lower_right": [1.5, 0, -1.5],
               "upper_left": [-1.5, 3, -1.5], "resolution": [$2, $3], "stereo": "$1" } ],
  "tracker": { "source": "fixed", "position": [0, 1.5, 0] },
  "world": { "origin": [0, 0, 0], "scale": 1 } }
JSON
}
run() {  # run STEREO W H
  config "$1" "$2" "$3" >"$work/$1.json"
  "$glcave" run --config "$work/$1.json" --frames 4 --dump "$work/$1" -- "$app" "$mode" 4 \
    >"$work/$1.log" 2>&1 || { cat "$work/$1.log"; fail "$mode: glcave run failed in $1 stereo"; }
}
red() { python3 "$here/png_count.py" "$@" 255,0,0; }  # red IMAGE [--half H]

run separate 128 128
run side-by-side 256 128
for f in 2 3 4; do
  png=$(printf 'frame_%06d.png' "$f")
  L=$work/separate/front-left/$png
  R=$work/separate/front-right/$png
  S=$work/side-by-side/front/$png
  l=$(red "$L")
  r=$(red "$R")
  sl=$(red "$S" --half left)
  sr=$(red "$S" --half right)
  echo "$mode, frame $f: red pixels: separate left $l, right $r; side-by-side left $sl, right $sr"
  [ "$l" -eq 0 ] || fail "$mode, frame $f: the left eye (separate) shows the hidden box's square"
  [ "$r" -ge 200 ] || fail "$mode, frame $f: the right eye (separate) lacks the visible box's square"
  [ "$sl" -eq 0 ] || fail "$mode, frame $f: the side-by-side left eye shows the hidden box's square"
  [ "$sr" -ge 200 ] || fail "$mode, frame $f: the side-by-side right eye lacks the visible box's square"
  echo -n "$mode, frame $f: "
  "$check" side-by-side "$S" "$L" "$R" --max-differing 8 ||
    fail "$mode, frame $f: the side-by-side image is not the two separate eye images"
done
echo "query_stereo $mode: each eye's conditional render follows its own occlusion query"
