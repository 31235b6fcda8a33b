# Shared helpers of the end-to-end tests (sourced): a private Xvfb, per-run ports and groups,
# every started process killed on exit.

pids=()
xvfb_pid=
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  [ -n "$xvfb_pid" ] && kill "$xvfb_pid" 2>/dev/null || true
  wait 2>/dev/null || true
  [ -n "${work:-}" ] && [ -z "${GLCAVE_KEEP:-}" ] && rm -rf "$work"
  return 0
}
trap cleanup EXIT

fail() { echo "FAIL: $*" >&2; exit 1; }
skip() { echo "SKIP: $*" >&2; exit 77; }

# field LINE KEY: the value of key=value in a summary line.
field() { tr ' ' '\n' <<<"$1" | sed -n "s/^$2=//p"; }

# A port and a multicast group for this run (as tests/net/lib.sh): two runs on one host must
# not hear each other.
run_slot=$(($$ % 200 + 20))
run_port() { echo "${GLCAVE_TEST_PORT:-$(($1 + run_slot * 7))}"; } # run_port BASE
run_group() { echo "${GLCAVE_TEST_GROUP:-239.255.$1.$run_slot}"; }  # run_group THIRD-OCTET
# GLCAVE_TEST_PORT, GLCAVE_TEST_GROUP, GLCAVE_TEST_DISPLAY (an X server already running, e.g.
# :83): fixed values for manual runs beside other users of the host.

work=$(mktemp -d)

# start_xvfb: a private X server on a free display number (no TCP); sets DISPLAY. Skips the
# test (77) when no Xvfb can start.
start_xvfb() {
  if [ -n "${GLCAVE_TEST_DISPLAY:-}" ]; then
    [ -S "/tmp/.X11-unix/X${GLCAVE_TEST_DISPLAY#:}" ] || skip "no X server on $GLCAVE_TEST_DISPLAY"
    export DISPLAY=$GLCAVE_TEST_DISPLAY
    return 0
  fi
  command -v Xvfb >/dev/null || skip "Xvfb is not installed"
  local n=$((100 + $$ % 400)) tries
  for tries in 1 2 3 4 5; do
    if [ ! -e "/tmp/.X$n-lock" ] && [ ! -e "/tmp/.X11-unix/X$n" ]; then
      Xvfb ":$n" -nolisten tcp -screen 0 640x480x24 >"$work/xvfb-$n.log" 2>&1 &
      xvfb_pid=$!
      for _ in $(seq 100); do
        [ -S "/tmp/.X11-unix/X$n" ] && { export DISPLAY=":$n"; return 0; }
        kill -0 "$xvfb_pid" 2>/dev/null || break
        sleep 0.1
      done
      kill "$xvfb_pid" 2>/dev/null || true
      wait "$xvfb_pid" 2>/dev/null || true
      xvfb_pid=
    fi
    n=$((n + 1))
  done
  cat "$work"/xvfb-*.log >&2 2>/dev/null || true
  skip "Xvfb could not start (tried displays :$((100 + $$ % 400)) .. :$n)"
}

