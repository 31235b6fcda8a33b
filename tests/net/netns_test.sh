#!/usr/bin/env bash
# FDP across five hosts made of network namespaces: a master and four slaves on a Linux
# bridge, with random datagram loss on every slave's input (nftables) at 1 %, 5 % and 10 %.
# Every rate must deliver every message byte-identical to all four slaves (match=1 and the
# sender's hash equal to each receiver's). Prints goodput and repair counts per rate.
#
#   tests/net/netns_test.sh PATH/TO/glcave-fdp [--bytes 64M] [--rates "1 5 10"] [--keep-logs]
#
# Needs root, `ip netns` and nft; exits 77 (skipped) with one line saying why where the
# namespaces cannot be made. Traffic stays inside the namespaces this script creates
# (10.77.0.0/24, group 239.255.77.10); they are deleted on exit, also on failure.
set -u

fdp=${1:-}
shift || true
bytes=64M
rates="1 5 10"
keep_logs=0
while [ $# -gt 0 ]; do
  case $1 in
    --bytes) bytes=$2; shift 2 ;;
    --rates) rates=$2; shift 2 ;;
    --keep-logs) keep_logs=1; shift ;;
    *) echo "netns_test: unknown option '$1'" >&2; exit 2 ;;
  esac
done
if [ -z "$fdp" ] || [ ! -x "$fdp" ]; then
  echo "netns_test: usage: netns_test.sh PATH/TO/glcave-fdp [--bytes N] [--rates \"1 5 10\"]" >&2
  exit 2
fi

skip() {
  echo "netns_test: SKIPPED: $*"
  exit 77
}
[ "$(id -u)" -eq 0 ] || skip "needs root to create network namespaces (run as root)"
command -v ip >/dev/null 2>&1 || skip "'ip' (iproute2) not found"
command -v nft >/dev/null 2>&1 || skip "'nft' (nftables) not found; install nftables"

p="gcv$$"
br="$p-br"
hosts="m s1 s2 s3 s4"
slaves="s1 s2 s3 s4"
group=239.255.77.10
port=44710
opts="--group $group --port $port --datagram-size 1400 --ttl 1"
logs=$(mktemp -d /tmp/gcv-netns.XXXXXX)
pids=()

cleanup() {
  local pid
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null; done
  for h in $hosts; do ip netns del "$p-$h" 2>/dev/null; done
  ip netns del "$br" 2>/dev/null
  if [ "$keep_logs" -eq 1 ]; then echo "netns_test: logs kept in $logs"; else rm -rf "$logs"; fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM

fail() {
  echo "netns_test: FAIL: $*" >&2
  exit 1
}

# --- hosts ---------------------------------------------------------------------------------
ip netns add "$br" 2>"$logs/netns.err" || skip "'ip netns add' failed: $(cat "$logs/netns.err")"
for h in $hosts; do ip netns add "$p-$h" || fail "ip netns add $p-$h"; done
nsb() { ip netns exec "$br" "$@"; }
nsb ip link set lo up
nsb ip link add br0 type bridge || fail "cannot create a bridge"
# Flood multicast to every port: no IGMP querier exists here, so let snooping not decide.
nsb ip link set br0 type bridge mcast_snooping 0
nsb ip link set br0 up
i=1
for h in $hosts; do
  ns="$p-$h"
  # The veth is made with one end in the bridge namespace and one in the host's, so no
  # interface ever appears in the caller's namespace.
  ip -n "$br" link add name "v$h" type veth peer name eth0 netns "$ns" || fail "veth for $h"
  nsb ip link set dev "v$h" master br0
  nsb ip link set dev "v$h" up
  ip -n "$ns" link set lo up
  ip -n "$ns" addr add "10.77.0.$i/24" dev eth0
  ip -n "$ns" link set eth0 up
  ip -n "$ns" route add 224.0.0.0/4 dev eth0
  i=$((i + 1))
done
addr_of() { case $1 in m) echo 10.77.0.1 ;; s1) echo 10.77.0.2 ;; s2) echo 10.77.0.3 ;;
  s3) echo 10.77.0.4 ;; s4) echo 10.77.0.5 ;; esac; }

