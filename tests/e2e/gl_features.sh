#!/usr/bin/env bash
# One tests/apps/gl_features mode under the shim into a .glcs file (30 frames, the master's
# frames dumped before each swap), replayed headless (EGL, llvmpipe) with --dump, and the two
# folders compared: max channel difference 0 over R, G, B and A (the program's visual has
# alpha). Also fails when the shim says it did not stream a command.
# Usage: gl_features.sh GLCAVE GL_FEATURES MODE
set -euo pipefail
glcave=$1
app=$2
mode=$3
here=$(dirname "$0")
source "$here/lib.sh"
start_xvfb
frames=30
mkdir -p "$work/master" "$work/replay"
GLCAVE_DUMP_MASTER="$work/master" timeout 60 "$glcave" record -o "$work/$mode.glcs" \
  --frames "$frames" -- "$app" "$mode" "$frames" >"$work/record.out" 2>"$work/record.err" ||
  { cat "$work/record.err" >&2; fail "glcave record $mode failed"; }
grep '^glcave:' "$work/record.err" || true
grep -q 'not streamed' "$work/record.err" && fail "$mode: the shim did not stream every call"
n=$(ls "$work/master" | grep -c '^frame_.*\.png$' || true)
[ "$n" -eq "$frames" ] || fail "the master dumped $n of $frames frames"
timeout 60 "$glcave" replay "$work/$mode.glcs" --dump "$work/replay" \
  >"$work/replay.out" 2>"$work/replay.err" || {
  cat "$work/replay.out" "$work/replay.err" >&2
  fail "glcave replay $mode failed"
}
n=$(ls "$work/replay" | grep -c '^frame_.*\.png$' || true)
[ "$n" -eq "$frames" ] || fail "the replay dumped $n of $frames frames"
"$glcave" compare "$work/master" "$work/replay" --max-diff 0 >"$work/compare.out" ||
  { cat "$work/compare.out"; fail "$mode: replayed frames differ from the master's"; }
tail -1 "$work/compare.out"
echo "gl_features $mode: record -> replay $frames/$frames frames equal (RGBA max diff 0)"
