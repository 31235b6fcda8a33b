#!/usr/bin/env bash
# `glcave run --window` on a quad-buffer wall (docs/cave-config.md "Quad-buffer"): glcave run
# asks glcave-slave --probe-stereo whether the window gets a stereo visual, and starts one
# window slave drawing both eyes when it does, else a slave per eye. The 4-wall cube at
# 256 x 256, the front wall quad-buffer, the others mono, an off-centre head (the eyes differ):
#   per-eye   Xvfb has no stereo visual: the run says so for the window (not "headless"),
#             starts front-left and front-right window slaves, dumps DIR/front-left, -right;
#   quad      --emulate-quad-buffer (tests only: the probe and the slave use glcave-slave's
#             stereo stand-in): one slave "front", two eye passes a frame, DIR/front/left and
#             /right, which must equal the per-eye run's images, within the tolerance of
#             tests/e2e/quad_buffer.sh (the stand-in is an FBO, the per-eye slaves draw into a
#             window buffer: llvmpipe gives 1 of 65536 pixels by 1 in some frames another
#             value; at most 8 pixels a frame, PSNR >= 45 dB), while the eyes differ from each
#             other in over 200 pixels a frame;
#   headless  without --window: the headless message, a slave per eye.
# Both window runs write cave-left.png and cave-right.png and print every wall's figures and
# the swap lock over all their nodes.
# Usage: cave_run_quad.sh GLCAVE GLCAVE_COMPARE CAVE_LINES CONFIG_TEMPLATE
set -euo pipefail
glcave=$1
compare=$2
app=$3
template=$4
here=$(dirname "$0")
source "$here/lib.sh"
start_xvfb
frames=6
"$here/cave_config.py" "$template" --group "$(run_group 71)" --port "$(run_port 45800)" \
  --head 0.45,1.55,0.35 --world 0,0,0,1 --resolution 256x256 >"$work/all.json"
python3 - "$work/all.json" >"$work/cave.json" <<'EOF'
import json, sys
c = json.load(open(sys.argv[1]))
for w in c["walls"]:
    w["stereo"] = "quad-buffer" if w["name"] == "front" else "mono"
json.dump(c, sys.stdout, indent=1)
EOF

