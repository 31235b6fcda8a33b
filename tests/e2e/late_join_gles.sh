#!/usr/bin/env bash
# Late join into a GLES program's desktop scene (issue 9): glmark2-es2 draws its windows into
# textures once, when the scene starts; a slave that joins after that gets them from the
# master's journal, read back through a framebuffer and glReadPixels (GLES has no
# glGetTexImage). Its frames from the one it joins at must equal the master's (RGBA max
# difference 0), and the master must say it read render targets back.
# Usage: late_join_gles.sh SHIM_SO GLCAVE_SLAVE GLCAVE
set -euo pipefail
shim=$1
slave=$2
glcave=$3
here=$(dirname "$0")
source "$here/lib.sh"
command -v glmark2-es2 >/dev/null || skip "glmark2-es2 (glmark2-es2-x11) is not installed"
start_xvfb
group=$(run_group 76)
port=$(run_port 47600)
mkdir -p "$work/master" "$work/late"
GLCAVE_STREAM=1 GLCAVE_GROUP="$group" GLCAVE_PORT="$port" GLCAVE_INTERFACE=127.0.0.1 \
  GLCAVE_EXPECT=0 GLCAVE_DUMP_MASTER="$work/master" LD_PRELOAD="$shim" \
  timeout 120 glmark2-es2 -s 160x120 -b build:duration=1 -b desktop:duration=3 \
  >"$work/master.out" 2>"$work/master.err" &
app=$!
pids+=("$app")
# Into the desktop scene: build runs 1 s from the first frame, desktop the 3 s after it
# (glmark2's stdout is buffered, so its scene lines come too late to go by).
for _ in $(seq 300); do
  [ -e "$work/master/frame_000001.png" ] && break
  sleep 0.1
done
sleep 2
"$slave" --name late --group "$group" --port "$port" --interface 127.0.0.1 --dump "$work/late" \
  --timeout-ms 10000 >"$work/late.out" 2>"$work/late.err" ||
  { cat "$work/late.err" >&2; fail "the late slave failed"; }
wait "$app" || { tail -5 "$work/master.err" >&2; fail "glmark2-es2 under the shim failed"; }
pids=()
grep -q 'joined the running session at frame' "$work/late.err" ||
  { cat "$work/late.err" >&2; fail "the slave did not join late"; }
targets=$(sed -n 's/.*(+\([0-9]*\) render targets read back).*/\1/p' "$work/master.err" | head -1)
[ "${targets:-0}" -gt 0 ] || { cat "$work/master.err" >&2; fail "no render target was read back"; }
nm=$(ls "$work/master" | grep -c '^frame_.*\.png$')
rm -f "$work/late/$(printf 'frame_%06d.png' $((nm + 1)))"
mkdir -p "$work/want"
for f in "$work/late"/frame_*.png; do ln -s "$work/master/$(basename "$f")" "$work/want/"; done
"$glcave" compare "$work/want" "$work/late" --max-diff 0 >"$work/compare.out" ||
  { grep -v ' ok$' "$work/compare.out" | head -5; fail "the late slave's frames differ from the master's"; }
grep -h 'joined the running session' "$work/late.err"
grep -h 'journal at frame' "$work/master.err"
echo "late_join_gles: $(tail -1 "$work/compare.out" | cut -d' ' -f1-3), $targets render targets read back"
