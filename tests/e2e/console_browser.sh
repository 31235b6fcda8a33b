#!/usr/bin/env bash
# The operator's console in a browser: glxgears on the 4 walls of configs/demo-4wall.json
# (160 x 160 pixels here) with `glcave run --console --dump`, and console_browser.py driving
# headless Chromium against the page (what it checks: the header of console_browser.py).
# Screenshots: $GLCAVE_CONSOLE_SHOTS (e.g. docs/console) if set, else the work folder.
# Skipped (77) without Xvfb, chromium, chromium-driver or python3-selenium.
# Usage: console_browser.sh GLCAVE CONFIG_TEMPLATE
set -euo pipefail
glcave=$1
template=$2
here=$(dirname "$0")
source "$here/lib.sh"
command -v chromium >/dev/null || skip "chromium is not installed"
command -v chromedriver >/dev/null || skip "chromium-driver is not installed"
/usr/bin/python3 -c "import selenium" 2>/dev/null || skip "python3-selenium is not installed"
start_xvfb
key=console-test-key-$$
liveness=1500
shots=${GLCAVE_CONSOLE_SHOTS:-$work/shots}
mkdir -p "$shots"
sed -e "s/\"group\": \"[^\"]*\"/\"group\": \"$(run_group 80)\"/" \
    -e "s/\"port\": [0-9]*/\"port\": $(run_port 48000)/" \
    -e 's/\[384, 384\]/[160, 160]/g' \
    -e 's/"origin": \[1.9, 1.3, 1.3\], "scale": 12/"origin": [0.9, 0.9, 4.2], "scale": 8/' \
    -e "s|\"tracker\": { \"source\": \"path\" }|\"tracker\": { \"source\": \"path\", \"hands\": { \"left\": { \"source\": \"path\" }, \"right\": { \"source\": \"path\" } } }, \"console\": { \"key\": \"$key\", \"liveness_ms\": $liveness }|" \
    "$template" >"$work/cave.json"
grep -q '"console"' "$work/cave.json" || fail "could not add the console section to the config"
grep -q '"hands"' "$work/cave.json" || fail "could not add the tracked hands to the config"
grep -q '"scale": 8' "$work/cave.json" || fail "could not move glxgears' scene in front of the front wall"

"$glcave" run --config "$work/cave.json" --frames 1000000 --dump "$work/dump" \
  --console "127.0.0.1:$(run_port 48010)" -- glxgears >"$work/run.log" 2>&1 &
run_pid=$!
pids+=("$run_pid")
for _ in $(seq 100); do
  grep -q "console at http" "$work/run.log" && break
  kill -0 "$run_pid" 2>/dev/null || { cat "$work/run.log"; fail "glcave run ended early"; }
  sleep 0.1
done
url=$(sed -n 's/^glcave run: console at \(http:[^?]*\).*/\1/p' "$work/run.log")
[ -n "$url" ] || { cat "$work/run.log"; fail "glcave run printed no console address"; }
echo "console: $url"
rc=0
/usr/bin/python3 "$here/console_browser.py" "$url" "$key" "$work/dump" "$shots" "$liveness" || rc=$?
kill -TERM "$run_pid" 2>/dev/null || true
wait "$run_pid" 2>/dev/null || true
[ "$rc" = 0 ] || { tail -20 "$work/run.log"; fail "console_browser.py failed"; }
# glcave run's own account of the two restarts: the crash counted, the operator's not.
grep -q "glcave run: wall left died (signal 9): started again (1 of 5)" "$work/run.log" ||
  { cat "$work/run.log"; fail "glcave run did not restart the killed slave"; }
grep -q "glcave run: wall right (signal 15): restarted by the operator" "$work/run.log" ||
  { cat "$work/run.log"; fail "glcave run did not log the operator's restart"; }
grep -q "glcave run: wall front (signal 15): restarted by the operator" "$work/run.log" ||
  { cat "$work/run.log"; fail "glcave run did not restart front for the operator"; }
if grep -q -E "wall (right|front) died" "$work/run.log"; then fail "the operator's restart was counted as a crash"; fi
grep -E "^glcave run: wall|restarted .* times" "$work/run.log" || true
# glcave run stopped its program and slaves on SIGTERM: none is left.
sleep 0.5
if pgrep -f -- "--config $work/cave.json" >/dev/null; then fail "processes of the run outlived it"; fi
echo "console_browser: passed"
