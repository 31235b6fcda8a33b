#!/bin/sh
# vlf.draw_matches_render: the frame glcave-host drew with vlf.draw (js.vlf_draw's last dumped
# frame, on black) against `vlf render` of the same .vlf and camera on its own EGL context.
# Both run the same passes; the host frame is 8-bit RGBA from the composite shader's sRGB
# encoding (GLSL pow, float), the reference is writeSrgbPng's (C++ pow, lround), and the host's
# depth range is near 0.05 far 1000 where `vlf render` fits near/far to the scene: so one level
# of difference is allowed (measured on llvmpipe: none, max_diff 0).
#   vlf_draw_compare.sh VLF GLCAVE_COMPARE OUT [NAME [DUMP]]
#   (OUT: js.vlf_draw's out folder; NAME the .vlf there, default cb_draw; DUMP the dump folder
#   there, default vlf_draw_dump: js.vlf_draw_textured uses cb_tex_draw, vlf_draw_textured_dump)
set -eu
VLF=$1 CMP=$2 OUT=$3 NAME=${4:-cb_draw} DUMP=${5:-vlf_draw_dump}
fail() { echo "vlf_draw_compare: $*" >&2; exit 1; }
T=$OUT/vlf_draw_compare_$NAME
rm -rf "$T"
mkdir -p "$T/host" "$T/ref"
[ -s "$OUT/$NAME.vlf" ] || fail "no $OUT/$NAME.vlf (js.vlf_draw runs first)"
last=$(ls "$OUT"/"$DUMP"/frame_*.png 2>/dev/null | tail -n 1)
[ -n "$last" ] || fail "no dumped frame in $OUT/$DUMP"
cp "$last" "$T/host/frame.png"
"$VLF" render "$OUT/$NAME.vlf" --size 128x128 --eye 0,1,3.9 --target 0,1,0 --up 0,1,0 \
  --fov 40 -o "$T/ref/frame" > /dev/null || fail "vlf render"
rm -f "$T/ref/frame.pfm"
"$CMP" "$T/host" "$T/ref" --max-diff 1 --min-psnr 50 --ignore-alpha || fail "frames differ"
# The comparison itself must be able to fail: against a frame of the clear colour only.
"$VLF" render "$OUT/$NAME.vlf" --size 128x128 --eye 0,1,3.9 --target 0,1.3,0 --fov 40 \
  -o "$T/ref/frame" > /dev/null || fail "vlf render (moved)"
rm -f "$T/ref/frame.pfm"
if "$CMP" "$T/host" "$T/ref" --max-diff 1 --min-psnr 50 --ignore-alpha > /dev/null 2>&1; then
  fail "a camera looking 0.3 higher compares equal: the check cannot fail"
fi
echo "vlf_draw_compare: host frame matches vlf render"
