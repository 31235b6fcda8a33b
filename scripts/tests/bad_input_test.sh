#!/usr/bin/env bash
# Bad input to glcave-host: each case gives a clear message naming the file and line, and the
# expected exit code; never a crash.
# Usage: bad_input_test.sh GLCAVE_HOST PLUGIN_DIR
set -uo pipefail
host=$1
plugins=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
status=0

expect() {  # name, want-rc, want-substring, args...
  local name=$1 want_rc=$2 want=$3
  shift 3
  local out rc
  out=$(timeout 30 "$host" "$@" --headless --plugin-path "$plugins" 2>&1)
  rc=$?
  if [ $rc -ne "$want_rc" ] || [[ "$out" != *"$want"* ]]; then
    echo "FAIL $name: rc=$rc (want $want_rc), output:"; echo "$out" | sed 's/^/  /'
    status=1
  else
    echo "ok $name: $(grep -m1 -F -- "$want" <<<"$out")"
  fi
}

printf 'function OnInit() {\n  var x = ;\n}\n' >"$dir/syntax.js"
expect syntax-error 1 "syntax.js:2: SyntaxError" "$dir/syntax.js" --frames 1

printf 'var n = 0;\nfunction OnFrame(dt) {\n  n++;\n  if (n == 3) missing_function();\n}\n' >"$dir/runtime.js"
# Not strict: reported with the stack, the host keeps running all 5 frames.
expect runtime-error-reported 0 "runtime.js:4: ReferenceError: identifier 'missing_function' undefined" \
  "$dir/runtime.js" --frames 5
expect runtime-error-keeps-running 0 "5 frames, 0 asserts passed, 0 failed, 1 script errors" \
  "$dir/runtime.js" --frames 5
expect runtime-error-strict 1 "stopping (--strict)" "$dir/runtime.js" --frames 5 --strict

printf 'function OnInit() { GetSetting("speed", 1); }\n' >"$dir/settings.js"
expect unknown-setting 2 "--set sped: $dir/settings.js does not read this setting" \
  "$dir/settings.js" --frames 1 --set sped=3
expect bad-number-setting 1 "--set speed=fast: expected a number" "$dir/settings.js" --frames 1 \
  --set speed=fast --strict

printf 'function OnInit() { assert(1 + 1 == 3, "arithmetic"); }\n' >"$dir/assert.js"
expect failed-assert 1 "assert.js:1: assertion failed: arithmetic" "$dir/assert.js" --frames 1

assets=$(cd "$(dirname "$0")" && pwd)/assets
printf 'function OnInit() { LoadGltf("%s"); }\n' "$assets/truncated.gltf" >"$dir/trunc.js"
expect truncated-gltf 1 "truncated.gltf: [json.exception.parse_error.101] parse error at line" "$dir/trunc.js" --frames 1 --strict
printf 'function OnInit() { LoadGltf("%s"); }\n' "$assets/missing_buffer.gltf" >"$dir/nobuf.js"
expect gltf-missing-buffer 1 "missing.bin" "$dir/nobuf.js" --frames 1 --strict

expect missing-script 1 "nothere.js: cannot open the script" "$dir/nothere.js"
expect bad-option 2 "unknown option --colour" "$dir/assert.js" --colour red
exit $status