run() {  # run NAME FRAMES OPTIONS...: glcave run into $work/NAME, its log in $work/NAME.log
  local name=$1 n=$2
  shift 2
  timeout 120 "$glcave" run --config "$work/cave.json" --frames "$n" --dump "$work/$name" "$@" \
    -- "$app" "$n" >"$work/$name.log" 2>&1 || {
    grep -qs "no GLFW window back end" "$work/$name"/*.log && skip "this build has no GLFW window back end"
    cat "$work/$name.log"
    fail "$name: glcave run failed"
  }
  grep -E "^  wall|swap lock|in one window|slave per eye|stereo visual" "$work/$name.log" | sed "s/^/$name: /"
}
frames_in() { ls "$1" 2>/dev/null | grep -c '^frame_.*\.png$' || true; }
wall_line() { grep -E "^  wall $2 " "$work/$1.log" || fail "$1: no figures for wall $2"; }

# 1. --window on Xvfb: no stereo visual, a window slave per eye, and the line says why.
run pereye "$frames" --window
grep -q "^glcave run: --window: this display has no stereo visual (.*GLXFBConfig.*)$" "$work/pereye.log" &&
  grep -q "wall front: quad-buffer stereo, but the window has no stereo visual: one window slave per eye (front-left, front-right)" \
    "$work/pereye.log" || { cat "$work/pereye.log"; fail "pereye: no lines saying the window has no stereo visual"; }
[ "$(grep -c "no stereo visual" "$work/pereye.log")" -eq 2 ] || fail "pereye: want the reason once and one line for the one quad-buffer wall"
! grep -q "headless" "$work/pereye.log" || fail "pereye: a --window run speaks of headless slaves"
grep -q "^probe-stereo refused: " "$work/pereye/stereo-probe.txt" || fail "pereye: the stereo probe did not answer 'refused'"
for node in front-left front-right left right floor; do
  [ "$(frames_in "$work/pereye/$node")" -eq "$frames" ] || fail "pereye: $node dumped $(frames_in "$work/pereye/$node") of $frames frames"
  [[ "$(wall_line pereye "$node")" == *"frames $frames,"* ]] || fail "pereye: $(wall_line pereye "$node")"
done
[ ! -e "$work/pereye/front" ] || fail "pereye: a slave 'front' was started too"
grep -q "swap lock over $frames frames, 6 nodes" "$work/pereye.log" || fail "pereye: not all 6 nodes swapped every frame"

# 2. The emulated stereo window: one slave, both eyes.
run quad "$frames" --window --emulate-quad-buffer
grep -q "wall front: quad-buffer stereo in one window slave (emulated" "$work/quad.log" ||
  { cat "$work/quad.log"; fail "quad: the run did not take the one-slave path"; }
! grep -q "slave per eye" "$work/quad.log" || fail "quad: a slave per eye was started too"
grep -qx "probe-stereo granted" "$work/quad/stereo-probe.txt" || fail "quad: the stereo probe did not answer 'granted'"
line=$(wall_line quad front)
[[ "$line" == *"frames $frames,"*"quad-buffer: $((2 * frames)) eye passes"* ]] || fail "quad: $line"
grep -q "quad-buffer stereo, both eyes in one emulated window" "$work/quad/front.log" ||
  fail "quad: the slave does not say it draws both eyes"
[ ! -e "$work/quad/front-left" ] && [ ! -e "$work/quad/front-right" ] || fail "quad: per-eye slaves were started too"
grep -q "swap lock over $frames frames, 5 nodes" "$work/quad.log" || fail "quad: not all 5 nodes swapped every frame"
"$compare" "$work/quad/front/left" "$work/quad/front/right" >"$work/eyes.txt" 2>&1 || true
least=$(sed -n 's/.* differing=\([0-9]*\)\/.*/\1/p' "$work/eyes.txt" | sort -n | head -1)
[ "$(grep -c differing= "$work/eyes.txt")" -eq "$frames" ] && [ "${least:-0}" -gt 200 ] ||
  fail "quad: the two eyes differ too little (least differing pixels in a frame: ${least:-none})"
for eye in left right; do
  [ "$(frames_in "$work/quad/front/$eye")" -eq "$frames" ] || fail "quad: too few $eye frames"
  echo -n "quad: front/$eye against the per-eye run's front-$eye: "
  "$compare" "$work/pereye/front-$eye" "$work/quad/front/$eye" --max-diff 0 --max-pixels 8 \
    --min-psnr 45 | tail -1 || fail "quad: the $eye eye differs from the per-eye run's"
done
for node in left right floor; do  # the mono walls: the same images in both runs
  "$compare" "$work/pereye/$node" "$work/quad/$node" --max-diff 0 >/dev/null ||
    fail "quad: mono wall $node differs from the per-eye run's"
done
for eye in left right; do
  for r in pereye quad; do
    [ -s "$work/$r/cave-$eye.png" ] || fail "$r: no unfolded cave-$eye.png"
  done
done
mkdir -p "$work/cave-pereye" "$work/cave-quad"
for eye in left right; do
  ln -s "$work/pereye/cave-$eye.png" "$work/cave-pereye/frame_$eye.png"
  ln -s "$work/quad/cave-$eye.png" "$work/cave-quad/frame_$eye.png"
done
echo -n "unfolded pictures, quad against per-eye: "
"$compare" "$work/cave-pereye" "$work/cave-quad" --max-diff 0 --max-pixels 8 --min-psnr 45 |
  tail -1 || fail "the unfolded pictures of the two runs differ"

# 3. Headless: the headless message.
run headless 2
grep -q "wall front: quad-buffer stereo on headless slaves (no stereo buffers): one slave per eye (front-left, front-right)" \
  "$work/headless.log" || fail "headless: no headless line"
[ ! -e "$work/headless/stereo-probe.log" ] || fail "headless: the stereo probe ran"
# The test-only option needs --window.
out=$("$glcave" run --config "$work/cave.json" --emulate-quad-buffer -- true 2>&1) && fail "--emulate-quad-buffer without --window ran"
[ "$out" = "glcave run: --emulate-quad-buffer needs --window" ] || fail "unexpected: $out"
echo "cave_run_quad: --window on Xvfb takes a window slave per eye and says why; with a stereo window one slave draws both eyes, equal to them"
