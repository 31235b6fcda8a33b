#!/usr/bin/env bash
# vlf views end to end on small settings (seconds): the frame-time lines, the per-viewpoint lines
# and the share of pixels that look up the tiles (none in the all-diffuse Cornell box, some in
# the mirror room) and the least-of-rounds lines, with both pipelines and without the depth
# pre-pass; every bad argument gives one line (docs/vlf.md).
# usage: views_cli_test.sh VLF_BINARY SCENES_DIR
set -u
VLF=$1
SCENES=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

SMALL=(--directions 4 --resolution 48 --iterations 4 --threads 2)
"$VLF" bake "$SCENES/vlf_mirror_room.obj" "${SMALL[@]}" -o "$T/mr.vlf" > /dev/null 2>&1 \
  || fail "bake mirror room"
"$VLF" bake "$SCENES/vlf_cornell_box.obj" "${SMALL[@]}" -o "$T/cb.vlf" > /dev/null 2>&1 \
  || fail "bake Cornell box"
MR=(--eye 0,1.3,1.5 --target 0,1.0,-2 --fov 60 --orbit 0,1.3,0.3,1.2 --size 64x64)
for sep in "" --separate-passes --no-depth-prepass; do
  extra=()
  [ "$sep" = --separate-passes ] || extra=(--noise-view 2 --pass-times)
  "$VLF" views "$T/mr.vlf" "${MR[@]}" --count 6 --repeat 2 --each $sep "${extra[@]}" > "$T/mr.txt" 2>&1 \
    || fail "views $sep: $(cat "$T/mr.txt")"
  [ "$(grep -c '^view [0-5]: tiled pixels' "$T/mr.txt")" -eq 6 ] || fail "six view lines $sep"
  grep -q "^views: 6 viewpoints 64x64, 2 round(s)" "$T/mr.txt" || fail "header $sep"
  case "$sep" in "") pre=on ;; *) pre=off ;; esac
  grep -q "^views: 6 viewpoints 64x64, 2 round(s), on .* (LP_NUM_THREADS .*), depth pre-pass $pre;" "$T/mr.txt" \
    || fail "header names the depth pre-pass ($pre) $sep: $(head -1 "$T/mr.txt")"
  grep -q "^views: CPU time: VLF frame median .* plain diffuse median .* (max/median .*); VLF/diffuse" \
    "$T/mr.txt" || fail "CPU line $sep: $(cat "$T/mr.txt")"
  grep -q "^views: CPU time, least of the 2 round(s) per viewpoint: VLF frame median .* max/median .*; plain diffuse median .* (max/median .*); VLF/diffuse" \
    "$T/mr.txt" || fail "least-of-rounds line $sep: $(cat "$T/mr.txt")"
  [ "$(grep -c '^view [0-5]: .*; least of the rounds: VLF [0-9.]* ms, plain diffuse [0-9.]* ms\(; passes (least): .*\)\{0,1\}$' "$T/mr.txt")" -eq 6 ] \
    || fail "six least-of-rounds view lines $sep"
  grep -q "^views: fit, least of rounds: VLF frame [0-9.-]* ms + [0-9.-]* ms x tiled share (R^2 [0-9.]*); the line's max/median over the viewpoints [0-9.]*; largest frame / line [0-9.]*$" \
    "$T/mr.txt" || fail "fit line $sep: $(cat "$T/mr.txt")"
  if [ ${#extra[@]} -gt 0 ]; then
    grep -q "^views: noise floor, viewpoint 2 rendered after each of the 6 (tiled pixels [0-9.]* %): VLF max/median [0-9.]* (median of rounds), [0-9.]* (least of rounds; median [0-9.]* ms); plain diffuse [0-9.]* (least of rounds)$" \
      "$T/mr.txt" || fail "noise floor line $sep: $(cat "$T/mr.txt")"
    grep -q "^views: passes, least of rounds, median over the viewpoints: depth pre-pass [0-9.]* ms .*tiled triangles [0-9.]* ms; per pixel: tiled [0-9.-]* ns" \
      "$T/mr.txt" || fail "passes line $sep: $(cat "$T/mr.txt")"
    # Every view line has its three pass times, and the tiled pass takes time somewhere.
    [ "$(grep -c '^view [0-5]: .*; passes (least): pre-pass [0-9.]* ms, diffuse [0-9.]* ms, tiled [0-9.]* ms$' "$T/mr.txt")" -eq 6 ] \
      || fail "six view lines with pass times $sep"
    grep -q '^view [0-5]: .*tiled 0\.[0-9]*[1-9][0-9]* ms$\|^view [0-5]: .*tiled [1-9][0-9.]* ms$' "$T/mr.txt" \
      || fail "no view's tiled pass took time $sep: $(grep '^view' "$T/mr.txt")"
  fi
  # The mirror room's viewpoints see the mirror: a share above 10 % at its largest.
  hi=$(sed -n 's/^views: pixels that look up the tiles: .* to \([0-9.]*\) % of the frame.*/\1/p' "$T/mr.txt")
  [ -n "$hi" ] && awk -v h="$hi" 'BEGIN { exit !(h > 10) }' || fail "mirror room share '$hi' $sep"
done
"$VLF" views "$T/cb.vlf" --orbit 0,1,3.9,0.5 --size 64x64 --count 4 > "$T/cb.txt" 2>&1 \
  || fail "views Cornell box: $(cat "$T/cb.txt")"
grep -q "^views: pixels that look up the tiles: 0.0 % to 0.0 %" "$T/cb.txt" \
  || fail "the diffuse Cornell box looks up tiles: $(cat "$T/cb.txt")"

expect_one_line() {  # WHAT PATTERN COMMAND...
  local what=$1 pattern=$2
  shift 2
  "$@" > /dev/null 2> "$T/err.txt"
  local rc=$?
  [ $rc -ne 0 ] && [ $rc -lt 128 ] || fail "$what: exit status $rc"
  [ "$(wc -l < "$T/err.txt")" -eq 1 ] || fail "$what: not one line: $(cat "$T/err.txt")"
  grep -q -- "$pattern" "$T/err.txt" || fail "$what: '$(cat "$T/err.txt")' lacks '$pattern'"
}
V=("$VLF" views)
expect_one_line "no file" "takes one FILE.vlf, got 0" "${V[@]}" --orbit 0,0,0,1
expect_one_line "no orbit" "needs --orbit" "${V[@]}" "$T/mr.vlf"
expect_one_line "three numbers" "--orbit" "${V[@]}" "$T/mr.vlf" --orbit 0,1,2
expect_one_line "zero count" "--count" "${V[@]}" "$T/mr.vlf" --orbit 0,1,0,1 --count 0
expect_one_line "zero rounds" "--repeat" "${V[@]}" "$T/mr.vlf" --orbit 0,1,0,1 --repeat 0
expect_one_line "rounds not a number" "--repeat" "${V[@]}" "$T/mr.vlf" --orbit 0,1,0,1 --repeat x
expect_one_line "noise view past the orbit" "--noise-view" "${V[@]}" "$T/mr.vlf" --orbit 0,1,0,1 --count 4 --noise-view 4
expect_one_line "pass times of the separate passes" "--pass-times" "${V[@]}" "$T/mr.vlf" --orbit 0,1,0,1 --pass-times --separate-passes
expect_one_line "missing .vlf" "nothere.vlf" "${V[@]}" "$T/nothere.vlf" --orbit 0,1,0,1
echo "views_cli_test: all passed"
