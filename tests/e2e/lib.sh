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
