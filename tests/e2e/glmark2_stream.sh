#!/usr/bin/env bash
# The network path with glmark2: glmark2 under the shim (GLCAVE_STREAM=1) streams over
# loopback multicast (FDP) to a headless glcave-slave (EGL, llvmpipe) that replays and dumps
# every frame; the slave's frames are compared with the master's own (GLCAVE_DUMP_MASTER).
#
# MIN_FRAMES 0 (CTest): one glmark2 process runs every scene of its default benchmark (a new
# GL context per scene) for DURATION seconds each. MIN_FRAMES > 0: one glmark2 process and
# one slave per scene, a scene with fewer than MIN_FRAMES frames run again for long enough.
#
# Threshold: max channel difference 0 over R, G, B and A, every frame.
# Usage: glmark2_stream.sh SHIM_SO GLCAVE_SLAVE GLCAVE [DURATION (0.15)] [MIN_FRAMES (0)] [SIZE (160x120)]
set -euo pipefail
shim=$1
slave=$2
glcave=$3
duration=${4:-0.15}
min_frames=${5:-0}
size=${6:-160x120}
here=$(dirname "$0")
source "$here/lib.sh"
source "$here/glmark2_lib.sh"
command -v glmark2 >/dev/null || skip "glmark2 (glmark2-x11) is not installed"
start_xvfb
group=$(run_group 73)
port0=$(run_port 47300)
echo 0 >"$work/runs"

# stream BENCHMARK DIR: glmark2 -b BENCHMARK streamed to one slave; prints the frame count.
stream() {
  local b=$1 d=$2 p line port
  # A port of its own per run (of the 7 of this test's slot; a file counts the runs, as this
  # runs in a subshell): nothing of the last run can reach this one.
  runs=$(cat "$work/runs")
  echo $((runs + 1)) >"$work/runs"
  port=$((port0 + runs % 7))
  rm -rf "$d" && mkdir -p "$d/master" "$d/front"
  timeout 300 "$slave" --name front --group "$group" --port "$port" --interface 127.0.0.1 \
    --dump "$d/front" --timeout-ms 60000 >"$d/front.out" 2>"$d/front.err" &
  p=$!
  pids+=($p)
  GLCAVE_STREAM=1 GLCAVE_GROUP="$group" GLCAVE_PORT="$port" GLCAVE_INTERFACE=127.0.0.1 \
    GLCAVE_EXPECT=front GLCAVE_WAIT_MS=10000 GLCAVE_DUMP_MASTER="$d/master" LD_PRELOAD="$shim" \
    timeout 300 glmark2 -s "$size" -b "$b" >"$d/master.out" 2>"$d/master.err" ||
    { cat "$d/master.err" >&2; fail "$b: glmark2 under the shim failed"; }
  wait "$p" || { cat "$d/front.err" >&2; fail "$b: the slave failed"; }
  pids=()
  grep -q "joined within" "$d/master.err" && fail "$b: the slave did not join in time"
  grep -q 'not streamed\|not in the GL model' "$d/master.err" &&
    { grep '^glcave:' "$d/master.err" >&2; fail "$b: the shim did not stream every call"; }
  line=$(grep '^slave ' "$d/front.out") || fail "$b: the slave printed no summary"
  [ "$(field "$line" failed)" -eq 0 ] || fail "$b: frames failed to replay on the slave"
  [ "$(field "$line" bye)" -eq 1 ] || fail "$b: no Bye from the master"
  drop_unswapped "$d/master" "$d/front"
  "$glcave" compare "$d/master" "$d/front" --max-diff 0 >"$d/compare.out" ||
    { grep -v ' ok$' "$d/compare.out" | head >&2; fail "$b: slave frames differ from the master's"; }
  ls "$d/master" | grep -c '^frame_.*\.png$' || true
}

if [ "$min_frames" -eq 0 ]; then
  t0=$(date +%s.%N)
  n=$(stream ":duration=$duration" "$work/all")
  t1=$(date +%s.%N)
  scenes=$(grep -c '^\[' "$work/all/master.out" || true)
  grep '^glcave:' "$work/all/master.err"
  grep '^slave ' "$work/all/front.out"
  tail -1 "$work/all/compare.out"
  awk -v a="$t0" -v b="$t1" -v f="$n" 'BEGIN { printf "master: %d frames in %.2f s (%.1f fps, with the master dump and the slave start)\n", f, b - a, f / (b - a) }'
  echo "glmark2 stream: $scenes scenes in one process, $n frames, the slave's equal to the master's (RGBA max diff 0)"
  exit 0
fi

mapfile -t scenes < <(glmark2_scenes)
[ "${#scenes[@]}" -gt 0 ] || fail "glmark2 listed no default scenes"
total=0
for scene in "${scenes[@]}"; do
  d=$duration
  n=$(stream "$scene:duration=$d" "$work/scene")
  for _ in 1 2 3; do # too few frames: again, for as long as the last rate says it needs
    [ "$n" -lt "$min_frames" ] || break
    d=$(awk -v d="$d" -v n="$n" -v m="$min_frames" 'BEGIN { if (n < 1) n = 1; printf "%.2f", d * m * 1.5 / n + 0.5 }')
    n=$(stream "$scene:duration=$d" "$work/scene")
  done
  [ "$n" -ge "$min_frames" ] || fail "$scene: $n frames in ${d} s, fewer than $min_frames"
  bpf=$(field "$(grep '^slave ' "$work/scene/front.out")" bytes_per_frame)
  printf '%-60s %4d frames  %8s NOGLP bytes/frame  %s\n' "$scene" "$n" "$bpf" "$(tail -1 "$work/scene/compare.out" | cut -d' ' -f2-3)"
  total=$((total + n))
done
echo "glmark2 stream: ${#scenes[@]} scenes, one process each, $total frames, the slave's equal to the master's (RGBA max diff 0)"
