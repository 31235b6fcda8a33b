#!/usr/bin/env bash
# A master that restarts (issue 9): one glcave-slave --persist replays
#   1. glxgears under the shim, killed with SIGKILL mid-run (no Bye, a frame cut short),
#   2. then cave_lines started as a new master (a new FDP session, a different program),
#   3. then, after cave_lines' Bye, glxgears again,
# without being restarted. The slave must notice each new session, drop the old GL state and
# replay the new program's frames equal to that master's own (GLCAVE_DUMP_MASTER).
# Usage: master_restart.sh SHIM_SO GLCAVE_SLAVE GLCAVE CAVE_LINES
set -euo pipefail
shim=$1
slave=$2
glcave=$3
app=$4
here=$(dirname "$0")
source "$here/lib.sh"
command -v glxgears >/dev/null || skip "glxgears (mesa-utils) is not installed"
start_xvfb
group=$(run_group 72)
port=$(run_port 45810)
net=(--group "$group" --port "$port" --interface 127.0.0.1)
master_env=(GLCAVE_STREAM=1 GLCAVE_GROUP="$group" GLCAVE_PORT="$port" GLCAVE_INTERFACE=127.0.0.1
  GLCAVE_EXPECT=front GLCAVE_WAIT_MS=20000 LD_PRELOAD="$shim")

timeout 180 "$slave" --name front "${net[@]}" --persist --dump "$work/slave" \
  >"$work/slave.out" 2>"$work/slave.err" &
slave_pid=$!
pids+=("$slave_pid")

# 1. glxgears, killed once the slave has replayed 20 of its frames.
env "${master_env[@]}" GLCAVE_MAX_FRAMES=100000 glxgears >"$work/m1.out" 2>"$work/m1.err" &
m1=$!
pids+=("$m1")
for _ in $(seq 300); do
  [ "$(ls "$work/slave" 2>/dev/null | grep -c '^frame_')" -ge 20 ] && break
  sleep 0.1
done
[ "$(ls "$work/slave" | grep -c '^frame_')" -ge 20 ] || { cat "$work/slave.err"; fail "the slave did not replay glxgears"; }
kill -KILL "$m1"
wait "$m1" 2>/dev/null || true

# 2. A new master: cave_lines, 5 frames, its own frames dumped.
mkdir -p "$work/m2"
env "${master_env[@]}" GLCAVE_DUMP_MASTER="$work/m2" GLCAVE_MAX_FRAMES=5 timeout 60 "$app" 5 \
  >"$work/m2.out" 2>"$work/m2.err" || { cat "$work/m2.err"; fail "cave_lines as the second master failed"; }
# 3. After its Bye, glxgears again for 10 frames.
mkdir -p "$work/m3"
env "${master_env[@]}" GLCAVE_DUMP_MASTER="$work/m3" GLCAVE_MAX_FRAMES=10 timeout 60 glxgears \
  >"$work/m3.out" 2>"$work/m3.err" || { cat "$work/m3.err"; fail "glxgears as the third master failed"; }
sleep 1
kill -0 "$slave_pid" 2>/dev/null || { cat "$work/slave.err"; fail "the --persist slave exited"; }
kill "$slave_pid"
wait "$slave_pid" 2>/dev/null || true

cat "$work/slave.err" | grep -E 'starting over|session' || true
# Once for the new master after the kill, once after each Bye (cave_lines, glxgears).
[ "$(grep -c 'starting over' "$work/slave.err")" -eq 3 ] || fail "the slave did not start over three times"
grep -q "fdp: session .* is over" "$work/slave.err" || fail "the slave did not report the old session's end"
for k in 2 3; do
  echo -n "session $k: "
  "$glcave" compare "$work/m$k" "$work/slave/session-$k" --max-diff 0 --ignore-alpha | tail -1
  [ "${PIPESTATUS[0]}" -eq 0 ] || fail "session $k: the slave's frames differ from that master's"
done
echo "master_restart: one slave followed a killed master's successor and the next program, pixel-exact"
