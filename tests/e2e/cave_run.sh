#!/usr/bin/env bash
# glxgears on a 4-wall CAVE with `glcave run`: one slave per wall, each replaying with its own
# head-tracked projection, swap-locked with the program. Checks: every wall replays every
# frame and all five nodes swapped every frame together; the walls show different
# views; the same wall's image changes when only the head moves; an eye outside the cube,
# behind the front wall, hides exactly that wall's frames (counted) and no other's; the
# unfolded picture is written.
# Usage: cave_run.sh GLCAVE GLCAVE_COMPARE CONFIG_TEMPLATE
set -euo pipefail
glcave=$1
compare=$2
template=$3
here=$(dirname "$0")
source "$here/lib.sh"
start_xvfb
frames=30

config() {  # name, tracker JSON
  sed -e "s/\"group\": \"[^\"]*\"/\"group\": \"$(run_group 66)\"/" \
      -e "s/\"port\": [0-9]*/\"port\": $(run_port 45100)/" \
      -e "s|\"tracker\": { \"source\": \"path\" }|\"tracker\": $2|" "$template" >"$work/$1.json"
}

run() {  # name
  "$glcave" run --config "$work/$1.json" --frames "$frames" --dump "$work/$1" -- glxgears \
    >"$work/$1.log" 2>&1 || { cat "$work/$1.log"; fail "$1: glcave run failed"; }
  grep -E "^  wall" "$work/$1.log" | sed "s/^/$1:/"
}
hidden() { grep -E "^  wall $2 " "$work/$1.log" | sed -n 's/.*frames hidden \([0-9]*\).*/\1/p'; }

# 1. A fixed head at the centre.
config fixed '{ "source": "fixed", "position": [0, 1.7, 0] }'
run fixed
# Swap-locked: the master and the four walls logged every frame; the spread is printed.
lock=$(grep "swap lock over" "$work/fixed.log") || fail "no swap-lock figures"
echo "fixed: ${lock#glcave run: }"
[[ "$lock" == *"over $frames frames, 5 nodes"* ]] || fail "not every node swapped every frame: $lock"
for w in front left right floor; do
  n=$(ls "$work/fixed/$w" | grep -c '^frame_.*\.png$')
  [ "$n" -eq "$frames" ] || fail "wall $w replayed $n of $frames frames"
  [ "$(hidden fixed $w)" = 0 ] || fail "wall $w hid frames with the head inside the cube"
done
[ -s "$work/fixed/cave.png" ] || fail "no unfolded CAVE picture"
# Different walls, different views.
if "$compare" "$work/fixed/front" "$work/fixed/right" --ignore-alpha >/dev/null 2>&1; then
  fail "the front and right walls show the same image"
fi

# 2. The head moved 0.5 m to the left: the front wall's view changes.
config moved '{ "source": "fixed", "position": [-0.5, 1.7, 0] }'
run moved
if "$compare" "$work/fixed/front" "$work/moved/front" --ignore-alpha >/dev/null 2>&1; then
  fail "moving the head did not change the front wall's image"
fi

# 3. The head outside the cube, behind the front wall: that wall shows nothing for it.
config behind '{ "source": "fixed", "position": [0, 1.7, -2.0] }'
run behind
[ "$(hidden behind front)" = "$frames" ] || fail "front wall hid $(hidden behind front) of $frames frames"
[ "$(hidden behind left)" = 0 ] || fail "the left wall hid frames"
echo "cave_run: 4 walls x $frames frames; views differ per wall and per head; an eye behind a wall hides it"
