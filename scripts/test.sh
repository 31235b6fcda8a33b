#!/usr/bin/env bash
# Builds everything (scripts/setup.sh) and runs the whole test suite:
#   1. every CTest test of the normal build (unit, gl, e2e, net tiers),
#   2. the non-GL unit tests again under ASan + UBSan,
#   2b. a late join with the sanitized slave under LeakSanitizer, and glmark2 under the
#       sanitized shim (ASan, UBSan, the shim's own leaks),
#   3. each libFuzzer target for GLCAVE_FUZZ_SECONDS (default 30) seconds.
# Exits non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh

fuzz_seconds=${GLCAVE_FUZZ_SECONDS:-30}
status=0

echo "== ctest (build/)"
ctest --test-dir build --output-on-failure -j 2 || status=1

echo "== ctest under ASan+UBSan (build-asan/, unit tier)"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan --output-on-failure -j 2 -L unit || status=1

echo "== LeakSanitizer over a late join (the sanitized slave, tests/e2e/late_join_lsan.sh)"
tests/e2e/late_join_lsan.sh build/netdriver/libglcave_netdriver.so build-asan/slave/glcave-slave ||
  { rc=$?; [ "$rc" -eq 77 ] || status=1; }
echo "== AddressSanitizer + LeakSanitizer over the shim (tests/e2e/shim_lsan.sh)"
tests/e2e/shim_lsan.sh build-asan/netdriver/libglcave_netdriver.so build/slave/glcave-slave ||
  { rc=$?; [ "$rc" -eq 77 ] || status=1; }

echo "== fuzz (${fuzz_seconds}s per target)"
for f in build-fuzz/tests/fuzz/fuzz_*; do
  [ -x "$f" ] || continue
  name=$(basename "$f")
  corpus=tests/fuzz/corpus/${name#fuzz_}
  work=$(mktemp -d)
  if "$f" -max_total_time="$fuzz_seconds" -print_final_stats=1 "$work" "$corpus" >"$work/log" 2>&1; then
    echo "$name: ok ($(grep -o 'stat::number_of_executed_units: [0-9]*' "$work/log" | awk '{print $2}') runs)"
  else
    echo "$name: FAILED"; tail -40 "$work/log"; status=1
  fi
  rm -rf "$work"
done

exit $status
