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
net=(--group "$group" --port "$port" --interface 127.0.0.1)
mkdir -p "$work/master" "$work/slave"
env_net=(GLCAVE_STREAM=1 GLCAVE_GROUP="$group" GLCAVE_PORT="$port" GLCAVE_INTERFACE=127.0.0.1)
# The program alone first: it needs GL 4.3 (copy_image) or 4.4 (query_buffer).
rc=0
timeout 60 "$app" 2 >"$work/alone.out" 2>&1 || rc=$?
[ "$rc" -eq 3 ] && skip "$(cat "$work/alone.out")"
[ "$rc" -eq 0 ] || { cat "$work/alone.out" >&2; fail "$name alone failed ($rc)"; }

compare() { # WANT GOT WHAT
  "$glcave" compare "$1" "$2" --max-diff 0 --ignore-alpha >"$work/compare.out" ||
    { grep -v ' ok$' "$work/compare.out" | head -5; fail "$3"; }
}

if [ "$mode" = stream ]; then
  frames=30
  timeout 120 "$slave" --name wall "${net[@]}" --dump "$work/slave" --timeout-ms 20000 \
    >"$work/slave.out" 2>"$work/slave.err" &
  pids+=($!)
  env "${env_net[@]}" GLCAVE_EXPECT=wall GLCAVE_WAIT_MS=10000 GLCAVE_MAX_FRAMES="$frames" \
    GLCAVE_DUMP_MASTER="$work/master" \
    LD_PRELOAD="$shim" timeout 120 "$app" 1000 >"$work/master.out" \
    2>"$work/master.err" || { cat "$work/master.err" >&2; fail "$name under the shim failed"; }
  wait "${pids[0]}" || { cat "$work/slave.err" >&2; fail "the slave failed"; }
  pids=()
  line=$(grep '^slave ' "$work/slave.out") || fail "the slave printed no summary"
  [ "$(field "$line" frames)" -eq "$frames" ] ||
    fail "the slave replayed $(field "$line" frames) of $frames frames"
  [ "$(ls "$work/master" | grep -c "^frame_.*\.png$")" -eq "$frames" ] ||
    fail "the master dumped too few frames"
  [ "$(field "$line" failed)" -eq 0 ] || { cat "$work/slave.err" >&2; fail "frames failed to replay"; }
  compare "$work/master" "$work/slave" "the slave's frames differ from the master's"
  echo "$name stream: $(tail -1 "$work/compare.out")"
  exit 0
fi

[ "$mode" = late ] || fail "unknown mode '$mode' (stream or late)"
env "${env_net[@]}" GLCAVE_EXPECT=0 GLCAVE_DUMP_MASTER="$work/master" LD_PRELOAD="$shim" \
  timeout 120 "$app" 20000 >"$work/master.out" 2>"$work/master.err" &
app_pid=$!
pids+=("$app_pid")
for _ in $(seq 300); do
  [ -e "$work/master/frame_000010.png" ] && break
  sleep 0.05
done
[ -e "$work/master/frame_000010.png" ] ||
  { cat "$work/master.err" >&2; fail "the master did not get to frame 10"; }
"$slave" --name late "${net[@]}" --dump "$work/slave" --frames 30 --timeout-ms 10000 \
  >"$work/slave.out" 2>"$work/slave.err" || { cat "$work/slave.err" >&2; fail "the late slave failed"; }
kill "$app_pid" 2>/dev/null || true
wait "$app_pid" 2>/dev/null || true
pids=()
grep -q 'joined the running session at frame' "$work/slave.err" ||
  { cat "$work/slave.err" >&2; fail "the slave did not join late"; }
line=$(grep '^slave ' "$work/slave.out") || fail "the slave printed no summary"
[ "$(field "$line" failed)" -eq 0 ] || { cat "$work/slave.err" >&2; fail "frames failed to replay"; }
mkdir -p "$work/want" "$work/got"
for f in "$work/slave"/frame_*.png; do
  [ -e "$work/master/$(basename "$f")" ] || fail "the master has no $(basename "$f")"
  ln -s "$work/master/$(basename "$f")" "$work/want/"
  ln -s "$f" "$work/got/"
done
[ "$(ls "$work/got" | wc -l)" -ge 20 ] || fail "the late slave dumped too few frames"
compare "$work/want" "$work/got" "the late slave's frames differ from the master's"
grep -h 'joined the running session' "$work/slave.err"
echo "$name late: $(tail -1 "$work/compare.out")"
