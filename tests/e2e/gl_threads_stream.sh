#!/usr/bin/env bash
# tests/apps/gl_threads streamed (its three threads recording at once) to two slaves,
# swap-locked: a from the start, b started once the master has swapped LATE frames, so b joins
# through the state journal, which the shim feeds in the stream's order. Every frame each slave
# dumped must equal the master's (RGBA max channel difference 0).
# Usage: gl_threads_stream.sh SHIM_SO GLCAVE_SLAVE GLCAVE GL_THREADS [FRAMES (40)] [LATE (10)]
# Network: loopback, port 47300 + 2 * (PID % 45) and the next one (the journal), group
# 239.255.73.(10 + PID % 200).
set -euo pipefail
shim=$1
slave=$2
glcave=$3
app=$4
frames=${5:-40}
late=${6:-10}
here=$(dirname "$0")
source "$here/lib.sh"
start_xvfb
group="239.255.73.$((10 + $$ % 200))"
port=$((47300 + 2 * ($$ % 45)))
mkdir -p "$work/master"
started=
start_slave() { # start_slave NAME: sets $started to its pid
  mkdir -p "$work/$1"
  "$slave" --name "$1" --group "$group" --port "$port" --interface 127.0.0.1 \
    --barrier master,a,b --dump "$work/$1" --timeout-ms 20000 \
    >"$work/$1.out" 2>"$work/$1.err" &
  started=$!
  pids+=("$started")
}
start_slave a
a=$started
GLCAVE_STREAM=1 GLCAVE_GROUP="$group" GLCAVE_PORT="$port" GLCAVE_INTERFACE=127.0.0.1 \
  GLCAVE_EXPECT=a,b GLCAVE_WAIT_MS=1000 GLCAVE_BARRIER=1 GLCAVE_DUMP_MASTER="$work/master" \
  LD_PRELOAD="$shim" timeout 150 "$app" "$frames" \
  >"$work/master.out" 2>"$work/master.err" &
prog=$!
pids+=("$prog")
for _ in $(seq 600); do
  [ -e "$work/master/$(printf 'frame_%06d.png' "$late")" ] && break
  kill -0 "$prog" 2>/dev/null || break
  sleep 0.1
done
start_slave b
b=$started
wait "$prog" || { tail -5 "$work/master.err" >&2; fail "gl_threads under the shim failed"; }
for p in "$a" "$b"; do wait "$p" || true; done
pids=()
grep '^glcave:' "$work/master.err" || true
grep -q 'not streamed' "$work/master.err" && fail "the shim did not stream every call"
nm=$(ls "$work/master" | grep -c '^frame_.*\.png$')
[ "$nm" -eq "$frames" ] || fail "the master dumped $nm of $frames frames"
for d in a b; do
  line=$(grep '^slave ' "$work/$d.out" || true)
  [ -n "$line" ] || { cat "$work/$d.err" >&2; fail "$d printed no summary"; }
  [ "$(field "$line" failed)" -eq 0 ] || fail "$d: frames failed to replay"
  rm -f "$work/$d/$(printf 'frame_%06d.png' $((nm + 1)))"
  n=$(ls "$work/$d" | grep -c '^frame_.*\.png$' || true)
  [ "$n" -gt 0 ] || { cat "$work/$d.err" >&2; fail "$d dumped no frame"; }
  if [ "$d" = b ]; then
    grep -q 'joined the running session at frame' "$work/b.err" ||
      { cat "$work/b.err" >&2; fail "b did not join late through the journal"; }
  fi
  mkdir -p "$work/want-$d"
  for f in "$work/$d"/frame_*.png; do ln -s "$work/master/$(basename "$f")" "$work/want-$d/"; done
  "$glcave" compare "$work/want-$d" "$work/$d" --max-diff 0 >"$work/$d.compare" ||
    { grep -v ' ok$' "$work/$d.compare" | head -5; fail "$d: frames differ from the master's"; }
  echo "$d: $n frames from $(ls "$work/$d" | sed -n 1p) equal to the master"
done
grep -h 'joined the running session' "$work/b.err"
echo "gl_threads stream: a from the start and b joining late replayed equal to the master"
