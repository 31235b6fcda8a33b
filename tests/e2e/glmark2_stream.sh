#!/usr/bin/env bash
# The network path with glmark2: one glmark2 process runs every scene of its default
# benchmark (a new GL context per scene) under the shim (GLCAVE_STREAM=1), streaming over
# loopback multicast (FDP) to a headless glcave-slave (EGL, llvmpipe) that replays and dumps
# every frame; the slave's frames are compared with the master's own (GLCAVE_DUMP_MASTER).
#
# Threshold: max channel difference 0 over R, G, B and A, every frame.
# Usage: glmark2_stream.sh SHIM_SO GLCAVE_SLAVE GLCAVE [DURATION (0.15)] [SIZE (160x120)]
set -euo pipefail
shim=$1
slave=$2
glcave=$3
duration=${4:-0.15}
size=${5:-160x120}
here=$(dirname "$0")
source "$here/lib.sh"
source "$here/glmark2_lib.sh"
command -v glmark2 >/dev/null || skip "glmark2 (glmark2-x11) is not installed"
start_xvfb
group=$(run_group 73)
port=$(run_port 47300)
mkdir -p "$work/master" "$work/front"
timeout 300 "$slave" --name front --group "$group" --port "$port" --interface 127.0.0.1 \
  --dump "$work/front" --timeout-ms 60000 >"$work/front.out" 2>"$work/front.err" &
pids+=($!)
t0=$(date +%s.%N)
GLCAVE_STREAM=1 GLCAVE_GROUP="$group" GLCAVE_PORT="$port" GLCAVE_INTERFACE=127.0.0.1 \
  GLCAVE_EXPECT=front GLCAVE_WAIT_MS=10000 GLCAVE_DUMP_MASTER="$work/master" LD_PRELOAD="$shim" \
  timeout 300 glmark2 -s "$size" -b ":duration=$duration" >"$work/master.out" 2>"$work/master.err" ||
  { cat "$work/master.err" >&2; fail "glmark2 under the shim failed"; }
t1=$(date +%s.%N)
for p in "${pids[@]}"; do wait "$p" || { cat "$work/front.err" >&2; fail "the slave failed"; }; done
pids=()
scenes=$(grep -c '^\[' "$work/master.out" || true)
grep '^glcave:' "$work/master.err"
grep -q "joined within" "$work/master.err" && fail "the slave did not join in time"
grep -q 'not streamed\|not in the GL model' "$work/master.err" && fail "the shim did not stream every call"
line=$(grep '^slave ' "$work/front.out") || fail "the slave printed no summary"
echo "$line"
[ "$(field "$line" failed)" -eq 0 ] || fail "frames failed to replay on the slave"
[ "$(field "$line" bye)" -eq 1 ] || fail "no Bye from the master"
drop_unswapped "$work/master" "$work/front"
n=$(ls "$work/master" | grep -c '^frame_.*\.png$' || true)
"$glcave" compare "$work/master" "$work/front" --max-diff 0 >"$work/compare.out" ||
  { grep -v ' ok$' "$work/compare.out" | head; fail "slave frames differ from the master's"; }
tail -1 "$work/compare.out"
awk -v a="$t0" -v b="$t1" -v f="$n" 'BEGIN { printf "master: %d frames in %.2f s (%.1f fps, with the master dump)\n", f, b - a, f / (b - a) }'
echo "glmark2 stream: $scenes scenes in one process, $n frames, the slave's equal to the master's (RGBA max diff 0)"
