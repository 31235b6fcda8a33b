#!/usr/bin/env bash
# glxgears (fixed function, display lists) under the shim into a .glcs file for 100 frames,
# the master's own frames dumped before each swap (GLCAVE_DUMP_MASTER); then the file
# replayed headless (EGL, llvmpipe) with --dump; both folders compared frame by frame.
#
# Threshold: max channel difference 0 over R, G, B. Alpha is not compared (--ignore-alpha):
# glxgears asks for a visual without alpha, so the master reads 255 where the slave's RGBA
# framebuffer keeps the cleared alpha 0.
# Usage: glxgears_record_replay.sh GLCAVE GLCAVE_COMPARE
set -euo pipefail
glcave=$1
compare=$2
here=$(dirname "$0")
source "$here/lib.sh"
command -v glxgears >/dev/null || skip "glxgears (mesa-utils) is not installed"
start_xvfb
frames=100
mkdir -p "$work/master" "$work/replay"

t0=$(date +%s.%N)
GLCAVE_DUMP_MASTER="$work/master" timeout 120 "$glcave" record -o "$work/gears.glcs" \
  --frames "$frames" -- glxgears >"$work/record.out" 2>"$work/record.err" ||
  { cat "$work/record.err" >&2; fail "glcave record failed"; }
t1=$(date +%s.%N)
grep '^glcave:' "$work/record.err" || true
n=$(ls "$work/master" | grep -c '^frame_.*\.png$' || true)
[ "$n" -eq "$frames" ] || fail "the master dumped $n of $frames frames"
"$glcave" info "$work/gears.glcs" | head -4

timeout 120 "$glcave" replay "$work/gears.glcs" --dump "$work/replay" \
  >"$work/replay.out" 2>"$work/replay.err" || {
  cat "$work/replay.out" "$work/replay.err" >&2
  fail "glcave replay failed"
}
cat "$work/replay.out"
n=$(ls "$work/replay" | grep -c '^frame_.*\.png$' || true)
[ "$n" -eq "$frames" ] || fail "the replay dumped $n of $frames frames"

"$compare" "$work/master" "$work/replay" --max-diff 0 --ignore-alpha >"$work/compare.out" ||
  { cat "$work/compare.out"; fail "replayed frames differ from the master's"; }
tail -1 "$work/compare.out"
awk -v a="$t0" -v b="$t1" -v f="$frames" 'BEGIN { printf "record: %d frames in %.2f s (%.1f fps, with the master dump)\n", f, b - a, f / (b - a) }'
echo "glxgears record -> replay: $frames/$frames frames equal (RGB max diff 0)"
