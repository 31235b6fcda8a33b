#!/usr/bin/env bash
# Swap barrier on real sockets: a master and four wall processes reach 1000 frames over
# loopback multicast, every node logging when it swaps; the spread of swap times per frame is
# printed (median, p99). Then again with one wall killed at frame 300: the others stall once,
# for about the barrier timeout (500 ms), and go on to the end. Last, everyone alive again with
# net.swap_priority (SCHED_FIFO from the barrier to the swap): both spreads are printed side by
# side (a benchmark figure, docs/performance.md, not a pass/fail threshold); the test checks
# that every node raised its priority or said in one line why it could not.
# Usage: barrier_test.sh GLCAVE_STREAM_BINARY
set -euo pipefail
tool=$1
here=$(dirname "$0")
source "$here/lib.sh"
dir=$(mktemp -d)
net=(--group "$(run_group 63)" --port "$(run_port 44640)" --interface 127.0.0.1)
walls=(front left right floor)
nodes=master,front,left,right,floor
frames=1000

# A recorded head log: 3 s walking 1 m along x while turning, 50 samples a second.
awk 'BEGIN { print "t,x,y,z,qx,qy,qz,qw";
  for (i = 0; i <= 150; i++) { t = i / 50; a = t / 6; printf "%.3f,%.4f,1.7,0,0,%.6f,0,%.6f\n", t, t / 3 - 0.5, sin(a), cos(a) } }' >"$dir/head.csv"

run() {  # tag, wall to kill (or ""), kill frame, options for every node
  local tag=$1 victim=$2 at=$3
  shift 3
  local all=("$@")
  pids=()
  for w in "${walls[@]}"; do
    local extra=()
    [ "$w" = "$victim" ] && extra=(--die-after "$at")
    timeout 120 "$tool" wall "${net[@]}" "${all[@]}" --name "$w" --nodes "$nodes" \
      --swap-log "$dir/$tag-$w.log" "${extra[@]}" >"$dir/$tag-$w.out" 2>"$dir/$tag-$w.err" &
    pids+=($!)
  done
  timeout 120 "$tool" master "${net[@]}" "${all[@]}" --walls "$(IFS=,; echo "${walls[*]}")" \
    --frames "$frames" --swap-log "$dir/$tag-master.log" --head-log "$dir/head.csv" \
    >"$dir/$tag-master.out" \
    2>"$dir/$tag-master.err" || { cat "$dir/$tag-master.err"; fail "$tag: master failed"; }
  for p in "${pids[@]}"; do wait "$p" || true; done
  pids=()
}

# 1. Everyone alive.
run all "" 0
cat "$dir/all-master.out"
for w in master "${walls[@]}"; do
  [ "$(wc -l <"$dir/all-$w.log")" -eq "$frames" ] || fail "$w swapped $(wc -l <"$dir/all-$w.log") of $frames frames"
done
for w in "${walls[@]}"; do
  out=$(summary "$dir/all-$w.out" wall) || fail "$w printed no summary"
  [ "$(field "$out" decode_errors)" = 0 ] || fail "$w: decode errors"
  [ "$(field "$out" barrier_timeouts)" = 0 ] || fail "$w: a barrier timed out with every node alive"
done
# Every wall used the master's head pose for every frame (fields 3.. of the swap logs).
for w in "${walls[@]}"; do
  cmp -s <(cut -d' ' -f1,3- "$dir/all-master.log") <(cut -d' ' -f1,3- "$dir/all-$w.log") ||
    fail "$w: head poses differ from the master's"
done
first=$(head -1 "$dir/all-master.log" | cut -d' ' -f3)
last=$(tail -1 "$dir/all-master.log" | cut -d' ' -f3)
awk -v a="$first" -v b="$last" 'BEGIN { exit !(a < -0.45 && b > a + 0.1) }' ||
  fail "the head did not follow the recorded log (x went from $first to $last)"
echo "head poses: identical on all 5 nodes for all $frames frames (x from $first to $last m)"
spread=$("$tool" spread "$dir"/all-*.log)
echo "$spread"
[ "$(field "$spread" frames)" -eq "$frames" ] || fail "not every frame was swapped by all 5 nodes"

# 2. "right" dies after frame 300.
run kill right 300
cat "$dir/kill-master.out"
for w in master front left floor; do
  log="$dir/kill-$w.log"
  [ "$(wc -l <"$log")" -eq "$frames" ] || fail "$w stopped at $(wc -l <"$log") frames after the kill"
  # Gaps between consecutive swaps longer than 400 ms: exactly one (the barrier timeout is
  # 500 ms; a loaded machine alone was seen to pause a node ~300 ms), shorter than 1 s.
  stalls=$(awk 'NR > 1 && $2 - p > 400000 { printf "%d:%.0f ", $1, ($2 - p) / 1000 } { p = $2 }' "$log")
  echo "$w stalls (frame:ms): $stalls"
  n=$(wc -w <<<"$stalls")
  [ "$n" -eq 1 ] || fail "$w stalled $n times, want exactly once"
  ms=${stalls#*:}
  [ "${ms% }" -lt 1000 ] || fail "$w stalled ${ms% } ms, more than the 500 ms barrier timeout allows"
done
grep -q "dropped from the swap barrier" "$dir/kill-master.err" || fail "the master did not report the drop"
echo "$("$tool" spread "$dir"/kill-master.log "$dir"/kill-front.log "$dir"/kill-left.log "$dir"/kill-floor.log) (survivors)"

# 3. Everyone alive, each node's swapping thread at SCHED_FIFO 10 from barrier to swap.
run rt "" 0 --swap-priority 10
raised=0
for w in master "${walls[@]}"; do
  [ "$(wc -l <"$dir/rt-$w.log")" -eq "$frames" ] || fail "rt: $w swapped $(wc -l <"$dir/rt-$w.log") of $frames frames"
  kind=wall
  [ "$w" = master ] && kind=master
  out=$(summary "$dir/rt-$w.out" "$kind") || fail "rt: $w printed no summary"
  if [ "$(field "$out" swap_priority)" = 10 ]; then
    raised=$((raised + 1))
  else
    grep -q "swap priority 10: SCHED_FIFO refused" "$dir/rt-$w.err" ||
      fail "rt: $w neither raised its swap priority nor said why: $(cat "$dir/rt-$w.err")"
  fi
done
echo "swap priority 10 raised on $raised of 5 nodes"
echo "normal priority:   $spread"
echo "swap priority 10:  $("$tool" spread "$dir"/rt-*.log)"
rm -rf "$dir"
echo "barrier: 5 nodes x $frames frames swap-locked; a killed wall stalls the others once"
