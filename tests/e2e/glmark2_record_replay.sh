#!/usr/bin/env bash
# Every scene of glmark2's default benchmark (glmark2-x11, desktop GL 2.x with EXT/ARB entry
# points, client arrays, glMapBuffer, FBOs, a new context per scene) recorded under the shim,
# one glmark2 process per scene, the master's frames dumped before each swap; each .glcs
# replayed headless (EGL, llvmpipe) and the frames compared. A scene that gives fewer than
# MIN_FRAMES frames in DURATION seconds is run again for long enough; a scene stops at
# 3 x MIN_FRAMES frames.
#
# Threshold: max channel difference 0 over R, G, B and A (glmark2's visual has alpha), every
# frame of every scene; and the shim must not report a command it did not stream.
# Usage: glmark2_record_replay.sh GLCAVE [MIN_FRAMES (20)] [DURATION (0.25)] [SIZE (160x120)]
set -euo pipefail
glcave=$1
min_frames=${2:-20}
duration=${3:-0.25}
size=${4:-160x120}
here=$(dirname "$0")
source "$here/lib.sh"
source "$here/glmark2_lib.sh"
command -v glmark2 >/dev/null || skip "glmark2 (glmark2-x11) is not installed"
start_xvfb
mapfile -t scenes < <(glmark2_scenes)
[ "${#scenes[@]}" -gt 0 ] || fail "glmark2 listed no default scenes"
echo "glmark2 default benchmark: ${#scenes[@]} scenes, ${size}, at least $min_frames frames each"

record() { # record SCENE DURATION DIR
  rm -rf "$3" && mkdir -p "$3/master" "$3/replay"
  # At most 3 x MIN_FRAMES frames (the shim ends the program there): fast scenes would
  # otherwise give hundreds of frames in DURATION and the replays take minutes.
  GLCAVE_DUMP_MASTER="$3/master" GLCAVE_MAX_FRAMES=$((min_frames * 3)) timeout 300 \
    "$glcave" record -o "$3/s.glcs" -- \
    glmark2 -s "$size" -b "$1:duration=$2" >"$3/record.out" 2>"$3/record.err" ||
    { cat "$3/record.err" >&2; fail "$1: glcave record failed"; }
  ls "$3/master" | grep -c '^frame_.*\.png$' || true
}

total=0
i=0
for scene in "${scenes[@]}"; do
  i=$((i + 1))
  dir="$work/scene$i"
  d=$duration
  n=$(record "$scene" "$d" "$dir")
  for _ in 1 2 3; do # too few frames: again, for as long as the last rate says it needs
    [ "$n" -lt "$min_frames" ] || break
    d=$(awk -v d="$d" -v n="$n" -v m="$min_frames" 'BEGIN { if (n < 1) n = 1; printf "%.2f", d * m * 1.5 / n + 0.5 }')
    n=$(record "$scene" "$d" "$dir")
  done
  [ "$n" -ge "$min_frames" ] || fail "$scene: $n frames in ${d} s, fewer than $min_frames"
  if grep -q 'not streamed\|not in the GL model' "$dir/record.err"; then
    grep '^glcave:' "$dir/record.err" >&2
    fail "$scene: the shim did not stream every call"
  fi
  timeout 300 "$glcave" replay "$dir/s.glcs" --dump "$dir/replay" >"$dir/replay.out" 2>"$dir/replay.err" ||
    { cat "$dir/replay.out" "$dir/replay.err" >&2; fail "$scene: glcave replay failed"; }
  drop_unswapped "$dir/master" "$dir/replay"
  "$glcave" compare "$dir/master" "$dir/replay" --max-diff 0 >"$dir/compare.out" ||
    { grep -v ' ok$' "$dir/compare.out" | head; fail "$scene: replayed frames differ from the master's"; }
  bytes=$(stat -c %s "$dir/s.glcs")
  printf '%-60s %4d frames  %9d file bytes/frame  %s\n' "$scene" "$n" $((bytes / n)) "$(tail -1 "$dir/compare.out" | cut -d' ' -f2-3)"
  total=$((total + n))
  [ -n "${GLCAVE_KEEP:-}" ] || rm -rf "$dir"
done
echo "glmark2 record -> replay: ${#scenes[@]} scenes, $total frames, every frame equal to the master's (RGBA max diff 0)"
