#!/usr/bin/env bash
# One sender and four receiver processes on loopback multicast: GLCAVE_LOOPBACK_BYTES
# (default 1 GiB) of messages of mixed sizes, 1 B to 16 MiB, delivered byte-identical to
# every receiver (BLAKE2b of the whole stream compared), nothing lost, window never exceeded.
# Usage: loopback_test.sh GLCAVE_FDP_BINARY
set -euo pipefail
tool=$1
here=$(dirname "$0")
source "$here/lib.sh"
bytes=${GLCAVE_LOOPBACK_BYTES:-1G}
dir=$(mktemp -d)
net=(--group "$(run_group 61)" --port "$(run_port 44610)" --interface 127.0.0.1 --datagram-size 60000)

for n in front left right floor; do
  timeout 120 "$tool" recv "${net[@]}" --name "$n" >"$dir/$n.log" 2>&1 &
  pids+=($!)
done
timeout 120 "$tool" send "${net[@]}" --expect front,left,right,floor --bytes "$bytes" \
  --max-size 16M >"$dir/send.log" 2>&1 || { cat "$dir/send.log"; fail "sender failed"; }
for p in "${pids[@]}"; do wait "$p" || true; done

tx=$(summary "$dir/send.log" send)
echo "$tx"
want=$(field "$tx" hash)
[ -n "$want" ] || fail "no sender hash"
for n in front left right floor; do
  rx=$(summary "$dir/$n.log" recv) || { cat "$dir/$n.log"; fail "$n printed no summary"; }
  echo "$rx"
  [ "$(field "$rx" match)" = 1 ] || fail "$n: stream differs"
  [ "$(field "$rx" hash)" = "$want" ] || fail "$n: hash differs from the sender's"
  [ "$(field "$rx" messages)" = "$(field "$tx" messages)" ] || fail "$n: message count differs"
  [ "$(field "$rx" overflow)" = 0 ] || fail "$n: window exceeded"
  [ "$(field "$rx" lost)" = 0 ] || fail "$n: data lost"
done
rm -rf "$dir"
echo "loopback: 4 receivers, $(field "$tx" bytes) bytes each, byte-identical"
