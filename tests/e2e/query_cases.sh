#!/usr/bin/env bash
# Queries and transform feedback objects over the stream (docs/gl-stream.md "Queries and
# conditional rendering", issue 3), a slave's frames against the master's (RGB max difference
# 0, alpha ignored), for tests/e2e/query_gles, query_cases and tf_gles:
#   query_gles same-frame|prev-frame   GLES 2.0 EXT/NV spellings of queries and conditional
#                                      rendering, streamed over EGL
#   query_cases dlist|dlist-reuse      query brackets and conditional renders in display lists
#                                      (dlist-reuse: their queries deleted and their names
#                                      given again before the join)
#   query_cases tf-every|tf-once       transform feedback objects whose names differ on a
#                                      late joiner, drawn with glDrawTransformFeedback
#   query_cases tf-separate|tf-skip    ... captured before the join with separate attributes,
#                                      or skipped components, a next buffer and doubles
#   query_cases tf-paused|tf-running   ... a capture paused or running over every frame end
#   tf_gles once|paused                GLES 3.0 captures (read back with glMapBufferRange)
# JOIN stream: a slave from the start, 30 frames. JOIN late: the program runs on, a slave
# joins at frame 10 or later and replays 30 frames; its frames from the (SKIP + 1)-th on must
# equal the master's (SKIP 1 for programs that render on the previous frame's queries: the
# first frame after the join names queries the joiner has not run), and none may fail.
# Usage: query_cases.sh SHIM_SO GLCAVE_SLAVE GLCAVE APP APP_MODE stream|late [SKIP]
set -euo pipefail
shim=$1
slave=$2
glcave=$3
app=$4
app_mode=$5
join=$6
skip_first=${7:-0}
here=$(dirname "$0")
source "$here/lib.sh"
start_xvfb
group=$(run_group 72)
port=$(run_port 47900)
name="$(basename "$app") $app_mode $join"
stream_compare "$name" "$join" "$skip_first" "$app" "$app_mode"
