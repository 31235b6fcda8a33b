#!/usr/bin/env bash
# Occlusion queries and conditional rendering over the stream (docs/gl-stream.md "Queries"):
# tests/e2e/cond_render draws an occluder, queries a hidden and a visible object's bounding
# boxes, and draws a red and a green square on top inside glBeginConditionalRender on them.
# Query objects are streamed with their names mapped, so a slave runs the queries itself
# and its frames (replayed with the master's own view) must equal the master's: RGB max
# difference 0 (alpha ignored: the window has none). Before queries were streamed every
# slave's glBeginConditionalRender named no object and the red square showed on every frame.
# MODE stream (e2e.cond_render_stream): same-frame queries, a slave from the start.
# MODE late (e2e.cond_render_late): prev-frame queries (each frame draws on the last frame's
# results), a slave joining at frame 10 or later: its first frame's conditional renders name
# queries it has not run (a GL error, the squares drawn unconditionally), so from its second
# frame on its frames must equal the master's and no frame may fail to replay.
# Usage: cond_render.sh SHIM_SO GLCAVE_SLAVE GLCAVE COND_RENDER MODE
set -euo pipefail
shim=$1
slave=$2
glcave=$3
app=$4
mode=$5
here=$(dirname "$0")
source "$here/lib.sh"
start_xvfb
group=$(run_group 77)
port=$(run_port 47700)
case "$mode" in
  stream) stream_compare "cond_render stream" stream 0 "$app" same-frame ;;
  late) stream_compare "cond_render late" late 1 "$app" prev-frame ;;
  *) fail "unknown mode '$mode' (stream or late)" ;;
esac
