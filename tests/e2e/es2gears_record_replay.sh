#!/usr/bin/env bash
# es2gears_x11 (EGL + GLES 2, shaders and VBOs) under the shim into a .glcs file for 60
# frames, the master's own frames dumped before each swap (GLCAVE_DUMP_MASTER); then the file
# replayed headless (EGL, llvmpipe) with --dump: the ContextCreate record says GLES 2, so the
# replay makes a GLES context (docs/gl-stream.md); both folders compared frame by frame.
#
# Threshold: max channel difference 0 over R, G, B. Alpha is not compared (--ignore-alpha),
# as for glxgears: the master's window and the slave's framebuffer need not agree on alpha.
# Usage: es2gears_record_replay.sh GLCAVE GLCAVE_COMPARE
set -euo pipefail
glcave=$1
compare=$2
here=$(dirname "$0")
source "$here/lib.sh"
command -v es2gears_x11 >/dev/null || skip "es2gears_x11 (mesa-utils) is not installed"
start_xvfb
frames=60
mkdir -p "$work/master" "$work/replay"

GLCAVE_DUMP_MASTER="$work/master" timeout 120 "$glcave" record -o "$work/es2gears.glcs" \
  --frames "$frames" -- es2gears_x11 >"$work/record.out" 2>"$work/record.err" ||
  { cat "$work/record.err" >&2; fail "glcave record failed"; }
grep '^glcave:' "$work/record.err" || true
n=$(ls "$work/master" | grep -c '^frame_.*\.png$' || true)
[ "$n" -eq "$frames" ] || fail "the master dumped $n of $frames frames"
"$glcave" info "$work/es2gears.glcs" | head -4

timeout 120 "$glcave" replay "$work/es2gears.glcs" --dump "$work/replay" \
  >"$work/replay.out" 2>"$work/replay.err" || {
  cat "$work/replay.out" "$work/replay.err" >&2
  fail "glcave replay failed"
}
cat "$work/replay.out" "$work/replay.err"
n=$(ls "$work/replay" | grep -c '^frame_.*\.png$' || true)
[ "$n" -eq "$frames" ] || fail "the replay dumped $n of $frames frames"

"$compare" "$work/master" "$work/replay" --max-diff 0 --ignore-alpha >"$work/compare.out" ||
  { cat "$work/compare.out"; fail "replayed frames differ from the master's"; }
tail -1 "$work/compare.out"
echo "es2gears record -> replay: $frames/$frames frames equal (RGB max diff 0)"
