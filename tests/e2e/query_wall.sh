#!/usr/bin/env bash
# Query-buffer results on a wall with its own view (docs/gl-stream.md "Queries and conditional
# rendering", issue 3): tests/apps/query_buffer view, its boxes and occluder through a
# glFrustum, on one front wall (64 x 64, at z = -1.5 m) with the head off-axis at
# (0.7, 1.1, 0.3), through `glcave run`. The program writes its GL_SAMPLES_PASSED and
# GL_ANY_SAMPLES_PASSED results into a GL_QUERY_BUFFER and draws with them on the GPU
# (strips whose colours are the counts, an indirect draw's instance count); the wall's slave
# runs the queries with the wall's projection, so its strips must show the wall's counts.
# Reference: the same program run with the wall's projection itself (glFrustum of the wall's
# Kooima frustum for that eye, near 0.05, far 1000 as the config's, then the eye's
# translation), its own frames (GLCAVE_DUMP_MASTER). Checks: every wall frame equals the
# reference (RGB max difference 0); the reference's counts differ from the master view's and
# so do the strips (window rows 0-15) of every frame, so a wall that drew the master's
# results would fail the comparison.
# Usage: query_wall.sh SHIM_SO GLCAVE QUERY_BUFFER
set -euo pipefail
shim=$1
glcave=$2
app=$3
here=$(dirname "$0")
source "$here/lib.sh"
start_xvfb
frames=8
eye=(0.7 1.1 0.3)
master_view=(-0.1 0.1 -0.1 0.1 0.1 100 0 0 0)
group=$(run_group 74)
port=$(run_port 46200)

rc=0
timeout 60 "$app" 2 >"$work/alone.out" 2>&1 || rc=$?
[ "$rc" -eq 3 ] && skip "$(cat "$work/alone.out")"
[ "$rc" -eq 0 ] || { cat "$work/alone.out" >&2; fail "query_buffer alone failed ($rc)"; }

own() {  # own NAME VIEW...: the program under the shim (no slave), its frames dumped
  local name=$1
  mkdir -p "$work/$1"
  shift
  GLCAVE_STREAM=1 GLCAVE_GROUP="$group" GLCAVE_PORT="$port" GLCAVE_INTERFACE=127.0.0.1 \
    GLCAVE_EXPECT=0 GLCAVE_DUMP_MASTER="$work/$name" LD_PRELOAD="$shim" \
    timeout 60 "$app" "$frames" view "$@" >"$work/$name.out" 2>"$work/$name.err" ||
    { cat "$work/$name.err" >&2; fail "$name: query_buffer view failed"; }
}
# The wall's frustum at near 0.05: the front wall's corners seen from the eye (Kooima).
read -r l r b t < <(python3 -c "
ex, ey, ez = ${eye[0]}, ${eye[1]}, ${eye[2]}
n = 0.05 / (ez + 1.5)
print((-1.5 - ex) * n, (1.5 - ex) * n, (0 - ey) * n, (3 - ey) * n)")
own master "${master_view[@]}"
own reference "$l" "$r" "$b" "$t" 0.05 1000 "${eye[@]}"
m=$(grep '^view:' "$work/master.out") || fail "the master view printed no counts"
w=$(grep '^view:' "$work/reference.out") || fail "the wall's view printed no counts"
echo "master view $m; wall view $w"
[ "$m" != "$w" ] || fail "the wall's view counts what the master's does: the test proves nothing"

cat >"$work/wall.json" <<JSON
{ "name": "query_wall",
  "net": { "group": "$group", "port": $port, "interface": "127.0.0.1" },
  "nodes": [ { "name": "front-node", "walls": ["front"] } ],
  "walls": [ { "name": "front", "lower_left": [-1.5, 0, -1.5], "lower_right": [1.5, 0, -1.5],
               "upper_left": [-1.5, 3, -1.5], "resolution": [64, 64] } ],
  "tracker": { "source": "fixed", "position": [${eye[0]}, ${eye[1]}, ${eye[2]}] },
  "world": { "origin": [0, 0, 0], "scale": 1 } }
JSON
"$glcave" run --config "$work/wall.json" --frames "$frames" --dump "$work/wall" -- \
  "$app" "$frames" view "${master_view[@]}" >"$work/wall.log" 2>&1 ||
  { cat "$work/wall.log"; fail "glcave run failed"; }
n=$(ls "$work/wall/front" | grep -c '^frame_.*\.png$' || true)
[ "$n" -eq "$frames" ] || fail "the wall dumped $n of $frames frames"
# The strips differ between the views in every frame (what a wall with the master's results
# would show instead).
HERE=$here python3 - "$work/master" "$work/reference" <<'PY' || fail "the strips do not tell the views apart"
import os, sys
sys.path.insert(0, os.environ["HERE"])
from png_count import read_png
a, b = sys.argv[1], sys.argv[2]
frames = sorted(f for f in os.listdir(b) if f.startswith("frame_"))
for f in frames:
    def strips(path):  # RGB of the window's top 16 rows (the PNG's first)
        _, _, bpp, rows = read_png(path)
        return [bytes(v for i, v in enumerate(row) if i % bpp < 3) for row in rows[:16]]
    if strips(os.path.join(a, f)) == strips(os.path.join(b, f)):
        sys.exit(f"{f}: the master view's strips equal the wall view's")
print(f"strips differ between the views in all {len(frames)} frames")
PY
"$glcave" compare "$work/reference" "$work/wall/front" --max-diff 0 --ignore-alpha >"$work/compare.out" ||
  { grep -v ' ok$' "$work/compare.out" | head -5; fail "the wall's frames differ from its own view's"; }
echo "query_wall: $(tail -1 "$work/compare.out")"
