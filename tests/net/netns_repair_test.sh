#!/usr/bin/env bash
# Loss repair end to end on real sockets, short: a master and four slaves made of network
# namespaces on a bridge (tests/net/netns_lib.sh), nftables dropping 5 % of UDP on every
# slave's input. The loss must make the sender retransmit, and the figures it prints
# (retransmits, NACKs received, NACKed seqs, unicast repairs, its round-trip estimate) must
# show it: each > 0, the unicast repairs at most the retransmits, the NACKs no more than the
# slaves say they sent; every slave's stream is still byte-identical (BLAKE2b against the
# sender's), nothing lost, the window never exceeded. A few seconds.
#
#   tests/net/netns_repair_test.sh PATH/TO/glcave-fdp [--bytes 8M] [--rate 5]
#
# Needs root, `ip netns` and nft; exits 77 (skipped) with one line saying why where the
# namespaces cannot be made. NETNS_PREFIX names the namespaces (default gcr<pid>).
set -u

fdp=${1:-}
shift || true
bytes=8M
rate=5
while [ $# -gt 0 ]; do
  case $1 in
    --bytes) bytes=$2; shift 2 ;;
    --rate) rate=$2; shift 2 ;;
    *) echo "netns_repair_test: unknown option '$1'" >&2; exit 2 ;;
  esac
done
if [ -z "$fdp" ] || [ ! -x "$fdp" ]; then
  echo "netns_repair_test: usage: netns_repair_test.sh PATH/TO/glcave-fdp [--bytes N] [--rate PERCENT]" >&2
  exit 2
fi

skip() {
  echo "netns_repair_test: SKIPPED: $*"
  exit 77
}
[ "$(id -u)" -eq 0 ] || skip "needs root to create network namespaces (run as root)"
command -v ip >/dev/null 2>&1 || skip "'ip' (iproute2) not found"
command -v nft >/dev/null 2>&1 || skip "'nft' (nftables) not found; install nftables"

p="${NETNS_PREFIX:-gcr}$$"
hosts="m s1 s2 s3 s4"
slaves="s1 s2 s3 s4"
opts="--group 239.255.77.20 --port 44720 --datagram-size 1400 --ttl 1"
logs=$(mktemp -d /tmp/gcv-repair.XXXXXX)
pids=()
cleanup() {
  local pid
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null; done
  declare -F delete_hosts >/dev/null && delete_hosts
  rm -rf "$logs"
}
trap cleanup EXIT
trap 'exit 130' INT TERM
fail() {
  echo "netns_repair_test: FAIL: $*" >&2
  local f
  for f in "$logs"/*.out "$logs"/*.err; do
    [ -s "$f" ] && { echo "--- $(basename "$f")" >&2; tail -5 "$f" >&2; }
  done
  exit 1
}

source "$(dirname "$0")/netns_lib.sh"
make_hosts
set_loss "$rate" $slaves

field() { sed -n "s/.* $1=\([^ ]*\).*/\1/p" <<<" $2" | head -1; }
dropped() {
  ip netns exec "$p-$1" nft list chain inet gcvloss in 2>/dev/null |
    sed -n 's/.*counter packets \([0-9]*\).*/\1/p' | head -1
}

for s in $slaves; do
  ip netns exec "$p-$s" timeout 30 "$fdp" recv $opts --interface "$(addr_of "$s")" \
    --name "$s" --timeout-ms 10000 >"$logs/$s.out" 2>"$logs/$s.err" &
  pids+=($!)
done
ip netns exec "$p-m" timeout 30 "$fdp" send $opts --interface "$(addr_of m)" \
  --expect s1,s2,s3,s4 --bytes "$bytes" --max-size 1M --seed 7 >"$logs/m.out" 2>"$logs/m.err"
send_rc=$?
for k in 0 1 2 3; do wait "${pids[$k]}" || fail "slave s$((k + 1)) exited with an error"; done
pids=()
[ "$send_rc" -eq 0 ] || fail "the sender exited with $send_rc"

tx=$(grep '^send ' "$logs/m.out")
[ -n "$tx" ] || fail "the sender printed no summary"
echo "$tx"
hash=$(field hash "$tx")
[ -n "$hash" ] && [ "$(field flushed "$tx")" = 1 ] || fail "the sender did not flush"
nacks_sent=0
for s in $slaves; do
  rx=$(grep '^recv ' "$logs/$s.out")
  [ -n "$rx" ] || fail "$s printed no summary"
  echo "$rx dropped_by_nft=$(dropped "$s")"
  [ "$(field match "$rx")" = 1 ] || fail "$s: the stream differs"
  [ "$(field hash "$rx")" = "$hash" ] || fail "$s: hash differs from the sender's"
  [ "$(field messages "$rx")" = "$(field messages "$tx")" ] || fail "$s: message count differs"
  [ "$(field lost "$rx")" = 0 ] || fail "$s: data lost"
  [ "$(field overflow "$rx")" = 0 ] || fail "$s: window exceeded"
  [ "$(dropped "$s")" -gt 0 ] || fail "$s: the loss rule dropped nothing (not a lossy run)"
  [ "$(field nacks "$rx")" -gt 0 ] || fail "$s: sent no NACK though datagrams were dropped"
  nacks_sent=$((nacks_sent + $(field nacks "$rx")))
done

rtx=$(field retransmits "$tx")
uni=$(field unicast_repairs "$tx")
nacks=$(field nacks "$tx")
nacked=$(field nacked_seqs "$tx")
srtt=$(field srtt_us "$tx")
[ -n "$rtx" ] && [ -n "$uni" ] && [ -n "$nacks" ] && [ -n "$nacked" ] && [ -n "$srtt" ] ||
  fail "the sender's summary lacks a figure: $tx"
[ "$rtx" -gt 0 ] || fail "no retransmission at $rate % loss"
[ "$nacks" -gt 0 ] || fail "the sender counted no NACK"
[ "$nacked" -ge "$nacks" ] || fail "fewer NACKed seqs ($nacked) than NACKs ($nacks)"
[ "$nacks" -le "$nacks_sent" ] || fail "the sender counted $nacks NACKs, the slaves sent $nacks_sent"
[ "$uni" -gt 0 ] || fail "no repair went to the one slave that asked (unicast_repairs=0)"
[ "$uni" -le "$rtx" ] || fail "more unicast repairs ($uni) than retransmissions ($rtx)"
[ "$srtt" -gt 0 ] && [ "$srtt" -lt 1000000 ] || fail "round-trip estimate ${srtt} µs"
echo "netns_repair_test: PASS: $bytes to 4 slaves at $rate % loss byte-identical;" \
  "retransmits=$rtx (unicast $uni) NACKs=$nacks (slaves sent $nacks_sent) seqs=$nacked srtt=${srtt} µs"
