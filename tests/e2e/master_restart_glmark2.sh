#!/usr/bin/env bash
# A master restart in the middle of a glmark2 run (issue 9 "What must be shown" 4): three
# swap-locked glcave-slave --persist (a, b, c) replay glmark2 (several scenes) under the
# shim; the master is killed (SIGKILL: no Bye, a frame cut short) once the slaves have replayed
# KILL_AT frames, and glmark2 is started again at once as a new master (a new FDP session).
# Every slave must notice the new session without being restarted, drop the old state and
# replay the new master's frames from its first: each slave's frames of session 1 must equal
# the first master's, those of session 2 the second master's, every one of them (RGBA max
# channel difference 0). Prints the time from the second master's start to each slave's
# first frame of the new session.
# Usage: master_restart_glmark2.sh SHIM_SO GLCAVE_SLAVE GLCAVE [SCENE_SECONDS (1)] [KILL_AT (60)]
set -euo pipefail
shim=$1
slave=$2
glcave=$3
scene_s=${4:-1}
kill_at=${5:-60}
here=$(dirname "$0")
source "$here/lib.sh"
source "$here/glmark2_lib.sh"
command -v glmark2 >/dev/null || skip "glmark2 (glmark2-x11) is not installed"
start_xvfb
group=$(run_group 75)
port=$(run_port 47500)
slaves="a b c"
for s in $slaves; do
  timeout 240 "$slave" --name "$s" --group "$group" --port "$port" --interface 127.0.0.1 \
    --barrier master,a,b,c --persist --dump "$work/$s" >"$work/$s.out" 2>"$work/$s.err" &
  pids+=($!)
done
args=()
for s in build texture shading:shading=phong buffer ideas desktop; do
  args+=(-b "$s:duration=$scene_s")
done
master() { # master K: glmark2 as master K, its frames dumped to $work/mK; $app is its pid
  mkdir -p "$work/m$1"
  # env execs glmark2 (no timeout in between), so the SIGKILL below hits glmark2 itself.
  env GLCAVE_STREAM=1 GLCAVE_GROUP="$group" GLCAVE_PORT="$port" GLCAVE_INTERFACE=127.0.0.1 \
    GLCAVE_EXPECT=a,b,c GLCAVE_WAIT_MS=20000 GLCAVE_BARRIER=1 GLCAVE_DUMP_MASTER="$work/m$1" \
    LD_PRELOAD="$shim" glmark2 -s 160x120 "${args[@]}" >"$work/m$1.out" 2>"$work/m$1.err" &
  app=$!
}
master 1
m1=$app
pids+=("$m1")
for _ in $(seq 600); do
  n=$(ls "$work/c" 2>/dev/null | grep -c '^frame_' || true)
  [ "$n" -ge "$kill_at" ] && break
  kill -0 "$m1" 2>/dev/null || { tail -5 "$work/m1.err" >&2; fail "the first master ended early"; }
  sleep 0.1
done
[ "$n" -ge "$kill_at" ] || fail "the slaves replayed only $n frames of the first master"
kill -KILL "$m1"
wait "$m1" 2>/dev/null || true
t0=$(date +%s%3N)
master 2
m2=$app
pids+=("$m2")
wait "$m2" || { tail -5 "$work/m2.err" >&2; fail "the second master (glmark2) failed"; }
n2=$(ls "$work/m2" | grep -c '^frame_.*\.png$')
# The slaves end their session 2 at the second master's Bye; wait for the last frame.
for s in $slaves; do
  for _ in $(seq 300); do
    [ "$(ls "$work/$s/session-2" 2>/dev/null | grep -c '^frame_.*\.png$' || true)" -ge "$n2" ] && break
    sleep 0.1
  done
done
sleep 0.5
for s in $slaves; do
  p=${pids[0]}
  pids=("${pids[@]:1}")
  kill -0 "$p" 2>/dev/null || { cat "$work/$s.err" >&2; fail "slave $s exited: it must persist"; }
  kill "$p"
  wait "$p" 2>/dev/null || true
done
pids=()
grep -h '^glcave:' "$work/m2.err" | grep -E 'streamed|frames,' || true
n1=$(ls "$work/m1" | grep -c '^frame_.*\.png$' || true)
m2ms=$(($(date -r "$work/m2/frame_000001.png" +%s%3N) - t0))
echo "master 1: $n1 frames dumped before its SIGKILL; master 2: $n2 frames, its first $m2ms ms after its start"
[ "$n1" -lt $((n2 * 3 / 4)) ] || fail "the first master was not cut short ($n1 frames, a whole run $n2)"
! grep -q 'glcave: streamed' "$work/m1.err" || fail "the first master ended by itself, not by the kill"
for s in $slaves; do
  grep -q "master session [0-9]* replaces [0-9]*: starting over" "$work/$s.err" ||
    { cat "$work/$s.err" >&2; fail "slave $s did not start over in the new session"; }
  # Session 1: every frame the slave replayed (the one cut short by the kill has no complete
  # master dump when the master died before dumping it: only frames the master dumped count).
  mkdir -p "$work/want1-$s" "$work/got1-$s"
  k=0
  for f in "$work/$s"/frame_*.png; do
    b=$(basename "$f")
    [ -e "$work/m1/$b" ] || continue
    ln -s "$work/m1/$b" "$work/want1-$s/"
    ln -s "$f" "$work/got1-$s/"
    k=$((k + 1))
  done
  [ "$k" -ge $((kill_at - 2)) ] || fail "slave $s: only $k frames of session 1"
  "$glcave" compare "$work/want1-$s" "$work/got1-$s" --max-diff 0 >"$work/$s-1.compare" ||
    { grep -v ' ok$' "$work/$s-1.compare" | head -5; fail "slave $s: session 1 differs from the first master"; }
  drop_unswapped "$work/m2" "$work/$s/session-2"
  "$glcave" compare "$work/m2" "$work/$s/session-2" --max-diff 0 >"$work/$s-2.compare" ||
    { grep -v ' ok$' "$work/$s-2.compare" | head -5; fail "slave $s: session 2 differs from the second master"; }
  # sed reads the whole listing: grep -m1 or head would end the pipe early, and ls, with more
  # than 4 KB to write, would die of SIGPIPE (set -o pipefail makes that the status).
  first=$(ls "$work/$s/session-2" | grep '^frame_.*\.png$' | sed -n 1p)
  [ "$first" = frame_000001.png ] || fail "slave $s: session 2 starts at $first, not the first frame"
  ms=$(($(date -r "$work/$s/session-2/$first" +%s%3N) - t0))
  echo "slave $s: session 1 $k frames equal to master 1; session 2 $(ls "$work/$s/session-2" | grep -c '^frame_') frames equal to master 2, its first frame $ms ms after master 2 started"
done
echo "master_restart_glmark2: three swap-locked slaves followed a killed glmark2's successor, pixel-exact"
