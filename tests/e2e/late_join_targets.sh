#!/usr/bin/env bash
# Late join with render targets that are not 2D (issue 9): tests/apps/gl_features
# render-targets draws into the six faces of a cube map and the two layers of a 2D array once,
# in its first frame, and samples them in every frame after. A slave that joins later gets
# their pixels from the master's journal (read back with glGetTexImage face by face and layer
# by layer, docs/gl-stream.md "Render targets"); its frames from the one it joins at must
# equal the master's (RGBA max difference 0), and the master must say it read 2 targets back.
# With MODE render-targets-blit (e2e.late_join_blit): renderbuffers (RGBA8, RGB10_A2,
# R11F_G11F_B10F, depth, depth-stencil, multisampled), a multisample texture, a 3D texture, a
# cube-map array and a DSA texture's level 1, drawn in frame 1 and blitted onto the window
# every frame: 12 targets. With tests/e2e/journal_gaps int-targets as the program
# (e2e.late_join_int_targets): an RGBA8UI texture, an R32I renderbuffer and a STENCIL_INDEX8
# texture drawn in frame 1 only, shown every frame, and the R32I texture glCopyImageSubData
# copies the renderbuffer into: 4 targets. With journal_gaps more-targets
# (e2e.late_join_more_targets): a 1D texture, a 1D array, a STENCIL_INDEX8 renderbuffer, a
# 4-sample RGBA8UI renderbuffer and a 2-layer 2D multisample array drawn in frame 1, and the
# three textures drawn every frame through the stencil and from the resolves: 8 targets.
# With journal_gaps copy-targets (e2e.late_join_copy_targets): a texture defined by
# glCopyTexImage2D from the window, one written in part by glCopyTexSubImage2D, the default
# texture defined by glCopyTexImage2D, a
# framebuffer texture and the texture glCopyImageSubData copied it into, STENCIL_INDEX1/4/16
# renderbuffers, the three textures drawn through them every frame, an RG32UI texture drawn
# into and the DXT1 texture glCopyImageSubData copies it into: 13 targets. With
# tests/e2e/journal_gaps_gles gles-targets (e2e.late_join_gles_targets, GLES 3.2): RG8,
# RGBA16F, R11F_G11F_B10F and DEPTH24_STENCIL8 textures, RGBA8 and DEPTH24_STENCIL8
# renderbuffers, a cube map's faces, a depth 2D array's layers and a texture's level 1 drawn
# once, and the three textures drawn through or blitted from them every frame: 12 targets.
# With journal_gaps_gles gles-more-targets (e2e.late_join_gles_more_targets): RGB8 and RGB
# textures, an RGB8 renderbuffer and 4-sample RGBA8, RGBA16F, RGBA8UI, depth-stencil and
# stencil ones and a 4-sample texture drawn once, resolved, blitted from or drawn through
# every frame: 18 targets. With
# journal_gaps_gles gles2-mips (e2e.late_join_gles2_mips, a GLES 2.0 context): levels 0 and 1
# of an RGB texture and level 1 of an RGBA one drawn once: 2 targets.
# Usage: late_join_targets.sh SHIM_SO GLCAVE_SLAVE GLCAVE GL_FEATURES [MODE TARGETS OCTET PORT]
set -euo pipefail
shim=$1
slave=$2
glcave=$3
app=$4
mode=${5:-render-targets}
want_targets=${6:-2}
here=$(dirname "$0")
source "$here/lib.sh"
start_xvfb
group=$(run_group "${7:-62}")
port=${LATE_JOIN_PORT:-$(run_port "${8:-45800}")}  # (LATE_JOIN_PORT: a fixed port, by hand)
mkdir -p "$work/master" "$work/late"
GLCAVE_STREAM=1 GLCAVE_GROUP="$group" GLCAVE_PORT="$port" GLCAVE_INTERFACE=127.0.0.1 \
  GLCAVE_EXPECT=0 GLCAVE_DUMP_MASTER="$work/master" LD_PRELOAD="$shim" \
  timeout 120 "$app" "$mode" 20000 >"$work/master.out" 2>"$work/master.err" &
app_pid=$!
pids+=("$app_pid")
for _ in $(seq 300); do
  [ -e "$work/master/frame_000010.png" ] && break
  sleep 0.05
done
[ -e "$work/master/frame_000010.png" ] || fail "the master did not get to frame 10"
"$slave" --name late --group "$group" --port "$port" --interface 127.0.0.1 --dump "$work/late" \
  --frames 40 --timeout-ms 10000 >"$work/late.out" 2>"$work/late.err" || {
  # Say whether the master was still running, and what it said last: a slave that hears
  # nothing for 10 s is most often a master that stopped.
  cat "$work/late.err" >&2
  kill -0 "$app_pid" 2>/dev/null || echo "late_join_targets: the master had exited" >&2
  tail -5 "$work/master.err" >&2
  fail "the late slave failed"
}
kill "$app_pid" 2>/dev/null || true
wait "$app_pid" 2>/dev/null || true
pids=()
grep -q 'joined the running session at frame' "$work/late.err" ||
  { cat "$work/late.err" >&2; fail "the slave did not join late"; }
targets=$(sed -n 's/.*(+\([0-9]*\) render targets read back).*/\1/p' "$work/master.err" | head -1)
[ "${targets:-0}" = "$want_targets" ] || { grep journal "$work/master.err" >&2; fail "not $want_targets render targets read back: ${targets:-none}"; }
mkdir -p "$work/want"
for f in "$work/late"/frame_*.png; do
  [ -e "$work/master/$(basename "$f")" ] || fail "the master has no $(basename "$f")"
  ln -s "$work/master/$(basename "$f")" "$work/want/"
done
"$glcave" compare "$work/want" "$work/late" --max-diff 0 >"$work/compare.out" ||
  { grep -v ' ok$' "$work/compare.out" | head -5; fail "the late slave's frames differ from the master's"; }
grep -h 'joined the running session' "$work/late.err"
grep -h 'journal at frame' "$work/master.err" | head -1
echo "late_join_targets $mode: $(tail -1 "$work/compare.out" | cut -d' ' -f1-3), $want_targets render targets read back"
