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

p="${NETNS_PREFIX:-gcv}$$"  # NETNS_PREFIX: for manual runs beside other users of the host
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
  delete_hosts
  if [ "$keep_logs" -eq 1 ]; then echo "netns_test: logs kept in $logs"; else rm -rf "$logs"; fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM

fail() {
  echo "netns_test: FAIL: $*" >&2
  exit 1
}

# --- hosts ---------------------------------------------------------------------------------
source "$(dirname "$0")/netns_lib.sh"
make_hosts  # (the master's eth0 segments GSO runs: loss hits single datagrams)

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
  set_loss "$rate" $slaves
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
