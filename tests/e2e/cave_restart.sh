#!/usr/bin/env bash
# `glcave run` keeps the CAVE going when a wall's slave dies (issue 9): glxgears on the
# 4-wall CAVE; the front wall's slave is killed (SIGKILL) twice mid-run. glcave run must
# start it again each time; the new slave joins late through the master's state journal and
# the swap-locked frames go on. A reference slave of the front wall (not in the barrier),
# started before the program, replays the whole session: every frame the restarted front
# slaves dumped must equal the reference's (RGB; glxgears has no alpha). The other walls
# must have every frame.
# Usage: cave_restart.sh GLCAVE GLCAVE_SLAVE CONFIG_TEMPLATE
set -euo pipefail
glcave=$1
slave=$2
template=$3
here=$(dirname "$0")
source "$here/lib.sh"
start_xvfb
frames=400
sed -e "s/\"group\": \"[^\"]*\"/\"group\": \"$(run_group 67)\"/" \
  -e "s/\"port\": [0-9]*/\"port\": $(run_port 45200)/" \
  -e 's|"tracker": { "source": "path" }|"tracker": { "source": "fixed", "position": [0, 1.7, 0] }|' \
  "$template" >"$work/cave.json"
"$slave" --name front-ref --config "$work/cave.json" --wall front --dump "$work/ref" \
  --timeout-ms 60000 >"$work/ref.out" 2>"$work/ref.err" &
ref=$!
pids+=("$ref")
# The reference must be listening before the program's first frame, or it joins late itself.
for _ in $(seq 300); do
  grep -q "listening on" "$work/ref.err" 2>/dev/null && break
  kill -0 "$ref" 2>/dev/null || { cat "$work/ref.err"; fail "the reference slave did not start"; }
  sleep 0.1
done
grep -q "listening on" "$work/ref.err" || fail "the reference slave is not listening after 30 s"
"$glcave" run --config "$work/cave.json" --frames "$frames" --dump "$work/dump" -- glxgears \
  >"$work/run.log" 2>&1 &
run=$!
pids+=("$run")
front() { pgrep -f -- "--name front --config $work/cave.json" | head -1; }
for k in 1 2; do
  for _ in $(seq 200); do
    n=$(ls "$work/dump/front" 2>/dev/null | grep -c '^frame_' || true)
    [ "$n" -ge $((k * 100)) ] && break
    sleep 0.1
  done
  p=$(front) || true
  [ -n "$p" ] || { cat "$work/run.log"; fail "no front slave to kill (round $k)"; }
  kill -9 "$p"
  echo "killed the front wall's slave (pid $p) after $n frames"
  # Wait for the new one before the next kill.
  for _ in $(seq 100); do
    q=$(front) || true
    [ -n "$q" ] && [ "$q" != "$p" ] && break
    sleep 0.1
  done
done
wait "$run" || { cat "$work/run.log"; fail "glcave run failed"; }
wait "$ref" || { cat "$work/ref.err"; fail "the reference slave failed"; }
pids=()
grep -E "^glcave run: wall front|^  wall" "$work/run.log"
[ "$(grep -c 'glcave run: wall front died (signal 9): started again' "$work/run.log")" -eq 2 ] ||
  { cat "$work/run.log"; fail "glcave run did not restart the front slave twice"; }
grep -q "wall front    restarted 2 times; joined late at frame [0-9]" "$work/run.log" ||
  fail "the restarted front slave did not join late"
for w in left right floor; do
  n=$(ls "$work/dump/$w" | grep -c '^frame_.*\.png$')
  [ "$n" -eq "$frames" ] || fail "wall $w replayed $n of $frames frames"
done
last=$(printf 'frame_%06d.png' "$frames")
[ -e "$work/dump/front/$last" ] || fail "the restarted front wall did not reach the last frame"
# The front wall's dump has the first slave's frames, then each restarted one's from the
# frame it joined at: all must equal the reference's.
# The reference is not one of the walls the master waits for, so it may itself join a few
# frames late (through the journal): compare from its first frame, which must come well
# before the first kill.
# (sed -n 1p reads the whole listing: with grep -m1, ls could die of SIGPIPE under pipefail.)
first_ref=$(ls "$work/ref" | grep '^frame_.*\.png$' | sed -n '1s/frame_0*\([0-9]*\)\.png/\1/p')
[ -n "$first_ref" ] && [ "$first_ref" -le 50 ] ||
  { cat "$work/ref.err"; fail "the reference slave's first frame is ${first_ref:-none}"; }
[ "$first_ref" -eq 1 ] || echo "the reference joined at frame $first_ref"
mkdir -p "$work/want" "$work/got"
for f in "$work/dump/front"/frame_*.png; do
  b=$(basename "$f")
  k=$(sed 's/frame_0*\([0-9]*\)\.png/\1/' <<<"$b")
  [ "$k" -ge "$first_ref" ] || continue
  ln -s "$work/ref/$b" "$work/want/"
  ln -s "$f" "$work/got/"
done
"$glcave" compare "$work/want" "$work/got" --max-diff 0 --ignore-alpha >"$work/front.compare" ||
  { grep -v ' ok$' "$work/front.compare" | head -5; fail "the front wall's frames differ from the reference's"; }
tail -1 "$work/front.compare"
missing=$((frames - $(ls "$work/dump/front" | grep -c '^frame_.*\.png$')))
echo "front wall: $missing frames not drawn while its slave was down and joining"
echo "cave restart: the front wall's slave died twice, was started again and replayed to frame $frames"