# stream_compare NAME JOIN SKIP_FIRST APP [ARGS...]: APP ARGS FRAMES under the shim ($shim),
# streaming to one glcave-slave ($slave) on $group:$port (run_group, run_port); the slave's
# frames must equal the master's (`$glcave compare --max-diff 0 --ignore-alpha`). JOIN stream:
# the slave is there from the start, 30 frames. JOIN late: it joins once the master dumped
# frame 10 and replays 30 frames; its first SKIP_FIRST frames are not compared (e.g. queries of
# the frame before the join never ran there); at least 20 must be. Needs start_xvfb first.
# (cond_render.sh, copy_query.sh and query_cases.sh run their programs through it.)
stream_compare() {
  local name=$1 join=$2 skip_first=$3
  shift 3
  local net=(--group "$group" --port "$port" --interface 127.0.0.1)
  local env_net=(GLCAVE_STREAM=1 GLCAVE_GROUP="$group" GLCAVE_PORT="$port" GLCAVE_INTERFACE=127.0.0.1)
  mkdir -p "$work/master" "$work/slave"
  local line
  if [ "$join" = stream ]; then
    local frames=30
    timeout 120 "$slave" --name wall "${net[@]}" --dump "$work/slave" --timeout-ms 20000 \
      >"$work/slave.out" 2>"$work/slave.err" &
    pids+=($!)
    env "${env_net[@]}" GLCAVE_EXPECT=wall GLCAVE_WAIT_MS=10000 GLCAVE_MAX_FRAMES="$frames" \
      GLCAVE_DUMP_MASTER="$work/master" LD_PRELOAD="$shim" timeout 120 "$@" 1000 \
      >"$work/master.out" 2>"$work/master.err" ||
      { cat "$work/master.err" >&2; fail "$name: the program under the shim failed"; }
    wait "${pids[0]}" || { cat "$work/slave.err" >&2; fail "$name: the slave failed"; }
    pids=()
    line=$(grep '^slave ' "$work/slave.out") || fail "$name: the slave printed no summary"
    [ "$(field "$line" frames)" -eq "$frames" ] ||
      fail "$name: the slave replayed $(field "$line" frames) of $frames frames"
    [ "$(ls "$work/master" | grep -c "^frame_.*\.png$")" -eq "$frames" ] ||
      fail "$name: the master dumped too few frames"
    [ "$(field "$line" failed)" -eq 0 ] || { cat "$work/slave.err" >&2; fail "$name: frames failed to replay"; }
    "$glcave" compare "$work/master" "$work/slave" --max-diff 0 --ignore-alpha >"$work/compare.out" ||
      { grep -v ' ok$' "$work/compare.out" | head -5; fail "$name: the slave's frames differ from the master's"; }
    echo "$name: $(tail -1 "$work/compare.out")"
    return 0
  fi
  [ "$join" = late ] || fail "$name: unknown JOIN '$join' (stream or late)"
  env "${env_net[@]}" GLCAVE_EXPECT=0 GLCAVE_DUMP_MASTER="$work/master" LD_PRELOAD="$shim" \
    timeout 120 "$@" 20000 >"$work/master.out" 2>"$work/master.err" &
  local app_pid=$!
  pids+=("$app_pid")
  for _ in $(seq 300); do
    [ -e "$work/master/frame_000010.png" ] && break
    sleep 0.05
  done
  [ -e "$work/master/frame_000010.png" ] ||
    { cat "$work/master.err" >&2; fail "$name: the master did not get to frame 10"; }
  "$slave" --name late "${net[@]}" --dump "$work/slave" --frames 30 --timeout-ms 10000 \
    >"$work/slave.out" 2>"$work/slave.err" ||
    { cat "$work/slave.err" >&2; fail "$name: the late slave failed"; }
  kill "$app_pid" 2>/dev/null || true
  wait "$app_pid" 2>/dev/null || true
  pids=()
  grep -q 'joined the running session at frame' "$work/slave.err" ||
    { cat "$work/slave.err" >&2; fail "$name: the slave did not join late"; }
  line=$(grep '^slave ' "$work/slave.out") || fail "$name: the slave printed no summary"
  [ "$(field "$line" failed)" -eq 0 ] || { cat "$work/slave.err" >&2; fail "$name: frames failed to replay"; }
  mkdir -p "$work/want" "$work/got"
  local n=0 f
  for f in $(ls "$work/slave" | grep '^frame_.*\.png$' | sort); do
    n=$((n + 1))
    [ "$n" -le "$skip_first" ] && continue
    [ -e "$work/master/$f" ] || fail "$name: the master has no $f"
    ln -s "$work/master/$f" "$work/want/"
    ln -s "$work/slave/$f" "$work/got/"
  done
  [ "$(ls "$work/got" | wc -l)" -ge 20 ] || fail "$name: the late slave dumped too few frames"
  "$glcave" compare "$work/want" "$work/got" --max-diff 0 --ignore-alpha >"$work/compare.out" ||
    { grep -v ' ok$' "$work/compare.out" | head -5; fail "$name: the late slave's frames differ from the master's"; }
  grep -h 'joined the running session' "$work/slave.err"
  echo "$name: $(tail -1 "$work/compare.out") (after the first $skip_first)"
}

# late_wall_run TIMEOUT_MS APP [ARGS...]: `$glcave run --config $work/wall.json --frames
# $frames --dump $work/run -- APP ARGS` in the background; once its wall "front" dumped frame 8,
# a second glcave-slave of that wall ($slave, --timeout-ms TIMEOUT_MS) joins late, dumping into
# $work/late. Waits for both, checks the second joined late, and sets `scaled` and `restored`
# from its summary (offscreen_scaled, offscreen_restored). (library_wall_late.sh, screen_late.sh)
late_wall_run() {
  local timeout_ms=$1
  shift
  "$glcave" run --config "$work/wall.json" --frames "$frames" --dump "$work/run" -- "$@" \
    >"$work/run.log" 2>&1 &
  local run=$!
  pids+=("$run")
  for _ in $(seq 600); do
    [ -e "$work/run/front/frame_000008.png" ] && break
    kill -0 "$run" 2>/dev/null || break
    sleep 0.05
  done
  [ -e "$work/run/front/frame_000008.png" ] ||
    { cat "$work/run.log"; fail "the early wall did not get to frame 8"; }
  "$slave" --name late --config "$work/wall.json" --wall front --dump "$work/late" \
    --timeout-ms "$timeout_ms" >"$work/late.out" 2>"$work/late.err" &
  local late=$!
  pids+=("$late")
  wait "$run" || { cat "$work/run.log"; fail "glcave run failed"; }
  wait "$late" || { cat "$work/late.err"; fail "the late slave failed"; }
  pids=()
  grep -h 'joined the running session at frame' "$work/late.err" ||
    { cat "$work/late.err"; fail "the late slave did not join late"; }
  local summary
  summary=$(grep -h 'offscreen_scaled=' "$work/late.out" | tail -1)
  scaled=$(field "$summary" offscreen_scaled)
  restored=$(field "$summary" offscreen_restored)
  echo "the late slave allocated ${scaled:-no} screen-sized images at the wall's size and resampled" \
    "the journal's pixels into ${restored:-none}"
}
