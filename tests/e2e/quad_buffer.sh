#!/usr/bin/env bash
# Quad-buffer stereo in one window slave (docs/cave-config.md "Stereo"), without stereo
# hardware: one stream of tests/apps/cave_lines (an off-centre head, so the eyes differ) goes
# at once to five glcave-slave processes on the window back end (GLFW on Xvfb), all on the
# front wall of a quad-buffer 4-wall config:
#   front            --emulate-quad-buffer: both eyes replayed in one process into the two
#                    colour attachments of an FBO standing in for GL_BACK_LEFT/GL_BACK_RIGHT,
#                    dumped as quad/left and quad/right;
#   front-left/-right --eye left / --eye right: the separate mode's two images;
#   front-plain      the quad-buffer wall on Xvfb's real window, which has no stereo visual:
#                    one line says so and the wall is drawn mono;
#   front-mono       --stereo mono: what that fallback must equal.
# The fallback must equal the mono image exactly: both are drawn into a window's back buffer.
# The stand-in FBO is not a window's buffer, and Mesa draws window-system buffers with the
# viewport flipped in y against framebuffer objects, so llvmpipe's fill rule can give a
# pixel lying exactly on a shared edge or vertex to the other triangle: with cave_lines one
# pixel (at the fan's centre, off by 1) in 6 frames of each eye, the same in every run. So
# each eye may differ from its separate image in at most 8 pixels a frame (PSNR >= 45 dB),
# while the two eyes differ from each other in over 1000 pixels a frame (checked): an eye
# drawn into the wrong buffer, or not at all, fails.
# Usage: quad_buffer.sh GLCAVE_SLAVE SHIM_SO CAVE_LINES CONFIG_TEMPLATE GLCAVE_COMPARE
set -euo pipefail
slave=$1
shim=$2
app=$3
template=$4
compare=$5
here=$(dirname "$0")
source "$here/lib.sh"
start_xvfb
frames=6
head=0.45,1.55,0.35
group=$(run_group 69)
port=$(run_port 45600)
"$here/cave_config.py" "$template" --group "$group" --port "$port" --head "$head" \
  --world 0,0,0,1 --stereo quad-buffer --resolution 256x256 >"$work/cave.json"

start_slave() {  # start_slave NAME DUMP ARGS...
  local name=$1 dump=$2
  shift 2
  timeout 120 "$slave" --name "$name" --config "$work/cave.json" --wall front --backend glfw \
    --dump "$work/$dump" --timeout-ms 20000 "$@" >"$work/$name.out" 2>"$work/$name.err" &
  pids+=($!)
}
start_slave front quad --emulate-quad-buffer
start_slave front-left left --eye left
start_slave front-right right --eye right
start_slave front-plain plain
start_slave front-mono mono --stereo mono

GLCAVE_STREAM=1 GLCAVE_GROUP="$group" GLCAVE_PORT="$port" GLCAVE_INTERFACE=127.0.0.1 \
  GLCAVE_EXPECT=front,front-left,front-right,front-plain,front-mono GLCAVE_WAIT_MS=15000 \
  GLCAVE_MAX_FRAMES="$frames" GLCAVE_HEAD="$head" LD_PRELOAD="$shim" \
  timeout 120 "$app" "$frames" >"$work/master.out" 2>"$work/master.err" ||
  { cat "$work/master.err" >&2; fail "cave_lines under the shim failed"; }
for p in "${pids[@]}"; do
  if ! wait "$p"; then
    grep -q "no GLFW window back end" "$work"/*.err && skip "this build has no GLFW window back end"
    cat "$work"/*.err >&2
    fail "a slave failed"
  fi
done
pids=()

summary() { grep '^slave ' "$work/$1.out" || fail "$1 printed no summary"; }
line=$(summary front)
[ "$(field "$line" frames)" -eq "$frames" ] || fail "front replayed $(field "$line" frames) of $frames frames"
[ "$(field "$line" failed)" -eq 0 ] || { cat "$work/front.err" >&2; fail "front: frames failed"; }
[ "$(field "$line" quad_buffer)" -eq 1 ] || { cat "$work/front.err" >&2; fail "front: not drawn quad-buffer"; }
[ "$(field "$line" eye_passes)" -eq $((2 * frames)) ] ||
  fail "front: $(field "$line" eye_passes) eye passes for $frames frames (want two per frame)"
grep -q "quad-buffer stereo, both eyes in one emulated window" "$work/front.err" ||
  fail "front: no line says the wall is drawn quad-buffer"

# The eyes must differ, or the comparisons prove nothing.
"$compare" "$work/left" "$work/right" >"$work/eyes.txt" 2>&1 || true
least=$(sed -n 's/.* differing=\([0-9]*\)\/.*/\1/p' "$work/eyes.txt" | sort -n | head -1)
[ "$(grep -c differing= "$work/eyes.txt")" -eq "$frames" ] && [ "${least:-0}" -gt 1000 ] ||
  fail "the two eyes differ too little (least differing pixels in a frame: ${least:-none})"
for eye in left right; do
  echo -n "quad-buffer $eye eye against --eye $eye: "
  "$compare" "$work/$eye" "$work/quad/$eye" --max-diff 0 --max-pixels 8 --min-psnr 45 |
    tail -1 || fail "the quad-buffer wall's $eye eye differs from the separate $eye image"
  [ "$(ls "$work/quad/$eye" | grep -c '^frame_.*\.png$')" -eq "$frames" ] ||
    fail "the quad-buffer wall dumped too few $eye frames"
done

# The real window on Xvfb: no stereo visual, one line, mono, no crash.
line=$(summary front-plain)
[ "$(field "$line" failed)" -eq 0 ] && [ "$(field "$line" quad_buffer)" -eq 0 ] &&
  [ "$(field "$line" eye_passes)" -eq "$frames" ] || fail "front-plain: $line"
n=$(grep -c "has no stereo visual" "$work/front-plain.err" || true)
[ "$n" -eq 1 ] || { cat "$work/front-plain.err" >&2; fail "front-plain: $n lines about the missing stereo visual (want 1)"; }
grep "has no stereo visual" "$work/front-plain.err"
echo -n "quad-buffer without a stereo visual against --stereo mono: "
"$compare" "$work/mono" "$work/plain" --max-diff 0 | tail -1 || fail "the fallback is not the mono image"
echo "quad_buffer: both eyes of a quad-buffer wall in one window equal the separate eye images"
