#!/usr/bin/env bash
# Late join and restarts (issue 9): one glmark2 process runs many scenes (objects made and
# deleted as scenes change, a new context per scene) under the shim, swap-locked with three
# slaves a, b, c (GLCAVE_BARRIER=1, all three named). a runs from the start; b starts LATE
# seconds after the program; c is killed (SIGKILL) twice during the run and started again
# each time. b and the restarted c join late: they fetch the master's state journal and
# replay from the frame after it. Every frame each slave dumped must equal the master's
# (RGBA max channel difference 0), and each late join prints the time from its process
# start to its first correct frame (first_frame_ms) and the journal's size.
# LATE counts from the master's first frame (its start waits up to 1 s for the three, then its
# first frame up to 5 s for b, the barrier's first-frame timeout). The kills of c follow at a
# quarter and a half of the scenes' run after b's start.
# Usage: late_join.sh SHIM_SO GLCAVE_SLAVE GLCAVE [SCENE_SECONDS (0.8)] [LATE (6)]
set -euo pipefail
shim=$1
slave=$2
glcave=$3
scene_s=${4:-0.8}
late=${5:-6}
here=$(dirname "$0")
source "$here/lib.sh"
source "$here/glmark2_lib.sh"
command -v glmark2 >/dev/null || skip "glmark2 (glmark2-x11) is not installed"
start_xvfb
group=$(run_group 74)
port=$(run_port 47400)
mkdir -p "$work/master"

started=
start_slave() { # start_slave NAME DUMP: sets $started to its pid
  mkdir -p "$work/$2"
  date +%s%3N >"$work/$2.t0"
  "$slave" --name "$1" --group "$group" --port "$port" --interface 127.0.0.1 \
    --barrier master,a,b,c --dump "$work/$2" --timeout-ms 20000 \
    >"$work/$2.out" 2>"$work/$2.err" &
  started=$!
  pids+=("$started")
}
start_slave a a
a=$started
start_slave c c0
c=$started
args=()
for s in build texture desktop shading:shading=phong bump:bump-render=normals effect2d pulsar \
  buffer ideas jellyfish conditionals function loop; do
  args+=(-b "$s:duration=$scene_s")
done
t0=$(date +%s.%N)
GLCAVE_STREAM=1 GLCAVE_GROUP="$group" GLCAVE_PORT="$port" GLCAVE_INTERFACE=127.0.0.1 \
  GLCAVE_EXPECT=a,b,c GLCAVE_WAIT_MS=1000 GLCAVE_BARRIER=1 GLCAVE_DUMP_MASTER="$work/master" \
  LD_PRELOAD="$shim" timeout 300 glmark2 -s 160x120 "${args[@]}" \
  >"$work/master.out" 2>"$work/master.err" &
app=$!
pids+=("$app")
# c dies twice, at 1/4 and 1/2 of the run after b's start, and is started again at once.
run_s=$(awk -v n=13 -v s="$scene_s" 'BEGIN { print n * s }')
for _ in $(seq 300); do
  [ -e "$work/master/frame_000001.png" ] && break
  sleep 0.1
done
sleep "$late"
start_slave b b
b=$started
for k in 1 2; do
  sleep "$(awk -v r="$run_s" 'BEGIN { print r / 4 }')"
  # The c about to die has replayed a frame (on a loaded machine a restarted one can need
  # longer than the quarter run to join).
  for _ in $(seq 200); do
    [ -n "$(ls "$work/c$((k - 1))")" ] && break
    sleep 0.1
  done
  kill -0 "$app" 2>/dev/null || fail "glmark2 ended before c was killed a ${k}th time"
  kill -9 "$c"
  wait "$c" 2>/dev/null || true
  start_slave c "c$k"
  c=$started
done
wait "$app" || { tail -5 "$work/master.err" >&2; fail "glmark2 under the shim failed"; }
t1=$(date +%s.%N)
for p in "$a" "$b" "$c"; do wait "$p" || true; done
pids=()
grep '^glcave:' "$work/master.err"
nm=$(ls "$work/master" | grep -c '^frame_.*\.png$')
echo "master: $nm frames in $(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }') s"
for d in a b c0 c1 c2; do
  line=$(grep '^slave ' "$work/$d.out" || true)
  rm -f "$work/$d/$(printf 'frame_%06d.png' $((nm + 1)))"  # the frame never swapped at exit
  n=$(ls "$work/$d" | grep -c '^frame_.*\.png$' || true)
  if [ "$d" = c0 ] || [ "$d" = c1 ]; then
    # Killed: no summary line; its frames must still be right.
    [ "$n" -gt 0 ] || fail "$d dumped no frame before it was killed"
  else
    [ -n "$line" ] || { cat "$work/$d.err" >&2; fail "$d printed no summary"; }
    [ "$(field "$line" failed)" -eq 0 ] || fail "$d: frames failed to replay"
    [ "$(field "$line" decode_errors)" -eq 0 ] || { cat "$work/$d.err" >&2; fail "$d: decode errors"; }
  fi
  if [ "$d" != a ] && [ "$d" != c0 ]; then
    grep -q 'joined the running session at frame' "$work/$d.err" ||
      { cat "$work/$d.err" >&2; fail "$d did not join late through the journal"; }
  fi
  mkdir -p "$work/want-$d"
  for f in "$work/$d"/frame_*.png; do ln -s "$work/master/$(basename "$f")" "$work/want-$d/"; done
  "$glcave" compare "$work/want-$d" "$work/$d" --max-diff 0 >"$work/$d.compare" ||
    { grep -v ' ok$' "$work/$d.compare" | head -5; fail "$d: frames differ from the master's"; }
  first=$(ls "$work/$d" | grep '^frame_' | sed -n 1p)
  # The killed c1 printed no summary: the time from its start to its first dump's file instead.
  extra=
  [ "$d" = c1 ] && extra=": first frame dumped $(($(date -r "$work/$d/$first" +%s%3N) - $(cat "$work/$d.t0"))) ms after its start"
  printf '%-3s %5d frames from %s equal to the master%s%s\n' "$d" "$n" "$first" "$extra" \
    "$([ -n "$line" ] && echo ": $(echo "$line" | grep -o 'first_frame_ms=[0-9-]*\|joined_at_frame=[0-9]*\|journal_bytes=[0-9]*\|journal_wire_bytes=[0-9]*\|join_ms=[0-9]*' | tr '\n' ' ')")"
done
grep -h 'joined the running session' "$work"/b.err "$work"/c1.err "$work"/c2.err
grep -q 'rejoined the swap barrier' "$work/master.err" ||
  echo "(the master's barrier reported no rejoin: the restarted slaves caught up before a drop)"
echo "late join: b (started ${late} s late) and c (killed twice) replayed equal to the master"
