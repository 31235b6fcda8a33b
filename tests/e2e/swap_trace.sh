#!/usr/bin/env bash
# The swap lock's per-frame trace (docs/performance.md "Swap barrier"): glxgears on the 4-wall
# CAVE with `glcave run`, every node's swap log. Checks: both spreads are printed (release and
# swap call returned) over every frame; every line of the master's and the walls' logs has the
# ten fields in time order (replayed <= finished <= Ready sent <= release <= swap returned) and
# names a node of the barrier (or "-"/"timeout") as the one that opened it; the walls render
# the frame to glFinish before their Ready (finished after replayed), and with
# GLCAVE_SWAP_FINISH=0 they do not (finished == replayed), nor does the master.
# Usage: swap_trace.sh GLCAVE CONFIG_TEMPLATE
set -euo pipefail
glcave=$1
template=$2
here=$(dirname "$0")
source "$here/lib.sh"
start_xvfb
frames=40
sed -e "s/\"group\": \"[^\"]*\"/\"group\": \"$(run_group 67)\"/" \
    -e "s/\"port\": [0-9]*/\"port\": $(run_port 45300)/" "$template" >"$work/cave.json"

run() {  # name [env...]: the run's logs in $work/NAME (TMPDIR of glcave run)
  mkdir -p "$work/$1"
  env TMPDIR="$work/$1" "${@:2}" timeout 240 "$glcave" run --config "$work/cave.json" \
    --frames "$frames" -- glxgears >"$work/$1.log" 2>&1 || { cat "$work/$1.log"; fail "$1: glcave run failed"; }
  grep -q "swap lock over $frames frames, 5 nodes" "$work/$1.log" ||
    { cat "$work/$1.log"; fail "$1: not every node swapped every frame"; }
  grep "swap calls returned over $frames frames" "$work/$1.log" | grep -q "the walls alone: median" ||
    { cat "$work/$1.log"; fail "$1: no spread of the swap calls' return (with the walls alone)"; }
  grep -E "swap lock|swap calls" "$work/$1.log" | sed "s/^/$1: /"
}

# check NAME: the logs' fields; prints "node frames finished_after_replayed" per node.
check() {
  local d
  d=$(echo "$work/$1"/glcave-run-*)
  for n in master front left right floor; do
    [ -s "$d/swap-$n.log" ] || fail "$1: no swap log of $n"
    awk -v node="$n" -v run="$1" '
      NF != 10 { print run ": " node ": line " NR " has " NF " fields: " $0; bad = 1; exit }
      {
        # frame release replayed finished ready returned opened_by frame readys waits
        if (!($3 <= $4 && $4 <= $5 && $5 <= $2 && $2 <= $6) || $5 == 0) {
          print run ": " node ": frame " $1 " out of order: " $0; bad = 1; exit
        }
        if ($7 !~ /^(master|front|left|right|floor|-|timeout)$/ || $7 == node) {
          print run ": " node ": frame " $1 " opened by \"" $7 "\""; bad = 1; exit
        }
        if ($9 < 1) { print run ": " node ": frame " $1 " sent no Ready"; bad = 1; exit }
        if ($4 > $3) ++finished
      }
      END { if (!bad) print node, NR, finished + 0; exit bad }' "$d/swap-$n.log" ||
      fail "$1: swap log of $n"
  done
}

run finish
check finish >"$work/finish.txt"
cat "$work/finish.txt" | sed 's/^/finish: /'
while read -r n lines fin; do
  [ "$lines" -eq "$frames" ] || fail "finish: $n logged $lines of $frames frames"
  # glFinish on llvmpipe takes microseconds at least: (nearly) every frame shows it.
  [ "$fin" -ge $((frames * 9 / 10)) ] || fail "finish: $n finished after replaying in only $fin of $frames frames"
done <"$work/finish.txt"

run nofinish GLCAVE_SWAP_FINISH=0
check nofinish >"$work/nofinish.txt"
while read -r n lines fin; do
  [ "$lines" -eq "$frames" ] || fail "nofinish: $n logged $lines of $frames frames"
  [ "$fin" -eq 0 ] || fail "nofinish: $n has $fin frames with a finish before the Ready"
done <"$work/nofinish.txt"
echo "PASS: swap trace of $frames frames on 5 nodes, with and without the finish before the Ready"
