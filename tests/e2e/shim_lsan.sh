#!/usr/bin/env bash
# AddressSanitizer + LeakSanitizer over the shim (issue 9): glmark2 (build, texture, desktop:
# uploads, deletions as scenes change, render targets read back for a late joiner) runs with
# the ASan+UBSan build of libglcave_netdriver.so preloaded after libasan, streaming to a wall
# that is there from the start and to one that joins late through the journal (the shim's
# snapshot and its journal channel). Any ASan or UBSan error in the process fails the test.
# glmark2 and Mesa are not sanitized and leak at exit on their own, so the leak report is
# read, not trusted whole: a leak fails the test when the first frame past the allocator is
# the shim's own code (a symbolized function in libglcave_netdriver.so), i.e. memory the shim
# allocated and lost. What Mesa allocates inside a GL call the shim forwards is Mesa's.
# Run by scripts/test.sh after the ASan unit tier.
# Usage: shim_lsan.sh ASAN_SHIM_SO GLCAVE_SLAVE
set -euo pipefail
shim=$1
slave=$2
here=$(dirname "$0")
source "$here/lib.sh"
command -v glmark2 >/dev/null || skip "glmark2 (glmark2-x11) is not installed"
[ -f "$shim" ] || skip "no sanitized shim at $shim"
asan=$(gcc -print-file-name=libasan.so)
[ -f "$asan" ] || skip "no libasan.so ($asan)"
# The leak verdict reads function names: without a symbolizer no frame would be the shim's.
symbolizer=$(command -v llvm-symbolizer-14 || command -v llvm-symbolizer || true)
[ -n "$symbolizer" ] || fail "no llvm-symbolizer (package llvm-14, scripts/setup.sh): the leak report could not name the shim's frames"
start_xvfb
group=$(run_group 76)
port=$(run_port 47560)
net=(--group "$group" --port "$port" --interface 127.0.0.1)
timeout 120 "$slave" --name w1 "${net[@]}" --timeout-ms 10000 >"$work/w1.out" 2>"$work/w1.err" &
pids+=($!)
args=()
for s in build texture desktop buffer; do args+=(-b "$s:duration=1.2"); done
GLCAVE_STREAM=1 GLCAVE_GROUP="$group" GLCAVE_PORT="$port" GLCAVE_INTERFACE=127.0.0.1 \
  GLCAVE_EXPECT=w1 GLCAVE_WAIT_MS=10000 LD_PRELOAD="$asan:$shim" \
  ASAN_SYMBOLIZER_PATH="$symbolizer" \
  ASAN_OPTIONS=detect_leaks=1:verify_asan_link_order=0:log_path="$work/asan":exitcode=0 \
  UBSAN_OPTIONS=print_stacktrace=1:log_path="$work/ubsan" \
  timeout 180 glmark2 -s 160x120 "${args[@]}" >"$work/master.out" 2>"$work/master.err" &
app=$!
pids+=("$app")
sleep 3
timeout 120 "$slave" --name late "${net[@]}" --timeout-ms 10000 >"$work/late.out" \
  2>"$work/late.err" || true
rc=0
wait "$app" || rc=$?
pids=()
[ "$rc" -eq 0 ] || { tail -20 "$work/master.err" >&2; fail "glmark2 under the sanitized shim exited $rc"; }
grep -q 'glmark2 Score' "$work/master.out" || fail "glmark2 did not finish its benchmarks"
grep -q 'joined the running session at frame' "$work/late.err" ||
  { cat "$work/late.err" >&2; fail "the late wall did not join through the journal"; }
reports=$(ls "$work"/asan.* "$work"/ubsan.* 2>/dev/null || true)
[ -n "$reports" ] || fail "no sanitizer report written (was the sanitized shim loaded?)"
if grep -l -E "ERROR: AddressSanitizer|runtime error:" $reports >/dev/null 2>&1; then
  grep -h -A30 -E "ERROR: AddressSanitizer|runtime error:" $reports | head -60 >&2
  fail "a sanitizer error in the process running the shim"
fi
grep -q "ERROR: LeakSanitizer" $reports || fail "LeakSanitizer did not run at exit"
# Each leak: its header line and its frames; ours when frame #1 is a named function of the
# shim ("in FUNC ... libglcave_netdriver.so" or a source path of this repository).
verdict=$(awk -v root="$(cd "$here/../.." && pwd)" '
  /^(Direct|Indirect) leak of/ { total++; header = $0; want = 1; next }
  want && /^ *#1 / {
    want = 0
    if ($0 ~ / in / && ($0 ~ /libglcave_netdriver/ || index($0, root "/"))) { ours++; print "OURS " header; print "     " $0 }
  }
  END { printf "leaks=%d ours=%d\n", total, ours }' $reports)
echo "$verdict" | grep '^OURS\|^     ' >&2 || true
ours=$(echo "$verdict" | tail -1 | sed 's/.*ours=//')
total=$(echo "$verdict" | tail -1 | sed 's/leaks=\([0-9]*\).*/\1/')
[ "$ours" -eq 0 ] || fail "$ours leak(s) allocated by the shim's own code (above)"
line=$(grep '^slave ' "$work/late.out")
echo "shim_lsan: glmark2 ran its benchmarks under the ASan+UBSan shim with no sanitizer error; late wall joined at frame $(field "$line" joined_at_frame); $total leak record(s) at exit, none allocated by the shim (glmark2's and Mesa's own)"
