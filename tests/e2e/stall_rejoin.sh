#!/usr/bin/env bash
# A wall that stalls and comes back (issue 9): glmark2 under the shim, swap-locked with one
# slave; the slave is stopped (SIGSTOP) for STALL seconds, so the master drops it from the
# swap barrier and the stream and runs alone, then continued (SIGCONT). The master keeps
# streaming (slaves were there before) and reads the Readys that come in while no wall is
# live, so the slave comes back: into the FDP window when it still has everything to repair
# ("is back at seq"), or else it learns it lost data for good and rebuilds its state from
# the journal ("rejoins=" in its summary). Either way the master must take it back into the
# barrier, and every frame the slave dumped must equal the master's.
# Usage: stall_rejoin.sh SHIM_SO GLCAVE_SLAVE GLCAVE [STALL (3)]
set -euo pipefail
shim=$1
slave=$2
glcave=$3
stall=${4:-3}
here=$(dirname "$0")
source "$here/lib.sh"
command -v glmark2 >/dev/null || skip "glmark2 (glmark2-x11) is not installed"
start_xvfb
group=$(run_group 77)
port=$(run_port 47700)
mkdir -p "$work/master" "$work/a"
"$slave" --name a --group "$group" --port "$port" --interface 127.0.0.1 --barrier master,a \
  --dump "$work/a" --timeout-ms 20000 >"$work/a.out" 2>"$work/a.err" &
a=$!
pids+=("$a")
GLCAVE_STREAM=1 GLCAVE_GROUP="$group" GLCAVE_PORT="$port" GLCAVE_INTERFACE=127.0.0.1 \
  GLCAVE_EXPECT=a GLCAVE_WAIT_MS=10000 GLCAVE_BARRIER=1 GLCAVE_DUMP_MASTER="$work/master" \
  LD_PRELOAD="$shim" timeout 120 glmark2 -s 120x90 -b texture:duration=$((stall + 5)) \
  >"$work/master.out" 2>"$work/master.err" &
app=$!
pids+=("$app")
for _ in $(seq 300); do
  [ -e "$work/master/frame_000030.png" ] && break
  sleep 0.1
done
kill -STOP "$a"
sleep "$stall"
kill -CONT "$a"
wait "$app" || { tail -5 "$work/master.err" >&2; fail "glmark2 under the shim failed"; }
wait "$a" || { cat "$work/a.err" >&2; fail "the slave failed"; }
pids=()
grep -h '^glcave: node\|^glcave: fdp: receiver\|^glcave: journal' "$work/master.err"
grep -q 'node a rejoined the swap barrier' "$work/master.err" ||
  fail "the master never took the slave back into the barrier"
line=$(grep '^slave ' "$work/a.out")
grep -q "receiver 'a' is back at seq" "$work/master.err" || [ "$(field "$line" rejoins)" -ge 1 ] ||
  { cat "$work/a.err" >&2; fail "the slave came back neither into the window nor through the journal"; }
nm=$(ls "$work/master" | grep -c '^frame_.*\.png$')
rm -f "$work/a/$(printf 'frame_%06d.png' $((nm + 1)))"
mkdir -p "$work/want"
for f in "$work/a"/frame_*.png; do ln -s "$work/master/$(basename "$f")" "$work/want/"; done
"$glcave" compare "$work/want" "$work/a" --max-diff 0 >"$work/compare.out" ||
  { grep -v ' ok$' "$work/compare.out" | head -5; fail "the slave's frames differ from the master's"; }
echo "stall_rejoin: stopped $stall s; state rebuilt $(field "$line" rejoins) times; $(tail -1 "$work/compare.out" | cut -d' ' -f1-3) of $nm master frames"
