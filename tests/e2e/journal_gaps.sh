#!/usr/bin/env bash
# The state journal's former gaps (issue 9), offline: tests/e2e/journal_gaps.cpp's programs
# recorded under the shim, replayed from later frames (`glcave replay --from F`: the frames
# before F only feed the journal, as the master's does for a late slave) must give the
# master's frames from F on, RGBA max difference 0. (Frames of the stream, from 1: the
# program's frame f is the stream's f + 1.)
#   orphan-buffer: buffers deleted while an unbound vertex array holds them (frame 1),
#     drawn with in every frame; joined at frame 5.
#   list-scopes: a call leaving a glPushMatrix open (frame 2, popped by a call in frame 21),
#     a glPushAttrib of the program popped by a call (frame 3 to 25), a push and a pop by
#     two calls every frame, and one glCallLists (frame 4) whose lists push an attribute
#     scope and a matrix and pop the attribute scope, the matrix popped in frame 28; joined
#     inside all three scopes (5), inside two (22) and after (30).
#   share-group: a texture, a buffer and a list made in a context that is then destroyed,
#     drawn with by the context sharing them; joined at frame 5.
# Usage: journal_gaps.sh GLCAVE JOURNAL_GAPS
set -euo pipefail
glcave=$1
app=$2
here=$(dirname "$0")
source "$here/lib.sh"
source "$here/glmark2_lib.sh"
start_xvfb

check() { # check MODE F
  local mode=$1 from=$2 dir=$work/$1
  rm -rf "$dir/from" "$dir/want" && mkdir -p "$dir/from" "$dir/want"
  timeout 120 "$glcave" replay "$dir/s.glcs" --from "$from" --dump "$dir/from" \
    >"$dir/from.out" 2>"$dir/from.err" || { cat "$dir/from.err" >&2; fail "$mode: replay --from $from failed"; }
  grep -q 'replay: state at frame' "$dir/from.err" || fail "$mode: no journal state was applied"
  local f n
  for f in "$dir"/master/frame_*.png; do
    n=$(basename "$f" .png)
    n=$((10#${n#frame_}))
    [ "$n" -ge "$from" ] && ln -s "$f" "$dir/want/"
  done
  drop_unswapped "$dir/want" "$dir/from"
  "$glcave" compare "$dir/want" "$dir/from" --max-diff 0 >"$dir/compare.out" ||
    { grep -v ' ok$' "$dir/compare.out" | head -5; fail "$mode: frames from $from differ from the master's"; }
  printf 'journal_gaps %-13s from frame %2d: %2d frames equal; %s\n' "$mode" "$from" \
    "$(ls "$dir/from" | grep -c png)" "$(sed -n 's/^replay: state at frame [0-9]* from the journal: //p' "$dir/from.err")"
}
record() { # record MODE FRAMES
  local mode=$1 dir=$work/$1
  mkdir -p "$dir/master"
  GLCAVE_DUMP_MASTER="$dir/master" timeout 120 \
    "$glcave" record -o "$dir/s.glcs" -- "$app" "$mode" "$2" >"$dir/record.out" 2>"$dir/record.err" ||
    { cat "$dir/record.err" >&2; fail "$mode: glcave record failed"; }
  [ "$(ls "$dir/master" | grep -c '^frame_.*\.png$')" -eq "$2" ] || fail "$mode: not $2 master frames"
}

record orphan-buffer 20
check orphan-buffer 5
record list-scopes 36
for from in 5 22 30; do check list-scopes "$from"; done
record share-group 12
check share-group 5
echo "journal_gaps: every replay from a later frame equals the master"
