#!/usr/bin/env bash
# FDP in broadcast mode (to 127.255.255.255) and in unicast mode (the sender sends to each
# receiver's address, receivers answer the sender's) on loopback: two receivers each get the
# stream byte-identical.
# Usage: modes_test.sh GLCAVE_FDP_BINARY
set -euo pipefail
tool=$1
here=$(dirname "$0")
source "$here/lib.sh"
dir=$(mktemp -d)

check() {  # tag
  local tx rx
  tx=$(summary "$dir/$1-send.log" send) || { cat "$dir/$1-send.log"; fail "$1: no sender summary"; }
  for r in a b; do
    rx=$(summary "$dir/$1-$r.log" recv) || { cat "$dir/$1-$r.log"; fail "$1: receiver $r printed no summary"; }
    [ "$(field "$rx" match)" = 1 ] && [ "$(field "$rx" hash)" = "$(field "$tx" hash)" ] ||
      fail "$1: receiver $r got a different stream"
  done
  echo "$1: 2 receivers, $(field "$tx" bytes) bytes, $(field "$tx" goodput_MBps) MB/s, byte-identical"
}

# Broadcast: receivers bound to the port on every address; the sender to the broadcast address.
b=(--mode broadcast --group 127.255.255.255 --port "$(run_port 44650)")
for r in a b; do
  timeout 60 "$tool" recv "${b[@]}" --name "$r" >"$dir/bcast-$r.log" 2>&1 &
  pids+=($!)
done
timeout 60 "$tool" send "${b[@]}" --expect a,b --bytes 32M >"$dir/bcast-send.log" 2>&1 ||
  { cat "$dir/bcast-send.log"; fail "broadcast sender failed"; }
for p in "${pids[@]}"; do wait "$p" || true; done
pids=()
check bcast

# Unicast: receivers on 127.0.0.2 and 127.0.0.3, the sender on 127.0.0.1.
timeout 60 "$tool" recv --mode unicast --interface 127.0.0.2 --port "$(run_port 44660)" --peers "127.0.0.1:$(run_port 44660)" \
  --name a >"$dir/ucast-a.log" 2>&1 &
pids+=($!)
timeout 60 "$tool" recv --mode unicast --interface 127.0.0.3 --port "$(run_port 44660)" --peers "127.0.0.1:$(run_port 44660)" \
  --name b >"$dir/ucast-b.log" 2>&1 &
pids+=($!)
timeout 60 "$tool" send --mode unicast --interface 127.0.0.1 --port "$(run_port 44660)" \
  --peers "127.0.0.2:$(run_port 44660),127.0.0.3:$(run_port 44660)" --expect a,b --bytes 32M >"$dir/ucast-send.log" 2>&1 ||
  { cat "$dir/ucast-send.log"; fail "unicast sender failed"; }
for p in "${pids[@]}"; do wait "$p" || true; done
pids=()
check ucast
rm -rf "$dir"
