#!/usr/bin/env bash
# vlf bleed end to end on small settings (seconds): the colour bleeding from a dynamic object onto
# the static scene, measured by the path tracer (docs/vlf-dynamic.md, "What is not modelled").
# Checks that could fail: the term is never negative per path (the two references share their
# paths), is exactly zero for a black object, grows as the object nears the wall, takes the
# object's hue; and every bad argument is one line, no crash.
# usage: bleed_cli_test.sh VLF_BINARY SCENES_DIR
set -u
VLF=$1
SCENES=$2
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
CB=$SCENES/vlf_cornell_box.obj
# A box of half-size 0.1 in front of the white back wall (z = -1.04), gap GAP; the probe point on
# the wall straight behind it, facing the box. One channel per run: R G B of the term, its SE.
SMALL=(--size 32x32 --spp 32 --point-directions 256 --point-repeats 6 --threads 2)
run() {  # NAME GAP ALBEDO
  local z
  z=$(python3 -c "print(-1.04 + $2 + 0.1)")
  "$VLF" bleed "$CB" --box "0,0.5,$z,0.1,0.1,0.1" --albedo "$3" --points "0,0.5,-1.04,0,0,1" \
    "${SMALL[@]}" -o "$T/$1" > "$T/$1.txt" 2> "$T/$1.err" || fail "$1: $(cat "$T/$1.err")"
  grep -q "^bleed: point 1 .* $(printf '%.3f' "$2") m from the object" "$T/$1.txt" \
    || fail "$1: no point line at $2 m: $(cat "$T/$1.txt")"
  for ext in pfm png black.pfm bleed.pfm bleed.stderr.pfm stderr.pfm bleed.png; do
    [ -s "$T/$1.$ext" ] || fail "$1: no $1.$ext"
  done
}
# Prints "R G B SR SG SB": the point's term and its standard error.
term() { sed -n 's/^bleed: point 1 .*; term \([^ ]*\) \([^ ]*\) \([^ ]*\) (SE \([^ ]*\) \([^ ]*\) \([^ ]*\)).*/\1 \2 \3 \4 \5 \6/p' "$T/$1.txt"; }
check() {  # PYTHON-EXPRESSION MESSAGE, with a, b, ... the term() lists of the runs named
  python3 -c "
import sys
$3
sys.exit(0 if ($1) else 1)" || fail "$2"
}

run near 0.1 0.8,0.1,0.1
run far 0.5 0.8,0.1,0.1
run black 0.1 0,0,0
run green 0.1 0.1,0.8,0.1
N=$(term near) F=$(term far) K=$(term black) G=$(term green)
[ -n "$N" ] && [ -n "$F" ] && [ -n "$K" ] && [ -n "$G" ] || fail "no term in an output"
V="n=[float(x) for x in '$N'.split()]; f=[float(x) for x in '$F'.split()]
k=[float(x) for x in '$K'.split()]; g=[float(x) for x in '$G'.split()]"
# Per path the term is >= 0 (rounding aside): the black run is the same paths cut at the object.
for r in near far black green; do
  grep -q "^bleed: smallest per-path term on those pixels 0 " "$T/$r.txt" \
    || fail "$r: a negative per-path term: $(grep smallest "$T/$r.txt")"
done
check "n[0] > 5 * n[3] and g[1] > 5 * g[4]" "the term is not above its noise: $N / $G" "$V"
check "n[0] - f[0] > 3 * (n[3]**2 + f[3]**2) ** 0.5 and n[0] > 2 * f[0]" \
  "the term does not grow as the object nears the wall: near $N, far $F" "$V"
check "k[:3] == [0, 0, 0]" "a black object bleeds: $K" "$V"
grep -q "^bleed: band 0.1-0.3 m: .*; term mean 0 0 0 (SE 0 0 0), max pixel 0 0 0;" "$T/black.txt" \
  || fail "a black object bleeds in the image: $(grep band "$T/black.txt")"
check "n[0] > 3 * n[1] and n[0] > 3 * n[2] and g[1] > 2 * g[0] and g[1] > 2 * g[2]" \
  "the term's hue does not follow the albedo: red box $N, green box $G" "$V"
# The image: the term in the 0.1-0.3 m band of the red box, red above green and blue.
B=$(sed -n 's/^bleed: band 0.1-0.3 m: .*; term mean \([^ ]*\) \([^ ]*\) \([^ ]*\) (SE \([^ ]*\) .*/\1 \2 \3 \4/p' "$T/near.txt")
check "b[0] > 3 * b[3] and b[0] > 3 * b[1] and b[0] > 3 * b[2]" "image band: $B" \
  "b=[float(x) for x in '$B'.split()]"

expect_one_line() {  # WHAT PATTERN ARGS...
  local what=$1 pattern=$2
  shift 2
  "$VLF" bleed "$@" -o "$T/bad" > /dev/null 2> "$T/err.txt"
  local rc=$?
  [ $rc -eq 2 ] || fail "$what: exit $rc, expected 2 ($(cat "$T/err.txt"))"
  [ "$(grep -vc warning "$T/err.txt")" -eq 1 ] || fail "$what: not one line: $(cat "$T/err.txt")"
  grep -q -- "$pattern" "$T/err.txt" || fail "$what: '$(cat "$T/err.txt")' lacks '$pattern'"
}
expect_one_line "no object" "needs the object" "$CB"
expect_one_line "box and mesh" "needs the object" "$CB" --box 0,1,0,.1,.1,.1 --albedo 1,1,1 --mesh "$CB"
expect_one_line "box without albedo" "needs --albedo" "$CB" --box 0,1,0,.1,.1,.1
expect_one_line "flat box" "half-extents must be > 0" "$CB" --box 0,1,0,.1,0,.1 --albedo 1,1,1
expect_one_line "albedo above 1" "each in \[0, 1\]" "$CB" --box 0,1,0,.1,.1,.1 --albedo 1.5,1,1
expect_one_line "short albedo" "expected 3 numbers" "$CB" --box 0,1,0,.1,.1,.1 --albedo 1,1
expect_one_line "bad point" "--points" "$CB" --box 0,1,0,.1,.1,.1 --albedo 1,1,1 --points "0,1,0,0,1"
expect_one_line "zero normal" "a normal is zero" "$CB" --box 0,1,0,.1,.1,.1 --albedo 1,1,1 --points "0,0,0,0,0,0"
expect_one_line "missing mesh" "nope.obj" "$CB" --mesh "$T/nope.obj"
expect_one_line "emitting mesh" "must not emit" "$CB" --mesh "$CB"
expect_one_line "bad spp" "--spp" "$CB" --box 0,1,0,.1,.1,.1 --albedo 1,1,1 --spp 0
echo "bleed_cli_test: all checks passed (red box near: $N; far: $F; green: $G; band: $B)"
