#!/usr/bin/env bash
# A cheap master's query results (GLCAVE_CHEAP=1, docs/gl-stream.md "Cheap master"):
# tests/apps/query_buffer print, 16 frames under the shim streaming (no slave needed), prints
# what glGetQueryObjectuiv into its memory returns for a box the occluder hides in frames
# where f % 8 == 7 (GL_SAMPLES_PASSED and GL_ANY_SAMPLES_PASSED) and a visible box. A normal
# master answers the scene's counts (the hidden box 0 samples and "none passed" in frames 7
# and 15, the visible box fewer than the window's 4096 pixels). A cheap master runs no draws;
# it must answer "visible": any-samples 1 and samples the viewport's 64 x 64 = 4096 in every
# frame, and warn once (one line) that query results count no draw.
# Usage: cheap_query.sh SHIM_SO QUERY_BUFFER
set -euo pipefail
shim=$1
app=$2
here=$(dirname "$0")
source "$here/lib.sh"
start_xvfb
group=$(run_group 75)
port=$(run_port 46300)
frames=16
rc=0
timeout 60 "$app" 2 >"$work/alone.out" 2>&1 || rc=$?
[ "$rc" -eq 3 ] && skip "$(cat "$work/alone.out")"
[ "$rc" -eq 0 ] || { cat "$work/alone.out" >&2; fail "query_buffer alone failed ($rc)"; }
run() {  # run NAME CHEAP
  GLCAVE_STREAM=1 GLCAVE_GROUP="$group" GLCAVE_PORT="$port" GLCAVE_INTERFACE=127.0.0.1 \
    GLCAVE_EXPECT=0 GLCAVE_CHEAP="$2" LD_PRELOAD="$shim" timeout 60 "$app" "$frames" print \
    >"$work/$1.out" 2>"$work/$1.err" || { cat "$work/$1.err" >&2; fail "$1: query_buffer failed"; }
  [ "$(grep -c '^frame ' "$work/$1.out")" -eq "$frames" ] || fail "$1: not $frames frames printed"
}
warning='cheap master: the program reads query results'
run normal 0
run cheap 1
sed -n 8p "$work/normal.out" | sed 's/^/normal: /'
sed -n 8p "$work/cheap.out" | sed 's/^/cheap:  /'
grep -q "$warning" "$work/normal.err" && fail "a normal master warned about query results"
awk '/^frame/ && (($2 + 0) % 8 == 7) != ($4 == 0 && $8 == 0) { bad = 1 }
     /^frame/ && ($6 == 0 || $6 >= 4096) { bad = 1 } END { exit bad }' "$work/normal.out" ||
  fail "a normal master's counts do not follow the scene: $(head -8 "$work/normal.out" | tr '\n' ' ')"
[ "$(grep -c "$warning" "$work/cheap.err")" -eq 1 ] ||
  { cat "$work/cheap.err" >&2; fail "a cheap master did not warn exactly once"; }
awk '/^frame/ && !($4 == 4096 && $6 == 4096 && $8 == 1) { bad = 1 } END { exit bad }' \
  "$work/cheap.out" || fail "a cheap master's answers are not 'visible': $(grep -m1 . "$work/cheap.out")"
echo "cheap_query: a cheap master answers every occlusion query 'visible' (4096 samples, any 1), warned once"
