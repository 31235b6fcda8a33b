#!/usr/bin/env bash
# The VLF drawn by the plugin on a side-by-side stereo wall (issue 6 on the CAVE):
# scripts/scenes/vlf_cornell.js (a small bake) recorded under the shim, then replayed as the
# front wall of the 4-wall cube in side-by-side stereo and, per eye, in separate stereo: the
# two halves must equal the two eye images (the composite pass reads the G-buffer by the
# fragment's place in the viewport, so an eye's half of another size reads all of it).
# Usage: vlf_stereo.sh GLCAVE GLCAVE_HOST STEREO_CHECK CONFIG_TEMPLATE REPO
set -euo pipefail
glcave=$1
host=$2
check=$3
template=$4
repo=$5
here=$(dirname "$0")
source "$here/lib.sh"
start_xvfb
cd "$repo"  # plugin paths are the process's
"$glcave" record -o "$work/v.glcs" --frames 3 -- "$host" scripts/scenes/vlf_cornell.js \
  --set out="$work/v.vlf" --set directions=4 --set resolution=48 --set iterations=6 \
  --frames 3 --size 320x240 >"$work/record.log" 2>&1 || { cat "$work/record.log"; fail "recording the VLF scene failed"; }
for mode in side-by-side:512x256 separate:256x256; do
  "$here/cave_config.py" "$template" --group "$(run_group 74)" --port "$(run_port 46000)" \
    --world 0,1.0,2.5,1 --stereo "${mode%%:*}" --resolution "${mode#*:}" >"$work/${mode%%:*}.json"
done
"$glcave" replay "$work/v.glcs" --config "$work/side-by-side.json" --wall front --head 0.1,1.6,0 \
  --dump "$work/sbs" >"$work/sbs.log" 2>&1 || { cat "$work/sbs.log"; fail "side-by-side replay failed"; }
for eye in left right; do
  "$glcave" replay "$work/v.glcs" --config "$work/separate.json" --wall front --eye "$eye" \
    --head 0.1,1.6,0 --dump "$work/$eye" >"$work/$eye.log" 2>&1 || { cat "$work/$eye.log"; fail "$eye eye replay failed"; }
done
if "$glcave" compare "$work/left" "$work/right" --ignore-alpha >/dev/null 2>&1; then
  fail "the two eyes see the same image"
fi
echo -n "VLF, front wall, side-by-side: "
"$check" side-by-side "$work/sbs/frame_000003.png" "$work/left/frame_000003.png" \
  "$work/right/frame_000003.png" --max-differing 8 || fail "the side-by-side VLF is not its two eye images"
echo "vlf_stereo: the VLF Cornell box on a side-by-side wall equals its two separate eyes"
