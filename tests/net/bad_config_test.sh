#!/usr/bin/env bash
# Bad network settings on the command line and in a config file: each gives one line on
# stderr that names the field, and exit code 2; never a crash, never a silent default.
# Usage: bad_config_test.sh GLCAVE_FDP_BINARY
set -uo pipefail
tool=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
status=0

check() {  # expected-substring, args...
  local want=$1
  shift
  local out rc
  out=$(timeout 10 "$tool" recv --name t "$@" 2>&1 >/dev/null)
  rc=$?
  local lines
  lines=$(printf '%s\n' "$out" | grep -c .)
  if [ $rc -ne 2 ] || [ "$lines" -ne 1 ] || [[ "$out" != *"$want"* ]]; then
    echo "FAIL ($*): rc=$rc, want one line containing '$want', got: $out"
    status=1
  else
    echo "ok: $out"
  fi
}

check "net.group" --group 10.1.2.3
check "--port" --port 70000
check "net.port" --port 0
check "net.datagram_size" --datagram-size 70000
check "net.datagram_size" --datagram-size 40
check "net.key" --key abcd
check "net.key" --key "zz$(printf '0%.0s' {1..62})"
check "net.interface" --interface not-an-address
check "--mode" --mode carrier-pigeon
check "--port" --port lots
check "--verify" --verify sha1
check "--send-buffer" --send-buffer 10
check "--send-buffer" --send-buffer many

printf '{ "net": { "group": "239.1.2.3", "port": 99999 } }' >"$dir/bad.json"
check "net.port" --config "$dir/bad.json"
printf '{ "net": { "group": "239.1.2.3", "port": 4000, }' >"$dir/syntax.json"
check "syntax.json:1:" --config "$dir/syntax.json"
check "$dir/missing.json" --config "$dir/missing.json"
exit $status
