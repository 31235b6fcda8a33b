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
net=(--group "$group" --port "$port" --interface 127.0.0.1)
mkdir -p "$work/master" "$work/slave"
env_net=(GLCAVE_STREAM=1 GLCAVE_GROUP="$group" GLCAVE_PORT="$port" GLCAVE_INTERFACE=127.0.0.1)

if [ "$mode" = stream ]; then
  frames=30
  timeout 120 "$slave" --name wall "${net[@]}" --dump "$work/slave" --timeout-ms 20000 \
    >"$work/slave.out" 2>"$work/slave.err" &
  pids+=($!)
  env "${env_net[@]}" GLCAVE_EXPECT=wall GLCAVE_WAIT_MS=10000 GLCAVE_MAX_FRAMES="$frames" \
    GLCAVE_DUMP_MASTER="$work/master" \
    LD_PRELOAD="$shim" timeout 120 "$app" same-frame 1000 >"$work/master.out" \
    2>"$work/master.err" || { cat "$work/master.err" >&2; fail "cond_render under the shim failed"; }
  wait "${pids[0]}" || { cat "$work/slave.err" >&2; fail "the slave failed"; }
  pids=()
  line=$(grep '^slave ' "$work/slave.out") || fail "the slave printed no summary"
  [ "$(field "$line" frames)" -eq "$frames" ] || fail "the slave replayed $(field "$line" frames) of $frames frames"
  [ "$(ls "$work/master" | grep -c "^frame_.*\.png$")" -eq "$frames" ] || fail "the master dumped too few frames"
  [ "$(field "$line" failed)" -eq 0 ] || fail "frames failed to replay"
  "$glcave" compare "$work/master" "$work/slave" --max-diff 0 --ignore-alpha >"$work/compare.out" ||
    { grep -v ' ok$' "$work/compare.out" | head -5; fail "the slave's frames differ from the master's"; }
  echo "cond_render stream: $(tail -1 "$work/compare.out")"
  exit 0
fi

[ "$mode" = late ] || fail "unknown mode '$mode' (stream or late)"
env "${env_net[@]}" GLCAVE_EXPECT=0 GLCAVE_DUMP_MASTER="$work/master" LD_PRELOAD="$shim" \
  timeout 120 "$app" prev-frame 20000 >"$work/master.out" 2>"$work/master.err" &
app_pid=$!
pids+=("$app_pid")
for _ in $(seq 300); do
  [ -e "$work/master/frame_000010.png" ] && break
  sleep 0.05
done
[ -e "$work/master/frame_000010.png" ] || { cat "$work/master.err" >&2; fail "the master did not get to frame 10"; }
"$slave" --name late "${net[@]}" --dump "$work/slave" --frames 30 --timeout-ms 10000 \
  >"$work/slave.out" 2>"$work/slave.err" || { cat "$work/slave.err" >&2; fail "the late slave failed"; }
kill "$app_pid" 2>/dev/null || true
wait "$app_pid" 2>/dev/null || true
pids=()
grep -q 'joined the running session at frame' "$work/slave.err" ||
  { cat "$work/slave.err" >&2; fail "the slave did not join late"; }
line=$(grep '^slave ' "$work/slave.out") || fail "the slave printed no summary"
[ "$(field "$line" failed)" -eq 0 ] || fail "frames failed to replay"
mkdir -p "$work/want" "$work/got"
first=$(ls "$work/slave" | grep '^frame_.*\.png$' | sort | head -1)
[ -n "$first" ] || fail "the late slave dumped no frame"
for f in "$work/slave"/frame_*.png; do
  [ "$(basename "$f")" = "$first" ] && continue  # its queries of the frame before never ran
  [ -e "$work/master/$(basename "$f")" ] || fail "the master has no $(basename "$f")"
  ln -s "$work/master/$(basename "$f")" "$work/want/"
  ln -s "$f" "$work/got/"
done
[ "$(ls "$work/got" | wc -l)" -ge 20 ] || fail "the late slave dumped too few frames"
"$glcave" compare "$work/want" "$work/got" --max-diff 0 --ignore-alpha >"$work/compare.out" ||
  { grep -v ' ok$' "$work/compare.out" | head -5; fail "the late slave's frames differ from the master's"; }
grep -h 'joined the running session' "$work/slave.err"
echo "cond_render late: $(tail -1 "$work/compare.out") (after its first frame $first)"
