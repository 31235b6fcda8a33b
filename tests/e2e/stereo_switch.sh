#!/usr/bin/env bash
# The operator's stereo switch without restarting a slave (docs/console.md "Buttons"): a
# 4-wall `glcave run` of tests/apps/cave_lines, configured mono, gets `stereo side-by-side`
# in its run-control file partway through, and later goes back to its configured mode. The
# shim sends the switch in FrameBegin, so every wall changes at the same frame S (each slave
# logs it), and from S on each wall's frames equal those of a run configured side-by-side
# from the start (max channel difference 0), as the frames before S and after the switch
# back equal a mono run's. Same slaves throughout (glcave run restarts none). The switched
# run times its eye passes (--pass-times): frames + (frames in side-by-side) on each wall.
# Usage: stereo_switch.sh GLCAVE CAVE_LINES CONFIG_TEMPLATE
set -euo pipefail
glcave=$1
app=$2
template=$3
here=$(dirname "$0")
source "$here/lib.sh"
start_xvfb
frames=60

config() {  # config MODE > file
  "$here/cave_config.py" "$template" --group "$(run_group 64)" --port "$(run_port 45600)" \
    --head 0.45,1.55,0.35 --world 0,0,0,1 --stereo "$1" --resolution 320x160
}
run() {  # run NAME MODE [GLCAVE RUN OPTION]: glcave run in the background, its pid in $run_pid
  config "$2" >"$work/$1.json"
  "$glcave" run --config "$work/$1.json" --frames "$frames" --dump "$work/$1" ${3:-} -- "$app" "$frames" \
    >"$work/$1.log" 2>&1 &
  run_pid=$!
  pids+=("$run_pid")
}
for ref in mono side-by-side; do
  run "ref-$ref" "$ref"
  wait "$run_pid" || { cat "$work/ref-$ref.log"; fail "the $ref reference run failed"; }
done

run switch mono --pass-times
# Write the run-control file as glcave run does (beside, then renamed over).
control() {
  printf '# test\npaused 0\nhead_offset 0 0 0 0\n%s' "$1" >"$work/switch/run-control.new"
  mv "$work/switch/run-control.new" "$work/switch/run-control"
}
wait_frame() {  # wait_frame N: until the front wall dumped frame N
  for _ in $(seq 300); do
    [ -e "$work/switch/front/$(printf 'frame_%06d.png' "$1")" ] && return 0
    sleep 0.05
  done
  fail "the front wall never dumped frame $1"
}
wait_frame 8
control $'stereo side-by-side\n'
wait_frame 30
control ''
wait "$run_pid" || { cat "$work/switch.log"; fail "the switched run failed"; }

# Each wall logs its switches; all at the same frames.
switch_at() {  # switch_at WALL MODE: the frame the wall logged switching to MODE
  sed -n "s/^replay: wall $1: $2 from frame \([0-9]*\)$/\1/p" "$work/switch/$1.log" | head -1
}
s=$(switch_at front side-by-side)
t=$(switch_at front mono)
[ -n "$s" ] && [ -n "$t" ] || { cat "$work/switch/front.log"; fail "front logged no switch to side-by-side and back"; }
[ "$s" -gt 1 ] && [ "$t" -gt "$s" ] && [ "$t" -le "$frames" ] || fail "switch frames out of order: $s, $t"
for wall in left right floor; do
  [ "$(switch_at "$wall" side-by-side)" = "$s" ] && [ "$(switch_at "$wall" mono)" = "$t" ] ||
    fail "$wall switched at $(switch_at "$wall" side-by-side)/$(switch_at "$wall" mono), front at $s/$t"
done
grep -q "started again\|restarted" "$work/switch.log" && fail "a slave was restarted: $(grep -m1 'started again\|restarted' "$work/switch.log")"
echo "the 4 walls switched to side-by-side at frame $s and back to mono at frame $t"
# --pass-times counted every eye pass: one a frame, two in the side-by-side frames.
want=$((frames + t - s))
for wall in front left right floor; do
  grep -q "wall $wall .*eye pass [0-9.]* ms median, [0-9.]* max ($want)" "$work/switch.log" ||
    fail "$wall: not $want eye passes timed: $(grep "wall $wall " "$work/switch.log")"
done
echo "eye passes timed: $want on each wall ($frames frames, $((t - s)) of them in two eyes)"

# Frame by frame: mono before s and from t, side-by-side from s to t-1.
mkdir -p "$work/cmp"
for wall in front left right floor; do
  for kind in mono sbs; do mkdir -p "$work/cmp/$wall-$kind-got" "$work/cmp/$wall-$kind-want"; done
  for f in $(seq 1 "$frames"); do
    name=$(printf 'frame_%06d.png' "$f")
    kind=mono want=ref-mono
    if [ "$f" -ge "$s" ] && [ "$f" -lt "$t" ]; then kind=sbs want=ref-side-by-side; fi
    [ -e "$work/switch/$wall/$name" ] || continue
    ln -s "$work/switch/$wall/$name" "$work/cmp/$wall-$kind-got/$name"
    ln -s "$work/$want/$wall/$name" "$work/cmp/$wall-$kind-want/$name"
  done
  for kind in mono sbs; do
    echo -n "$wall, $kind frames: "
    "$glcave" compare "$work/cmp/$wall-$kind-want" "$work/cmp/$wall-$kind-got" --max-diff 0 \
      --ignore-alpha | tail -1
    "$glcave" compare "$work/cmp/$wall-$kind-want" "$work/cmp/$wall-$kind-got" --max-diff 0 \
      --ignore-alpha >/dev/null || fail "$wall: the $kind frames differ from the reference run's"
  done
done
# The two references differ, or the comparison proves nothing.
if "$glcave" compare "$work/ref-mono/front" "$work/ref-side-by-side/front" --ignore-alpha >/dev/null 2>&1; then
  fail "the mono and side-by-side references are alike"
fi
echo "stereo_switch: 4 walls switched mono -> side-by-side -> mono at frames $s and $t, every frame equal to the reference runs'"
