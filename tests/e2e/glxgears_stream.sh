#!/usr/bin/env bash
# The network path: glxgears under the shim (GLCAVE_STREAM=1) streams 100 frames over
# loopback multicast (FDP) to two glcave-slave processes that replay them headless (EGL,
# llvmpipe) and dump their frames; each slave's frames are compared with the master's own
# (GLCAVE_DUMP_MASTER). Prints bytes per frame on the wire and fps. Then glxgears streams
# with no slave at all: it must run to the end without waiting (frames are dropped).
#
# Threshold: max channel difference 0 over R, G, B; alpha is not compared (--ignore-alpha)
# because glxgears' visual has no alpha: the master reads 255, the slave keeps the cleared 0.
# Usage: glxgears_stream.sh SHIM_SO GLCAVE_SLAVE GLCAVE
set -euo pipefail
shim=$1
slave=$2
glcave=$3
here=$(dirname "$0")
source "$here/lib.sh"
command -v glxgears >/dev/null || skip "glxgears (mesa-utils) is not installed"
start_xvfb
frames=100
group=$(run_group 71)
port=$(run_port 45710)
net=(--group "$group" --port "$port" --interface 127.0.0.1)
slaves=(front left)
mkdir -p "$work/master"

for s in "${slaves[@]}"; do
  mkdir -p "$work/$s"
  timeout 120 "$slave" --name "$s" "${net[@]}" --dump "$work/$s" --timeout-ms 20000 \
    >"$work/$s.out" 2>"$work/$s.err" &
  pids+=($!)
done

# 1. Two slaves, waited for by name.
t0=$(date +%s.%N)
GLCAVE_STREAM=1 GLCAVE_GROUP="$group" GLCAVE_PORT="$port" GLCAVE_INTERFACE=127.0.0.1 \
  GLCAVE_EXPECT="$(IFS=,; echo "${slaves[*]}")" GLCAVE_WAIT_MS=10000 \
  GLCAVE_MAX_FRAMES="$frames" GLCAVE_DUMP_MASTER="$work/master" LD_PRELOAD="$shim" \
  timeout 120 glxgears >"$work/master.out" 2>"$work/master.err" ||
  { cat "$work/master.err" >&2; fail "glxgears under the shim failed"; }
t1=$(date +%s.%N)
for p in "${pids[@]}"; do wait "$p" || { cat "$work"/*.err >&2; fail "a slave failed"; }; done
pids=()
grep '^glcave:' "$work/master.err"
grep -q "joined within" "$work/master.err" && fail "a slave did not join in time"
awk -v a="$t0" -v b="$t1" -v f="$frames" \
  'BEGIN { printf "master: %d frames in %.2f s wall clock (%.1f fps, with the master dump and the slaves'"'"' wait)\n", f, b - a, f / (b - a) }'
[ "$(ls "$work/master" | grep -c '^frame_.*\.png$')" -eq "$frames" ] || fail "the master dumped too few frames"
for s in "${slaves[@]}"; do
  line=$(grep '^slave ' "$work/$s.out") || fail "$s printed no summary"
  echo "$line"
  [ "$(field "$line" frames)" -eq "$frames" ] || fail "$s replayed $(field "$line" frames) of $frames frames"
  [ "$(field "$line" failed)" -eq 0 ] || fail "$s: frames failed to replay"
  [ "$(field "$line" bye)" -eq 1 ] || fail "$s: no Bye from the master"
  "$glcave" compare "$work/master" "$work/$s" --max-diff 0 --ignore-alpha >"$work/compare-$s.out" ||
    { cat "$work/compare-$s.out"; fail "$s: frames differ from the master's"; }
  echo "$s: $(tail -1 "$work/compare-$s.out")"
done

# 2. No slave: GLCAVE_STREAM=1 with GLCAVE_EXPECT unset. glxgears runs its frames without
# waiting; every message is dropped.
t0=$(date +%s.%N)
GLCAVE_STREAM=1 GLCAVE_GROUP="$group" GLCAVE_PORT="$port" GLCAVE_INTERFACE=127.0.0.1 \
  GLCAVE_MAX_FRAMES="$frames" LD_PRELOAD="$shim" \
  timeout 60 glxgears >"$work/alone.out" 2>"$work/alone.err" ||
  { cat "$work/alone.err" >&2; fail "glxgears streaming to nobody failed"; }
t1=$(date +%s.%N)
line=$(grep 'glcave: streamed' "$work/alone.err") || fail "no stream summary without slaves"
echo "no slave: $line"
awk -v a="$t0" -v b="$t1" 'BEGIN { exit !(b - a < 20) }' || fail "glxgears took over 20 s with no slave"
echo "glxgears stream: ${#slaves[@]} slaves x $frames frames equal to the master's (RGB max diff 0); alone: not blocked"
