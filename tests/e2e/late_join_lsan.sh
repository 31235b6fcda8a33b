#!/usr/bin/env bash
# LeakSanitizer over a late join (issue 9): glmark2 (build, texture, desktop, shading, buffer)
# under the normal shim; 2.5 s later the ASan+UBSan build of glcave-slave (OSMesa back end)
# joins the running session through the state journal and replays to the end. It must exit 0
# (LeakSanitizer makes it exit non-zero on a leak), with no replay failure and no decode
# error. Mesa's own allocations are suppressed (tests/e2e/mesa_lsan.supp). Run by
# scripts/test.sh after the ASan unit tier.
# Usage: late_join_lsan.sh SHIM_SO ASAN_GLCAVE_SLAVE
set -euo pipefail
shim=$1
slave=$2
here=$(dirname "$0")
source "$here/lib.sh"
command -v glmark2 >/dev/null || skip "glmark2 (glmark2-x11) is not installed"
[ -x "$slave" ] || skip "no sanitized slave at $slave"
start_xvfb
group=$(run_group 75)
port=$(run_port 47500)
args=()
for s in build texture desktop shading:shading=phong buffer; do args+=(-b "$s:duration=1.5"); done
GLCAVE_STREAM=1 GLCAVE_GROUP="$group" GLCAVE_PORT="$port" GLCAVE_INTERFACE=127.0.0.1 \
  GLCAVE_EXPECT=0 LD_PRELOAD="$shim" timeout 120 glmark2 -s 160x120 "${args[@]}" \
  >"$work/master.out" 2>"$work/master.err" &
app=$!
pids+=("$app")
sleep 2.5
rc=0
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  LSAN_OPTIONS=suppressions=$here/mesa_lsan.supp timeout 120 "$slave" --name late \
  --group "$group" --port "$port" --interface 127.0.0.1 --backend osmesa --timeout-ms 10000 \
  >"$work/late.out" 2>"$work/late.err" || rc=$?
wait "$app" || true
pids=()
grep -q 'joined the running session at frame' "$work/late.err" ||
  { cat "$work/late.err" >&2; fail "the sanitized slave did not join late"; }
[ "$rc" -eq 0 ] || { cat "$work/late.err" >&2; fail "the sanitized slave exited $rc"; }
line=$(grep '^slave ' "$work/late.out")
[ "$(field "$line" failed)" -eq 0 ] || fail "frames failed to replay"
[ "$(field "$line" decode_errors)" -eq 0 ] || fail "decode errors"
grep -h 'joined the running session' "$work/late.err"
echo "late_join_lsan: $(field "$line" frames) frames after joining at frame $(field "$line" joined_at_frame), no leak, no sanitizer report"
