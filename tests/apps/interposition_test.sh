#!/usr/bin/env bash
# e2e.interposition: the shim's exports and its three interception paths (see
# docs/netdriver-interposition.md). Starts its own Xvfb on a free display and stops it on
# exit; exits 77 (CTest: skipped) when Xvfb cannot start.
#   usage: interposition_test.sh SHIM.so INTERPOSE_CHECK [SECOND_INTERPOSER.so]
set -uo pipefail
shim=$1
check=$2
second=${3:-}
work=$(mktemp -d)
xvfb_pid=
cleanup() {
  [ -n "$xvfb_pid" ] && kill "$xvfb_pid" 2>/dev/null && wait "$xvfb_pid" 2>/dev/null
  rm -rf "$work"
}
trap cleanup EXIT
status=0

# 1. Exports: only gl*, glX*, egl* and the dl* interposers (netdriver/netdriver.map).
nm -D --defined-only "$shim" | awk '{print $NF}' | sed 's/@.*//' | sort -u >"$work/exports"
bad=$(grep -Ev '^(gl|egl|dl)' "$work/exports" || true)
echo "exports: $(wc -l <"$work/exports") defined dynamic symbols," \
  "$(grep -c '^glX' "$work/exports") glX*, $(grep -c '^gl[^X]' "$work/exports") gl*," \
  "$(grep -c '^egl' "$work/exports") egl*, dl*: $(grep '^dl' "$work/exports" | tr '\n' ' ')"
if [ -n "$bad" ]; then
  echo "FAIL exports outside gl*/glX*/egl*/dl*:"; echo "$bad" | head -20; status=1
fi

# 2. A display of its own.
if ! command -v Xvfb >/dev/null; then
  echo "SKIP: Xvfb is not installed (apt-get install xvfb)"; exit 77
fi
Xvfb -displayfd 3 -nolisten tcp -screen 0 320x240x24 3>"$work/display" 2>"$work/xvfb.log" &
xvfb_pid=$!
for _ in $(seq 50); do
  [ -s "$work/display" ] && break
  kill -0 "$xvfb_pid" 2>/dev/null || break
  sleep 0.1
done
if [ ! -s "$work/display" ]; then
  echo "SKIP: Xvfb did not start:"; tail -5 "$work/xvfb.log"; exit 77
fi
display=:$(head -1 "$work/display")
echo "Xvfb on $display"

# 3. Every wrapped name through every path, under LD_PRELOAD as a user runs it.
DISPLAY=$display LD_PRELOAD=$shim "$check" "$shim" "$work/exports" 2>"$work/stderr"
rc=$?
if [ $rc -eq 77 ]; then echo "SKIP: no display"; exit 77; fi
[ $rc -eq 0 ] || status=1
# A gl* name outside the GL model is reported once on stderr, by name.
if grep -q "glEGLImageTargetTexture2DOES is not intercepted" "$work/stderr"; then
  echo "ok   stderr names the unwrapped glEGLImageTargetTexture2DOES:" \
    "$(grep -m1 'glEGLImageTargetTexture2DOES' "$work/stderr")"
else
  echo "FAIL stderr does not report glEGLImageTargetTexture2DOES as not intercepted:"; cat "$work/stderr"
  status=1
fi

# 4. A second interposer preloaded after the shim still finds the real XOpenDisplay through
# dlsym(RTLD_NEXT), and every check above still holds.
if [ -n "$second" ]; then
  DISPLAY=$display LD_PRELOAD=$shim:$second "$check" "$shim" >"$work/second.out" 2>"$work/second.err"
  rc=$?
  if [ $rc -eq 0 ] && grep -q "reached libX11 through RTLD_NEXT" "$work/second.err"; then
    echo "ok   second interposer after the shim: $(grep -m1 second_interposer "$work/second.err");" \
      "interpose_check: $(tail -1 "$work/second.out")"
  else
    echo "FAIL second interposer after the shim (exit $rc):"
    tail -5 "$work/second.out"; grep second_interposer "$work/second.err"; status=1
  fi
fi
exit $status
