#!/usr/bin/env bash
# Quad-buffer stereo in one window slave (docs/cave-config.md "Stereo"), without stereo
# hardware: one program's stream (an off-centre head, so the eyes differ) goes at once to
# five glcave-slave processes on the window back end (GLFW on Xvfb), all on the
# front wall of a quad-buffer 4-wall config:
#   front            --emulate-quad-buffer: both eyes replayed in one process into the two
#                    colour attachments of an FBO standing in for GL_BACK_LEFT/GL_BACK_RIGHT,
#                    dumped as quad/left and quad/right;
#   front-left/-right --eye left / --eye right: the separate mode's two images;
#   front-plain      the quad-buffer wall on Xvfb's real window, which has no stereo visual:
#                    one line says so and the wall is drawn mono;
#   front-mono       --stereo mono: what that fallback must equal.
# The fallback must equal the mono image exactly: both are drawn into a window's back buffer.
# The stand-in FBO is not a window's buffer: cave_lines and window_buffers differ from the
# separate images in one pixel by 1 in a few frames (the same pixels in every run; glxgears
# and render-targets not at all), as an FBO and a window-system buffer do on llvmpipe
# (docs/cave-config.md "Quad-buffer": against EGL's FBO stand-in the eye is equal). So each eye may differ from its separate image in at most
# 8 pixels a frame (PSNR >= 45 dB), while the two eyes differ from each other in over 200
# pixels a frame (checked; at least 918 here): an eye drawn into the wrong buffer, or not at
# all, fails.
# The streams, one after the other: cave_lines, glxgears (display lists, made in the first
# eye's pass only), tests/apps/gl_features render-targets (framebuffer objects blitted onto
# the window) and tests/apps/window_buffers (glDrawBuffer/glReadBuffer/glDrawBuffers on its
# window, GL_BACK_RIGHT among them).
# Usage: quad_buffer.sh GLCAVE_SLAVE SHIM_SO CAVE_LINES CONFIG_TEMPLATE GLCAVE_COMPARE
#                       [GL_FEATURES [WINDOW_BUFFERS]]
set -euo pipefail
slave=$1
shim=$2
app=$3
template=$4
compare=$5
features=${6:-}
buffers=${7:-}
here=$(dirname "$0")
source "$here/lib.sh"
start_xvfb
head=0.45,1.55,0.35
group=$(run_group 69)
port=$(run_port 45600)
"$here/cave_config.py" "$template" --group "$group" --port "$port" --head "$head" \
  --world 0,0,0,1 --stereo quad-buffer --resolution 256x256 >"$work/cave.json"

