#!/usr/bin/env bash
# The swap lock with real GL, old build against new, alternating in the same load
# (docs/performance.md "Swap barrier"): `glcave run --config CONFIG --frames N -- glxgears`
# with OLD's glcave, the NEW one with GLCAVE_SWAP_FINISH=0 (no glFinish before the Ready) and
# the NEW one as it is, ROUNDS times. One line per run: frames/s, load average, the VM's steal
# time during the run (/proc/stat), the release spread and (new logs only) the spread of the
# swap calls' return. The logs stay in OUT/VARIANT-ROUND (tests/bench/swap_trace.py reads them).
# Needs DISPLAY (an Xvfb) and both builds' glcave, glcave-slave and libglcave_netdriver.so.
# Usage: swap_ab.sh OLD_BUILD NEW_BUILD CONFIG FRAMES ROUNDS OUT
set -euo pipefail
old=$1 new=$2 cfg=$3 frames=$4 rounds=$5 out=$6
cpu() { awk '/^cpu /{print $2+$3+$4+$5+$6+$7+$8+$9, $9}' /proc/stat; }
for r in $(seq "$rounds"); do
  for v in old nofinish new; do
    b=$new
    e=()
    [ "$v" = old ] && b=$old
    [ "$v" = nofinish ] && e=(GLCAVE_SWAP_FINISH=0)
    d=$out/$v-$r
    rm -rf "$d"
    mkdir -p "$d"
    s0=$(cpu)
    env "${e[@]}" TMPDIR="$d" timeout 300 "$b/tools/glcave" run --config "$cfg" --frames "$frames" \
      -- glxgears >"$d/out.txt" 2>&1 || echo "$v $r: glcave run failed (see $d/out.txt)"
    s1=$(cpu)
    steal=$(echo "$s0 $s1" | awk '{printf "%.0f", 100 * ($4 - $2) / ($3 - $1)}')
    fps=$(sed -n 's/.*streamed .* (\(.*\) fps).*/\1/p' "$d/out.txt")
    echo "$v $r fps $fps load $(cut -d' ' -f1 /proc/loadavg) steal $steal% |" \
      "$(grep -E 'swap lock|swap calls' "$d/out.txt" | sed -e 's/glcave run: //' | tr '\n' '|')"
  done
done
