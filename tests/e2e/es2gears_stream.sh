#!/usr/bin/env bash
# The network path with EGL + GLES 2: es2gears_x11 under the shim (GLCAVE_STREAM=1) streams
# 100 frames over loopback multicast (FDP) to a headless glcave-slave, which sees a GLES 2
# ContextCreate and replays into a GLES 2 EGL display; the slave's frames are compared with
# the master's own (GLCAVE_DUMP_MASTER).
#
# Threshold: max channel difference 0 over R, G, B; alpha is not compared (--ignore-alpha),
# as in es2gears_record_replay.sh: the master's window and the slave's framebuffer need not
# agree on alpha.
# Usage: es2gears_stream.sh SHIM_SO GLCAVE_SLAVE GLCAVE
set -euo pipefail
shim=$1
slave=$2
glcave=$3
here=$(dirname "$0")
source "$here/lib.sh"
command -v es2gears_x11 >/dev/null || skip "es2gears_x11 (mesa-utils) is not installed"
start_xvfb
frames=100
group=$(run_group 73)
port=$(run_port 47307)
mkdir -p "$work/master" "$work/front"
timeout 120 "$slave" --name front --group "$group" --port "$port" --interface 127.0.0.1 \
  --dump "$work/front" --timeout-ms 20000 >"$work/front.out" 2>"$work/front.err" &
pids+=($!)
GLCAVE_STREAM=1 GLCAVE_GROUP="$group" GLCAVE_PORT="$port" GLCAVE_INTERFACE=127.0.0.1 \
  GLCAVE_EXPECT=front GLCAVE_WAIT_MS=10000 GLCAVE_MAX_FRAMES="$frames" \
  GLCAVE_DUMP_MASTER="$work/master" LD_PRELOAD="$shim" \
  timeout 120 es2gears_x11 >"$work/master.out" 2>"$work/master.err" ||
  { cat "$work/master.err" >&2; fail "es2gears_x11 under the shim failed"; }
for p in "${pids[@]}"; do wait "$p" || { cat "$work/front.err" >&2; fail "the slave failed"; }; done
pids=()
grep '^glcave:' "$work/master.err"
grep -q "joined within" "$work/master.err" && fail "the slave did not join in time"
grep -q 'not streamed\|not in the GL model' "$work/master.err" && fail "the shim did not stream every call"
line=$(grep '^slave ' "$work/front.out") || fail "the slave printed no summary"
echo "$line"
[ "$(field "$line" frames)" -eq "$frames" ] || fail "the slave replayed $(field "$line" frames) of $frames frames"
[ "$(field "$line" failed)" -eq 0 ] || fail "frames failed to replay on the slave"
[ "$(field "$line" bye)" -eq 1 ] || fail "no Bye from the master"
[ "$(ls "$work/master" | grep -c '^frame_.*\.png$')" -eq "$frames" ] || fail "the master dumped too few frames"
"$glcave" compare "$work/master" "$work/front" --max-diff 0 --ignore-alpha >"$work/compare.out" ||
  { grep -v ' ok$' "$work/compare.out" | head; fail "slave frames differ from the master's"; }
tail -1 "$work/compare.out"
echo "es2gears stream: $frames/$frames slave frames equal to the master's (RGB max diff 0)"
