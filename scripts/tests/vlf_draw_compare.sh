#!/bin/sh
# vlf.draw_matches_render: the frame glcave-host drew with vlf.draw (js.vlf_draw's last dumped
# frame, on black) against `vlf render` of the same .vlf and camera on its own EGL context.
# Both run the same passes; the host frame is 8-bit RGBA from the composite shader's sRGB
# encoding (GLSL pow, float), the reference is writeSrgbPng's (C++ pow, lround), and the host's
# depth range is near 0.05 far 1000 where `vlf render` fits near/far to the scene: so one level
# of difference is allowed (measured on llvmpipe: none, max_diff 0).
#   vlf_draw_compare.sh VLF GLCAVE_COMPARE OUT   (OUT: js.vlf_draw's out folder)
set -eu
VLF=$1 CMP=$2 OUT=$3
fail() { echo "vlf_draw_compare: $*" >&2; exit 1; }
T=$OUT/vlf_draw_compare
rm -rf "$T"
mkdir -p "$T/host" "$T/ref"
[ -s "$OUT/cb_draw.vlf" ] || fail "no $OUT/cb_draw.vlf (js.vlf_draw runs first)"
last=$(ls "$OUT"/vlf_draw_dump/frame_*.png 2>/dev/null | tail -n 1)
[ -n "$last" ] || fail "no dumped frame in $OUT/vlf_draw_dump"
cp "$last" "$T/host/frame.png"
"$VLF" render "$OUT/cb_draw.vlf" --size 128x128 --eye 0,1,3.9 --target 0,1,0 --up 0,1,0 \
  --fov 40 -o "$T/ref/frame" > /dev/null || fail "vlf render"
rm -f "$T/ref/frame.pfm"
"$CMP" "$T/host" "$T/ref" --max-diff 1 --min-psnr 50 --ignore-alpha || fail "frames differ"
# The comparison itself must be able to fail: against a frame of the clear colour only.
"$VLF" render "$OUT/cb_draw.vlf" --size 128x128 --eye 0,1,3.9 --target 0,1.3,0 --fov 40 \
  -o "$T/ref/frame" > /dev/null || fail "vlf render (moved)"
rm -f "$T/ref/frame.pfm"
if "$CMP" "$T/host" "$T/ref" --max-diff 1 --min-psnr 50 --ignore-alpha > /dev/null 2>&1; then
  fail "a camera looking 0.3 higher compares equal: the check cannot fail"
fi
echo "vlf_draw_compare: host frame matches vlf render"