# stream NAME EYES_DIFFER FRAMES APP ARGS...: APP under the shim streams FRAMES frames to the
# five slaves; their images are checked as above. EYES_DIFFER 1: the program has a perspective
# camera, so the eyes must differ.
stream() {
  local name=$1 differ=$2 frames=$3
  shift 3
  local w=$work/$name line least n eye s p
  mkdir -p "$w"
  start_slave() {  # start_slave NODE DUMP ARGS...
    local node=$1 dump=$2
    shift 2
    timeout 120 "$slave" --name "$node" --config "$work/cave.json" --wall front --backend glfw \
      --dump "$w/$dump" --timeout-ms 20000 "$@" >"$w/$node.out" 2>"$w/$node.err" &
    pids+=($!)
  }
  start_slave front quad --emulate-quad-buffer
  start_slave front-left left --eye left
  start_slave front-right right --eye right
  start_slave front-plain plain
  start_slave front-mono mono --stereo mono
  GLCAVE_CONTROL="$control" GLCAVE_STREAM=1 GLCAVE_GROUP="$group" GLCAVE_PORT="$port" \
    GLCAVE_INTERFACE=127.0.0.1 GLCAVE_EXPECT=front,front-left,front-right,front-plain,front-mono GLCAVE_WAIT_MS=15000 \
    GLCAVE_MAX_FRAMES="$frames" GLCAVE_HEAD="$head" LD_PRELOAD="$shim" \
    timeout 120 "$@" >"$w/master.out" 2>"$w/master.err" ||
    { cat "$w/master.err" >&2; fail "$name: the program under the shim failed"; }
  for p in "${pids[@]}"; do
    if ! wait "$p"; then
      grep -q "no GLFW window back end" "$w"/*.err && skip "this build has no GLFW window back end"
      cat "$w"/*.err >&2
      fail "$name: a slave failed"
    fi
  done
  pids=()
  for s in front front-left front-right front-plain front-mono; do
    line=$(grep '^slave ' "$w/$s.out") || fail "$name: $s printed no summary"
    [ "$(field "$line" frames)" -eq "$frames" ] && [ "$(field "$line" failed)" -eq 0 ] ||
      { cat "$w/$s.err" >&2; fail "$name: $s: $line"; }
  done
  line=$(grep '^slave ' "$w/front.out")
  [ "$(field "$line" quad_buffer)" -eq 1 ] || { cat "$w/front.err" >&2; fail "$name: front not drawn quad-buffer"; }
  [ "$(field "$line" eye_passes)" -eq $((2 * frames)) ] ||
    fail "$name: front: $(field "$line" eye_passes) eye passes for $frames frames (want two per frame)"
  grep -q "quad-buffer stereo, both eyes in one emulated window" "$w/front.err" ||
    fail "$name: front: no line says the wall is drawn quad-buffer"
  echo "$name: front: $(tr ' ' '\n' <<<"$line" | grep -E '^(eye_passes|quad_buffer|eye_buffers_mapped|eye_buffers_dropped)=' | tr '\n' ' ')"

  if [ "$differ" = 1 ]; then  # the eyes must differ, or the comparisons prove little
    "$compare" "$w/left" "$w/right" >"$w/eyes.txt" 2>&1 || true
    least=$(sed -n 's/.* differing=\([0-9]*\)\/.*/\1/p' "$w/eyes.txt" | sort -n | head -1)
    [ "$(grep -c differing= "$w/eyes.txt")" -eq "$frames" ] && [ "${least:-0}" -gt 200 ] ||
      fail "$name: the two eyes differ too little (least differing pixels in a frame: ${least:-none})"
  fi
  for eye in left right; do
    [ "$(ls "$w/quad/$eye" | grep -c '^frame_.*\.png$')" -eq "$frames" ] ||
      fail "$name: the quad-buffer wall dumped too few $eye frames"
    echo -n "$name: quad-buffer $eye eye against --eye $eye: "
    "$compare" "$w/$eye" "$w/quad/$eye" --max-diff 0 --max-pixels 8 --min-psnr 45 | tail -1 ||
      fail "$name: the quad-buffer wall's $eye eye differs from the separate $eye image"
  done

  # The real window on Xvfb: no stereo visual, one line, mono, no crash.
  line=$(grep '^slave ' "$w/front-plain.out")
  [ "$(field "$line" quad_buffer)" -eq 0 ] && [ "$(field "$line" eye_passes)" -eq "$frames" ] ||
    fail "$name: front-plain: $line"
  n=$(grep -c "has no stereo visual" "$w/front-plain.err" || true)
  [ "$n" -eq 1 ] || { cat "$w/front-plain.err" >&2; fail "$name: front-plain: $n lines about the missing stereo visual (want 1)"; }
  if [ -n "$control" ]; then  # the console's stereo switch: the quad-buffer walls keep their mode
    grep -q "replay: wall front: side-by-side from frame" "$w/front-mono.err" ||
      fail "$name: the stereo switch did not reach the mono wall"
    ! grep -q "replay: wall front: .* from frame" "$w/front.err" "$w/front-plain.err" ||
      fail "$name: the stereo switch changed a quad-buffer window"
    echo "$name: the stereo switch to side-by-side changed the mono wall, not the quad-buffer ones"
    return 0
  fi
  echo -n "$name: quad-buffer without a stereo visual against --stereo mono: "
  "$compare" "$w/mono" "$w/plain" --max-diff 0 | tail -1 || fail "$name: the fallback is not the mono image"
}
control=  # a run-control file for the shim (GLCAVE_CONTROL), none at first

stream cave_lines 1 6 "$app" 6
grep "has no stereo visual" "$work/cave_lines/front-plain.err"
if command -v glxgears >/dev/null; then
  stream glxgears 1 6 glxgears  # display lists: made in the first eye's pass only
else
  echo "(glxgears not installed: skipped)"
fi
# Framebuffer objects blitted onto the window (glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0)):
# on the stand-in those calls go to its FBO, and each eye's to its attachment.
[ -z "$features" ] || stream render-targets 0 4 "$features" render-targets 4
# A program naming its window's buffers: per eye pass GL_BACK (draw and read), GL_NONE and
# GL_BACK_LEFT go to the eye's (4 calls), GL_BACK_RIGHT is dropped (1).
# The console's stereo switch (docs/console.md): a quad-buffer window keeps its mode, the
# eye slaves keep their eyes; the --stereo mono wall turns side-by-side.
printf 'stereo side-by-side\n' >"$work/run-control"
control=$work/run-control stream stereo-switch 1 4 "$app" 4
if [ -n "$buffers" ]; then
  stream window_buffers 1 5 "$buffers" 5
  line=$(grep '^slave ' "$work/window_buffers/front.out")
  [ "$(field "$line" eye_buffers_mapped)" -eq 40 ] && [ "$(field "$line" eye_buffers_dropped)" -eq 10 ] ||
    fail "window_buffers: want 40 buffer calls mapped and 10 dropped over 5 frames of two eyes: $line"
fi
echo "quad_buffer: both eyes of a quad-buffer wall in one window equal the separate eye images"
