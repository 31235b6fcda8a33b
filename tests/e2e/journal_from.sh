#!/usr/bin/env bash
# The state journal offline (issue 9): a recording replayed from frame F, the frames before
# F only feeding the journal (`glcave replay --from F`), must give the same frames from F on
# as the master drew. This is what a slave that joins late does with the master's journal.
#   - one glmark2 process running many scenes (objects created and deleted as scenes
#     change, a new context per scene), joined at several frames spread over the run;
#   - glxgears (display lists, fixed-function lighting and matrices);
#   - every mode of tests/apps/gl_features (client arrays, maps, UBOs, instancing, PBO
#     uploads, texture arrays, DSA, shared contexts, display lists whose calls in frames 1-3
#     set the matrices, texture binding and active unit later frames draw with...), joined
#     at frame 5.
# Threshold: max channel difference 0 (glxgears: RGB only, its visual has no alpha).
# Usage: journal_from.sh GLCAVE GL_FEATURES [DURATION (0.3)]
set -euo pipefail
glcave=$1
features=$2
duration=${3:-0.3}
here=$(dirname "$0")
source "$here/lib.sh"
source "$here/glmark2_lib.sh"
start_xvfb

# check NAME F [compare options]: $work/NAME/master (the master's dump) against the replay
# from frame F.
check() {
  local name=$1 from=$2 dir=$work/$1
  shift 2
  rm -rf "$dir/from" "$dir/want" && mkdir -p "$dir/from" "$dir/want"
  timeout 300 "$glcave" replay "$dir/s.glcs" --from "$from" --dump "$dir/from" \
    >"$dir/from.out" 2>"$dir/from.err" || { cat "$dir/from.err" >&2; fail "$name: replay --from $from failed"; }
  grep -q 'replay: state at frame' "$dir/from.err" || fail "$name: no journal state was applied"
  if [ -n "$(grep -v '^replay: state at frame' "$dir/from.err" || true)" ]; then
    cat "$dir/from.err" >&2
    fail "$name: replay --from $from reported errors"
  fi
  local f n
  for f in "$dir"/master/frame_*.png; do
    n=$(basename "$f" .png)
    n=$((10#${n#frame_}))
    [ "$n" -ge "$from" ] && ln -s "$f" "$dir/want/"
  done
  drop_unswapped "$dir/want" "$dir/from"
  "$glcave" compare "$dir/want" "$dir/from" --max-diff 0 "$@" >"$dir/compare.out" ||
    { grep -v ' ok$' "$dir/compare.out" | head -5; fail "$name: frames from $from differ from the master's"; }
  printf '%-16s from frame %4d: %4d frames equal; %s\n' "$name" "$from" \
    "$(ls "$dir/from" | grep -c png)" "$(sed -n 's/^replay: state at frame [0-9]* from the journal: //p' "$dir/from.err")"
}
record() { # record NAME MAX_FRAMES APP ARGS...
  local name=$1 max=$2 dir=$work/$1
  shift 2
  mkdir -p "$dir/master"
  GLCAVE_DUMP_MASTER="$dir/master" GLCAVE_MAX_FRAMES=$max timeout 300 \
    "$glcave" record -o "$dir/s.glcs" -- "$@" >"$dir/record.out" 2>"$dir/record.err" ||
    { cat "$dir/record.err" >&2; fail "$name: glcave record failed"; }
  ls "$dir/master" | grep -c '^frame_.*\.png$'
}

if command -v glmark2 >/dev/null; then
  args=()
  # Not `desktop`: it draws its windows into textures once, at the scene's start, and a
  # journal built from the stream alone cannot have those pixels (the live journal reads
  # render targets back from the master: e2e.late_join).
  for s in build texture shading:shading=phong bump:bump-render=normals effect2d pulsar \
    buffer ideas jellyfish conditionals function loop refract; do
    args+=(-b "$s:duration=$duration")
  done
  n=$(record glmark2 600 glmark2 -s 160x120 "${args[@]}")
  [ "$n" -ge 100 ] || fail "glmark2 gave only $n frames"
  for from in 2 $((n / 5)) $((n * 2 / 5)) $((n * 3 / 5)) $((n * 4 / 5)) $((n - 5)); do
    check glmark2 "$from"
  done
else
  echo "glmark2 is not installed: its part skipped"
fi

if command -v glxgears >/dev/null; then
  record glxgears 60 glxgears >/dev/null
  check glxgears 30 --ignore-alpha
fi

for mode in client-arrays restart map-range persistent ubo instancing pbo-unpack tex-array dsa \
  readpixels fixed-arrays shared-contexts multidraw multidraw-elements indirect-count \
  indirect-client-arrays call-lists; do
  record "$mode" 12 "$features" "$mode" >/dev/null
  check "$mode" 5
done
# Indirect draws with their commands in client memory, which travel in each draw's record.
record indirect-client-commands 12 "$features" indirect-client-commands >/dev/null
check indirect-client-commands 5
echo "journal_from: every replay from a later frame equals the master"
