#!/usr/bin/env bash
# The bench stream's end-to-end checks (--verify, common/bulk_stream.h) on loopback
# multicast: a crc32c stream matches at a crc32c receiver and is refused (match=0, the
# check's name differs) by receivers expecting blake2b or none; a stream with --verify none
# (order, count, bytes) matches at a none receiver; the sender's flush succeeds either way.
# Usage: verify_modes_test.sh GLCAVE_FDP_BINARY
set -euo pipefail
tool=$1
here=$(dirname "$0")
source "$here/lib.sh"
dir=$(mktemp -d)

run() { # tag sender-check receiver-name:check...
  local tag=$1 check=$2 expect="" r
  shift 2
  local net=(--group "$(run_group 78)" --port "$(run_port 44680)" --interface 127.0.0.1
    --datagram-size 8000)
  pids=()
  for r in "$@"; do
    timeout 60 "$tool" recv "${net[@]}" --name "${r%%:*}" --verify "${r#*:}" \
      >"$dir/$tag-${r%%:*}.log" 2>&1 &
    pids+=($!)
    expect+="${expect:+,}${r%%:*}"
  done
  timeout 60 "$tool" send "${net[@]}" --expect "$expect" --bytes 48M --max-size 4M \
    --verify "$check" >"$dir/$tag-send.log" 2>&1 || { cat "$dir/$tag-send.log"; fail "$tag: sender failed"; }
  for p in "${pids[@]}"; do wait "$p" || true; done
  pids=()
}
want() { # tag name match(0|1) [hash]
  local rx
  rx=$(summary "$dir/$1-$2.log" recv) || { cat "$dir/$1-$2.log"; fail "$1: $2 printed no summary"; }
  echo "$rx"
  [ "$(field "$rx" match)" = "$3" ] || fail "$1: $2 match=$(field "$rx" match), want $3"
  [ -z "${4:-}" ] || [ "$(field "$rx" hash)" = "$4" ] || fail "$1: $2 hash differs from the sender's"
}

run crc crc32c a:crc32c b:blake2b c:none
tx=$(summary "$dir/crc-send.log" send)
echo "$tx"
h=$(field "$tx" hash)
[[ $h == crc32c:???????? ]] || fail "crc: sender's check '$h' is not a crc32c"
want crc a 1 "$h"
want crc b 0
want crc c 0

run none none a:none b:none
tx=$(summary "$dir/none-send.log" send)
[ "$(field "$tx" hash)" = none:- ] || fail "none: sender's check is '$(field "$tx" hash)'"
want none a 1 none:-
want none b 1 none:-
rm -rf "$dir"
echo "verify modes: crc32c and none match only a receiver with the same check"
