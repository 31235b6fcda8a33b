#!/usr/bin/env bash
# What the stream cannot carry is said, once: `gl_features indirect-client-memory` calls
# glMultiDrawArraysIndirectCount with its commands in client memory (no GL_DRAW_INDIRECT_BUFFER
# bound; Mesa refuses the draw with GL_INVALID_OPERATION, another driver may draw it) every
# frame. Recorded under the shim, the shim must print its one-line notice exactly once, and the
# rest of the stream must still replay (every frame). (The other indirect draws with client
# commands are streamed: e2e.gl_features.indirect-client-commands.)
# Usage: gl_features_unstreamed.sh GLCAVE GL_FEATURES
set -euo pipefail
glcave=$1
app=$2
here=$(dirname "$0")/../e2e
source "$here/lib.sh"
start_xvfb
frames=10
mkdir -p "$work/master" "$work/replay"
GLCAVE_DUMP_MASTER="$work/master" timeout 60 "$glcave" record -o "$work/s.glcs" \
  --frames "$frames" -- "$app" indirect-client-memory "$frames" >"$work/record.out" \
  2>"$work/record.err" || { cat "$work/record.err" >&2; fail "glcave record failed"; }
n=$(grep -c 'an \*IndirectCount draw with its commands in client memory .* is not streamed' \
  "$work/record.err" || true)
[ "$n" -eq 1 ] || { cat "$work/record.err" >&2; fail "the notice came $n times, not once"; }
grep 'not streamed' "$work/record.err"
timeout 60 "$glcave" replay "$work/s.glcs" --dump "$work/replay" >"$work/replay.out" \
  2>"$work/replay.err" || { cat "$work/replay.out" "$work/replay.err" >&2; fail "replay failed"; }
n=$(ls "$work/replay" | grep -c '^frame_.*\.png$' || true)
[ "$n" -eq "$frames" ] || fail "the replay dumped $n of $frames frames"
grep '^gl_features:' "$work/record.err" || true
# Where the master's GL refused the draw, nothing is missing on the slave and the frames are
# equal; where it drew it, they differ (informational).
"$glcave" compare "$work/master" "$work/replay" --max-diff 0 >"$work/compare.out" || true
tail -1 "$work/compare.out"
echo "indirect-client-memory: notice once, $frames/$frames frames replayed"
