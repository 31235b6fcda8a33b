#!/usr/bin/env bash
# A network partition and its heal (issue 9): glmark2 under the shim on a master namespace host
# streams to two wall slaves on two more, swap-locked. Wall w2 is cut off (every UDP datagram
# between it and the others dropped, both ways) for CUT seconds, longer than the master's
# dead timeout (2 s), so the master drops it from the barrier and the stream and retires the
# data it missed; then the cut heals. w2 must notice the loss (the sender can no longer
# repair it), rebuild its state from the master's journal and go on: every frame w1 and w2
# dumped must equal the master's (RGBA max difference 0), w2 with one rejoin, w1 with none.
# Usage: netns_partition_test.sh GLCAVE_NETDRIVER_SO GLCAVE_SLAVE GLCAVE_COMPARE [CUT (4)]
# Needs root, ip netns, nft, Xvfb and glmark2; exits 77 with one line why where they are missing.
set -u
shim=$1
slave=$2
compare=$3
cut=${4:-4}

skip() { echo "netns_partition_test: SKIPPED: $*"; exit 77; }
fail() { echo "netns_partition_test: FAIL: $*" >&2; exit 1; }
[ "$(id -u)" -eq 0 ] || skip "needs root to create network namespaces"
command -v ip >/dev/null 2>&1 || skip "'ip' (iproute2) not found"
command -v nft >/dev/null 2>&1 || skip "'nft' (nftables) not found"
command -v Xvfb >/dev/null 2>&1 || skip "Xvfb not found"
command -v glmark2 >/dev/null 2>&1 || skip "glmark2 not found"

p="gcp$$"
hosts="m w1 w2"
walls="w1 w2"
logs=$(mktemp -d /tmp/gcv-part.XXXXXX)
pids=()
xvfb=
cleanup() {
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null; done
  [ -n "$xvfb" ] && kill "$xvfb" 2>/dev/null
  wait 2>/dev/null
  declare -F delete_hosts >/dev/null && delete_hosts
  [ -z "${GLCAVE_KEEP:-}" ] && rm -rf "$logs"
}
trap cleanup EXIT
source "$(dirname "$0")/netns_lib.sh"
make_hosts

start_ns_xvfb

# cut_w2 on|off: drop every UDP datagram w2 receives, and every one the others get from it.
cut_w2() {
  local h
  for h in w2 m w1; do ip netns exec "$p-$h" nft delete table inet gcvcut 2>/dev/null; done
  [ "$1" = on ] || return 0
  ip netns exec "$p-w2" nft -f - <<EOF2 || fail "nft rule in w2"
table inet gcvcut {
  chain in {
    type filter hook input priority 0; policy accept;
    meta l4proto udp drop
  }
}
EOF2
  for h in m w1; do
    ip netns exec "$p-$h" nft -f - <<EOF2 || fail "nft rule in $h"
table inet gcvcut {
  chain in {
    type filter hook input priority 0; policy accept;
    ip saddr $(addr_of w2) meta l4proto udp drop
  }
}
EOF2
  done
}

group=239.255.79.20
port=44796
for w in $walls; do
  mkdir -p "$logs/$w"
  ip netns exec "$p-$w" timeout 200 "$slave" --name "$w" --group $group --port $port \
    --interface "$(addr_of "$w")" --timeout-ms 30000 --barrier master,w1,w2 --dump "$logs/$w" \
    >"$logs/$w.out" 2>"$logs/$w.err" &
  pids+=($!)
done
args=()
for s in texture shading:shading=phong buffer ideas; do args+=(-b "$s:duration=$((cut + 1))"); done
mkdir -p "$logs/master"
ip netns exec "$p-m" env DISPLAY=":$n" LD_PRELOAD="$shim" GLCAVE_STREAM=1 \
  GLCAVE_GROUP=$group GLCAVE_PORT=$port GLCAVE_INTERFACE="$(addr_of m)" \
  GLCAVE_EXPECT=w1,w2 GLCAVE_WAIT_MS=20000 GLCAVE_BARRIER=1 GLCAVE_DUMP_MASTER="$logs/master" \
  timeout 200 glmark2 -s 120x90 "${args[@]}" >"$logs/master.out" 2>"$logs/master.err" &
master=$!
for _ in $(seq 300); do
  [ "$(ls "$logs/master" | wc -l)" -ge 50 ] && break
  sleep 0.1
done
cut_w2 on
echo "w2 cut off after $(ls "$logs/master" | wc -l) master frames, for $cut s"
sleep "$cut"
cut_w2 off
echo "healed after $(ls "$logs/master" | wc -l) master frames"
wait "$master" || { tail -5 "$logs/master.err"; fail "glmark2 under the shim failed"; }
for pid in "${pids[@]}"; do wait "$pid" || { cat "$logs"/w*.err >&2; fail "a slave failed"; }; done
pids=()
grep -h "^glcave: node\|^glcave: fdp\|^glcave: journal\|streamed" "$logs/master.err"
for w in $walls; do
  line=$(grep '^slave ' "$logs/$w.out")
  rejoins=$(echo "$line" | tr ' ' '\n' | sed -n 's/^rejoins=//p')
  [ "$(echo "$line" | tr ' ' '\n' | sed -n 's/^failed=//p')" = 0 ] || fail "$w: frames failed"
  for f in "$logs/$w"/frame_*.png; do [ -e "$logs/master/$(basename "$f")" ] || rm "$f"; done
  mkdir -p "$logs/want-$w"
  for f in "$logs/$w"/frame_*.png; do ln -s "$logs/master/$(basename "$f")" "$logs/want-$w/"; done
  "$compare" "$logs/want-$w" "$logs/$w" --max-diff 0 >"$logs/cmp-$w.txt" 2>&1 ||
    { grep -v ' ok$' "$logs/cmp-$w.txt" | head -5; cat "$logs/$w.err" >&2; fail "wall $w: frames differ from the master's"; }
  echo "  $w: rejoins=$rejoins $(echo "$line" | tr ' ' '\n' | grep -E '^(frames|repairs_asked|joined_at_frame|join_ms)=' | paste -sd' '); $(tail -1 "$logs/cmp-$w.txt")"
  if [ "$w" = w2 ]; then
    [ "$rejoins" -ge 1 ] || { cat "$logs/w2.err" >&2; fail "w2 never rebuilt its state after the heal"; }
    missing=$(( $(ls "$logs/master" | wc -l) - $(ls "$logs/w2" | grep -c png) ))
    echo "  w2 missed $missing frames while cut off and rejoining"
  else
    [ "$rejoins" -eq 0 ] || fail "w1 rejoined though it was never cut off"
  fi
done
echo "netns_partition_test: PASS: w2 cut off for $cut s, rejoined through the journal, every frame equal"
