#!/usr/bin/env bash
# glcave-host on the CAVE: scripts/scenes/cornell.js under the shim on the 4-wall cube. The
# host tells the walls its camera (glcaveCameraMatrices), so each wall reprojects the host's
# combined viewProjection uniform: no wall may fall back to the program's own camera (the
# slave says so once if it must), and the walls must show different views.
# Usage: host_cave.sh GLCAVE GLCAVE_HOST SCENE CONFIG_TEMPLATE [HOST_ARG ...]
# (HOST_ARGs go to glcave-host: e2e.host_vlf_cave passes the VLF scene's --set settings.)
set -euo pipefail
glcave=$1
host=$2
scene=$3
template=$4
shift 4
here=$(dirname "$0")
source "$here/lib.sh"
start_xvfb
"$here/cave_config.py" "$template" --group "$(run_group 73)" --port "$(run_port 45900)" \
  --head 0.2,1.6,0.3 --world 0,1.0,2.5,1 --resolution 192x192 >"$work/cave.json"
"$glcave" run --config "$work/cave.json" --frames 4 --dump "$work/run" -- \
  "$host" "$scene" --frames 4 --size 320x240 "$@" >"$work/run.log" 2>&1 ||
  { cat "$work/run.log"; fail "glcave run of the host failed"; }
grep -q "swap lock over 4 frames, 5 nodes" "$work/run.log" || { cat "$work/run.log"; fail "not every wall swapped every frame"; }
if grep -l "projection is unknown" "$work"/run/*.log; then
  fail "a wall did not get the host's camera"
fi
for pair in "front left" "front right" "front floor"; do
  set -- $pair
  if "$glcave" compare "$work/run/$1" "$work/run/$2" --ignore-alpha >/dev/null 2>&1; then
    fail "walls $1 and $2 show the same image"
  fi
done
echo "host_cave: $(basename "$scene") on 4 walls with the host's camera told to every wall"
