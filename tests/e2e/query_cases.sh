#!/usr/bin/env bash
# Queries and transform feedback objects over the stream (docs/gl-stream.md "Queries and
# conditional rendering", issue 3), a slave's frames against the master's (RGB max difference
# 0, alpha ignored), for tests/e2e/query_gles and tests/e2e/query_cases:
#   query_gles same-frame|prev-frame   GLES 2.0 EXT/NV spellings of queries and conditional
#                                      rendering, streamed over EGL
#   query_cases dlist                  query brackets and conditional renders in display lists
#   query_cases tf-every|tf-once       transform feedback objects whose names differ on a
#                                      late joiner, drawn with glDrawTransformFeedback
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
net=(--group "$group" --port "$port" --interface 127.0.0.1)
mkdir -p "$work/master" "$work/slave"
env_net=(GLCAVE_STREAM=1 GLCAVE_GROUP="$group" GLCAVE_PORT="$port" GLCAVE_INTERFACE=127.0.0.1)
name="$(basename "$app") $app_mode $join"

if [ "$join" = stream ]; then
  frames=30
  timeout 120 "$slave" --name wall "${net[@]}" --dump "$work/slave" --timeout-ms 20000 \
    >"$work/slave.out" 2>"$work/slave.err" &
  pids+=($!)
  env "${env_net[@]}" GLCAVE_EXPECT=wall GLCAVE_WAIT_MS=10000 GLCAVE_MAX_FRAMES="$frames" \
    GLCAVE_DUMP_MASTER="$work/master" LD_PRELOAD="$shim" timeout 120 "$app" "$app_mode" 1000 \
    >"$work/master.out" 2>"$work/master.err" ||
    { cat "$work/master.err" >&2; fail "$name: the program under the shim failed"; }
  wait "${pids[0]}" || { cat "$work/slave.err" >&2; fail "$name: the slave failed"; }
  pids=()
  line=$(grep '^slave ' "$work/slave.out") || fail "$name: the slave printed no summary"
  [ "$(field "$line" frames)" -eq "$frames" ] ||
    fail "$name: the slave replayed $(field "$line" frames) of $frames frames"
  [ "$(ls "$work/master" | grep -c "^frame_.*\.png$")" -eq "$frames" ] ||
    fail "$name: the master dumped too few frames"
  [ "$(field "$line" failed)" -eq 0 ] || fail "$name: frames failed to replay"
  "$glcave" compare "$work/master" "$work/slave" --max-diff 0 --ignore-alpha >"$work/compare.out" ||
    { grep -v ' ok$' "$work/compare.out" | head -5; fail "$name: the slave's frames differ from the master's"; }
  echo "$name: $(tail -1 "$work/compare.out")"
  exit 0
fi

[ "$join" = late ] || fail "unknown JOIN '$join' (stream or late)"
env "${env_net[@]}" GLCAVE_EXPECT=0 GLCAVE_DUMP_MASTER="$work/master" LD_PRELOAD="$shim" \
  timeout 120 "$app" "$app_mode" 20000 >"$work/master.out" 2>"$work/master.err" &
app_pid=$!
pids+=("$app_pid")
for _ in $(seq 300); do
  [ -e "$work/master/frame_000010.png" ] && break
  sleep 0.05
done
[ -e "$work/master/frame_000010.png" ] ||
  { cat "$work/master.err" >&2; fail "$name: the master did not get to frame 10"; }
"$slave" --name late "${net[@]}" --dump "$work/slave" --frames 30 --timeout-ms 10000 \
  >"$work/slave.out" 2>"$work/slave.err" || { cat "$work/slave.err" >&2; fail "$name: the late slave failed"; }
kill "$app_pid" 2>/dev/null || true
wait "$app_pid" 2>/dev/null || true
pids=()
grep -q 'joined the running session at frame' "$work/slave.err" ||
  { cat "$work/slave.err" >&2; fail "$name: the slave did not join late"; }
line=$(grep '^slave ' "$work/slave.out") || fail "$name: the slave printed no summary"
[ "$(field "$line" failed)" -eq 0 ] || fail "$name: frames failed to replay"
mkdir -p "$work/want" "$work/got"
n=0
for f in $(ls "$work/slave" | grep '^frame_.*\.png$' | sort); do
  n=$((n + 1))
  [ "$n" -le "$skip_first" ] && continue
  [ -e "$work/master/$f" ] || fail "$name: the master has no $f"
  ln -s "$work/master/$f" "$work/want/"
  ln -s "$work/slave/$f" "$work/got/"
done
[ "$(ls "$work/got" | wc -l)" -ge 20 ] || fail "$name: the late slave dumped too few frames"
"$glcave" compare "$work/want" "$work/got" --max-diff 0 --ignore-alpha >"$work/compare.out" ||
  { grep -v ' ok$' "$work/compare.out" | head -5; fail "$name: the late slave's frames differ from the master's"; }
grep -h 'joined the running session' "$work/slave.err"
echo "$name: $(tail -1 "$work/compare.out") (after the first $skip_first)"
