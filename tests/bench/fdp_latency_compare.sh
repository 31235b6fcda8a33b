#!/usr/bin/env bash
# Side-by-side FDP latency under loss of two fdp_bench builds (old, new), alternating run by
# run: 4 receivers in network namespaces on a bridge, 5 % random loss on every receiver's
# input, 64 KiB messages at 200/s for 4 s (the latency rows of run_transport_bench.sh).
# Prints the worst receiver's p50/p99 per run. Root and nft needed. Never a pass/fail test.
#
#   tests/bench/fdp_latency_compare.sh OLD_FDP_BENCH NEW_FDP_BENCH [RUNS] [PREFIX]
set -u
[ $# -ge 2 ] || { sed -n 2,7p "$0" >&2; exit 2; }
old=$1 new=$2 runs=${3:-3} P=${4:-hfdpl}$$
[ "$(id -u)" -eq 0 ] && command -v nft >/dev/null || { echo "fdp_latency_compare: needs root and nft" >&2; exit 2; }
ns_list=()
cleanup() { for x in "${ns_list[@]}"; do ip netns del "$x" 2>/dev/null; done; }
trap cleanup EXIT
source "$(dirname "$0")/bench_netns.sh"
bench_make_hosts "$P" 4 || exit 1
for k in 1 2 3 4; do
  ip netns exec "$P-s$k" nft -f - <<EOT
table inet fdplat {
  chain in {
    type filter hook input priority 0; policy accept;
    meta l4proto udp numgen random mod 100 < 5 drop
  }
}
EOT
done
logs=$(mktemp -d /tmp/fdp-lat.XXXXXX)
trap 'cleanup; rm -rf "$logs"' EXIT
for r in $(seq 1 "$runs"); do
  if [ $((r % 2)) = 1 ]; then order="old new"; else order="new old"; fi
  for w in $order; do
    b=$old
    [ $w = new ] && b=$new
    pids=()
    for k in 1 2 3 4; do
      ip netns exec "$P-s$k" timeout 60 "$b" recv --group 239.255.62.90 --port 47290 \
        --interface 10.77.0.$((k + 1)) --name r$k >"$logs/r$k" 2>&1 &
      pids+=($!)
    done
    sleep 0.5
    ip netns exec "$P-m" timeout 60 "$b" send --group 239.255.62.90 --port 47290 \
      --interface 10.77.0.1 --expect r1,r2,r3,r4 --msg-size 64K --msg-rate 200 --duration 4 \
      >"$logs/s" 2>&1
    for p in "${pids[@]}"; do wait "$p"; done
    p50=0 p99=0 complete=1
    for k in 1 2 3 4; do
      l=$(grep _lat_recv "$logs/r$k")
      [ "$(sed -n 's/.* complete=\([0-9]*\).*/\1/p' <<<"$l")" = 1 ] || complete=0
      v=$(sed -n 's/.* p50_us=\([0-9]*\).*/\1/p' <<<"$l"); [ "${v:-0}" -gt $p50 ] && p50=$v
      v=$(sed -n 's/.* p99_us=\([0-9]*\).*/\1/p' <<<"$l"); [ "${v:-0}" -gt $p99 ] && p99=$v
    done
    echo "$w run $r: worst receiver p50 $p50 us, p99 $p99 us, complete $complete"
  done
done
