#!/usr/bin/env bash
# Object names and query results a slave must make its own (docs/gl-stream.md), with a real
# slave replaying the stream and its frames compared with the master's (RGB max difference
# 0; alpha ignored: the window has none).
# APP tests/apps/copy_image: glCopyImageSubData between textures and renderbuffers. Its names
# are textures or renderbuffers by their targets, which the slave maps: the slave's headless
# display makes two renderbuffers of its own before the program's (so every renderbuffer name
# differs from a first frame on), and a slave joining late never makes the textures and
# renderbuffers the program deleted in frame 2 (so its texture names differ too). Before the
# names were mapped, the slave copied from and into the wrong objects (or none: GL errors).
# APP tests/apps/query_buffer: query results written into a GL_QUERY_BUFFER (glGetQueryObject*
# with an offset, glGetQueryBufferObjectuiv) and drawn with: a shader paints the counts as
# colours, an indirect draw takes its instance count from an any-samples query. The slave
# runs those writes itself, into its own buffer and from its own queries; before, they ran on
# the master only and the slave drew the buffer's initial 0xAB bytes.
# MODE stream: a slave from the start, 30 frames. MODE late (copy_image only): a slave joining
# at frame 10 or later; all its 30 frames must equal the master's (the journal's
# glCopyImageSubData records replay with the names mapped; their destinations are read back).
# Usage: copy_query.sh SHIM_SO GLCAVE_SLAVE GLCAVE APP MODE
set -euo pipefail
shim=$1
slave=$2
glcave=$3
app=$4
mode=$5
name=$(basename "$app")
here=$(dirname "$0")
source "$here/lib.sh"
start_xvfb
group=$(run_group 78)
port=$(run_port 47710)
# The program alone first: it needs GL 4.3 (copy_image) or 4.4 (query_buffer).
rc=0
timeout 60 "$app" 2 >"$work/alone.out" 2>&1 || rc=$?
[ "$rc" -eq 3 ] && skip "$(cat "$work/alone.out")"
[ "$rc" -eq 0 ] || { cat "$work/alone.out" >&2; fail "$name alone failed ($rc)"; }

stream_compare "$name $mode" "$mode" 0 "$app"
