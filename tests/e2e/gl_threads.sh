#!/usr/bin/env bash
# tests/apps/gl_threads (two worker threads recording at once in contexts of their own that
# change threads every frame, the main thread composing their textures) under the shim into a
# .glcs file, the master's frames dumped before each swap, replayed headless with --dump and
# compared: max channel difference 0 over R, G, B and A. Also checks that frames were sent
# mid-frame (more batches than frames: the workers record past the batch threshold) and that
# the shim streamed every call.
# Usage: gl_threads.sh GLCAVE GL_THREADS [FRAMES (24)] [QUADS (6000)] [serial]
set -euo pipefail
glcave=$1
app=$2
frames=${3:-24}
here=$(dirname "$0")
source "$here/lib.sh"
start_xvfb
mkdir -p "$work/master" "$work/replay"
GLCAVE_DUMP_MASTER="$work/master" timeout 120 "$glcave" record -o "$work/threads.glcs" \
  --frames "$frames" -- "$app" "$frames" "${4:-6000}" ${5:-} >"$work/record.out" 2>"$work/record.err" ||
  { cat "$work/record.err" >&2; fail "glcave record gl_threads failed"; }
grep '^glcave:' "$work/record.err" || true
grep -q 'not streamed' "$work/record.err" && fail "the shim did not stream every call"
n=$(ls "$work/master" | grep -c '^frame_.*\.png$' || true)
[ "$n" -eq "$frames" ] || fail "the master dumped $n of $frames frames"
"$glcave" info "$work/threads.glcs" >"$work/info.out" 2>&1 || { cat "$work/info.out"; fail "glcave info failed"; }
# Hello, Bye and per frame FrameBegin, FrameEnd and its batches: more than one batch a frame
# means frames went out mid-frame (the default QUADS record about 2 MB a frame).
msgs=$(sed -n 's/.* \([0-9]*\) messages$/\1/p' "$work/info.out")
[ -n "$msgs" ] || { cat "$work/info.out"; fail "glcave info gave no message count"; }
if [ "${4:-6000}" -ge 6000 ] && [ "$msgs" -le $((3 * frames + 2)) ]; then
  fail "$msgs messages for $frames frames: no frame was sent mid-frame"
fi
timeout 120 "$glcave" replay "$work/threads.glcs" --dump "$work/replay" \
  >"$work/replay.out" 2>"$work/replay.err" || {
  cat "$work/replay.out" "$work/replay.err" >&2
  fail "glcave replay gl_threads failed"
}
n=$(ls "$work/replay" | grep -c '^frame_.*\.png$' || true)
[ "$n" -eq "$frames" ] || fail "the replay dumped $n of $frames frames"
"$glcave" compare "$work/master" "$work/replay" --max-diff 0 >"$work/compare.out" ||
  { cat "$work/compare.out"; fail "gl_threads: replayed frames differ from the master's"; }
tail -1 "$work/compare.out"
echo "gl_threads: record -> replay $frames/$frames frames equal (RGBA max diff 0)"
