#!/usr/bin/env bash
# glcave-host --window under a private Xvfb (js.host_window): a few frames in a GLFW window,
# keyboard input from --events, frames dumped; and --window without a display fails in one line.
# Usage: window_test.sh GLCAVE_HOST
set -uo pipefail
host=$1
here=$(cd "$(dirname "$0")" && pwd)
source "$here/../../tests/e2e/lib.sh"
status=0

out=$(env -u DISPLAY timeout 30 "$host" "$here/window_input.js" --window --frames 3 2>&1)
rc=$?
if [ $rc -ne 1 ] || [ "$(wc -l <<<"$out")" -ne 1 ] || [[ "$out" != *"glfw: cannot initialise"* ]]; then
  echo "FAIL no-display: rc=$rc, output:"; echo "$out" | sed 's/^/  /'; status=1
else
  echo "ok no-display: $out"
fi

start_xvfb
out=$(timeout 60 "$host" "$here/window_input.js" --window --size 160x120 --frames 30 --strict \
  --events "$here/assets/input_events.jsonl" --dump "$work/frames" 2>&1)
rc=$?
echo "$out" | tail -3
[ $rc -eq 0 ] || { echo "FAIL window run: rc=$rc"; status=1; }
[[ "$out" == *"30 frames, "*" 0 failed, 0 script errors"* ]] || { echo "FAIL window summary"; status=1; }
n=$(ls "$work/frames" 2>/dev/null | wc -l)
[ "$n" -eq 30 ] || { echo "FAIL: $n frames dumped, want 30"; status=1; }
echo "ok window: $n frames dumped"

# Real X events through GLFW's callbacks (the window opens at the root's top left).
python3 "$here/xtest_send.py" 40 30 a 30 0.3 &
pids+=($!)
out=$(timeout 60 "$host" "$here/window_realkey.js" --window --size 160x120 --strict 2>&1)
rc=$?
echo "$out" | tail -2
[ $rc -eq 0 ] && [[ "$out" == *" 0 failed, 0 script errors"* ]] || { echo "FAIL real X input: rc=$rc"; status=1; }
exit $status