# Loss: a random drop of UDP on each slave's input (a drop on the sender's output would make
# sendto fail with EPERM instead of losing the datagram).
set_loss() {
  local rate=$1 s
  for s in $slaves; do
    ip netns exec "$p-$s" nft delete table inet gcvloss 2>/dev/null
    ip netns exec "$p-$s" nft -f - <<EOF || fail "nft rule in $p-$s"
table inet gcvloss {
  chain in {
    type filter hook input priority 0; policy accept;
    meta l4proto udp numgen random mod 100 < $rate counter drop
  }
}
EOF
  done
}
dropped() {
  ip netns exec "$p-$1" nft list chain inet gcvloss in 2>/dev/null |
    sed -n 's/.*counter packets \([0-9]*\).*/\1/p' | head -1
}

# UDP datagrams the kernel dropped for a full socket buffer in a namespace (cumulative).
rcvbuf_errors() {
  ip netns exec "$p-$1" awk '/^Udp:/ { if (!h) { for (i = 1; i <= NF; i++) c[$i] = i; h = 1 } else print $c["RcvbufErrors"] }' /proc/net/snmp
}

field() { sed -n "s/.* $1=\([^ ]*\).*/\1/p" <<<"$2" | head -1; }

# --- runs ----------------------------------------------------------------------------------
printf '\n| loss %% | goodput MB/s | seconds | datagrams | retransmits | NACKs at sender | NACKs sent (s1..s4) | dropped by nft (s1..s4) | socket buffer drops (s1..s4) | match |\n'
printf '|---|---|---|---|---|---|---|---|---|---|\n'
status=0
for rate in $rates; do
  set_loss "$rate"
  declare -A rcvbuf_before=()
  for s in $slaves; do rcvbuf_before[$s]=$(rcvbuf_errors "$s"); done
  pids=()
  for s in $slaves; do
    ip netns exec "$p-$s" timeout 60 "$fdp" recv $opts --interface "$(addr_of "$s")" \
      --name "$s" --timeout-ms 20000 >"$logs/$rate-$s.out" 2>"$logs/$rate-$s.err" &
    pids+=($!)
  done
  ip netns exec "$p-m" timeout 60 "$fdp" send $opts --interface "$(addr_of m)" \
    --expect s1,s2,s3,s4 --bytes "$bytes" --max-size 4M --seed "$rate" \
    >"$logs/$rate-m.out" 2>"$logs/$rate-m.err"
  send_rc=$?
  recv_ok=1
  for k in 0 1 2 3; do wait "${pids[$k]}" || recv_ok=0; done
  pids=()
  s_line=$(grep '^send ' "$logs/$rate-m.out")
  s_hash=$(field hash "$s_line")
  ok=1
  [ "$send_rc" -eq 0 ] && [ -n "$s_hash" ] && [ "$(field flushed "$s_line")" = 1 ] || ok=0
  nacks_sent="" drops="" bufdrops=""
  for s in $slaves; do
    r_line=$(grep '^recv ' "$logs/$rate-$s.out")
    [ "$(field match "$r_line")" = 1 ] && [ "$(field hash "$r_line")" = "$s_hash" ] || ok=0
    [ "$(field lost "$r_line")" = 0 ] || ok=0
    nacks_sent+="${nacks_sent:+/}$(field nacks "$r_line")"
    drops+="${drops:+/}$(dropped "$s")"
    bufdrops+="${bufdrops:+/}$(($(rcvbuf_errors "$s") - ${rcvbuf_before[$s]:-0}))"
  done
  [ "$recv_ok" -eq 1 ] || ok=0
  printf '| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n' "$rate" \
    "$(field goodput_MBps "$s_line")" "$(field seconds "$s_line")" \
    "$(field datagrams "$s_line")" "$(field retransmits "$s_line")" "$(field nacks "$s_line")" \
    "$nacks_sent" "$drops" "$bufdrops" "$([ $ok -eq 1 ] && echo yes || echo NO)"
  if [ "$ok" -ne 1 ]; then
    status=1
    echo "netns_test: loss $rate %: not every slave got the stream intact (send rc=$send_rc)" >&2
    for f in "$logs/$rate-"*; do echo "--- $(basename "$f")" >&2; tail -5 "$f" >&2; done
  fi
done
echo
if [ "$status" -eq 0 ]; then
  echo "netns_test: PASS: $bytes to 4 slaves byte-identical at loss rates: $rates %"
else
  echo "netns_test: FAIL" >&2
fi
exit "$status"
