#!/usr/bin/env bash
# Transport benchmark: FDP (glcave-fdp) against a TCP fan-out and NORM (libnorm), side by
# side, same payload (the glcave-fdp stream: mixed message sizes up to --max-size, BLAKE2b
# verified at every receiver). Prints a markdown table. Never a pass/fail test.
#
#   tests/bench/run_transport_bench.sh [BUILD_DIR] [--bytes 128M] [--ns-bytes 32M]
#
# Loopback cases run in the caller's namespace on 127.0.0.1 / lo (group 239.255.77.5x).
# Namespace cases (16 receivers; 5 % loss) build hosts 10.77.0.x/24 on a bridge inside
# namespaces this script creates and deletes (root needed; skipped without it).
set -u
build=build
bytes=128M
ns_bytes=32M
if [ $# -gt 0 ] && [ "${1#--}" = "$1" ]; then build=$1; shift; fi
while [ $# -gt 0 ]; do
  case $1 in
    --bytes) bytes=$2; shift 2 ;;
    --ns-bytes) ns_bytes=$2; shift 2 ;;
    *) echo "run_transport_bench: unknown option '$1'" >&2; exit 2 ;;
  esac
done
build=$(cd "$build" && pwd)
fdp=$build/tools/glcave-fdp
tcp=$build/tests/bench/tcp_bench
norm=$build/tests/bench/norm_bench
lat=$build/tests/bench/fdp_bench
for b in "$fdp" "$tcp" "$lat"; do
  [ -x "$b" ] || { echo "run_transport_bench: $b not built (cmake --build $build)" >&2; exit 2; }
done
have_norm=1
[ -x "$norm" ] || have_norm=0
TIME=/usr/bin/time
[ -x $TIME ] || { echo "run_transport_bench: needs GNU time (/usr/bin/time)" >&2; exit 2; }
have_ns=1
{ [ "$(id -u)" -eq 0 ] && command -v nft >/dev/null; } || have_ns=0

p="gcb$$"
source "$(dirname "$0")/bench_netns.sh"
bench_workdir gcv-bench
mb() { # "128M" -> MB (1e6 bytes)
  local v=${1%[KMG]} u=${1: -1}
  case $u in K) v=$((v << 10)) ;; M) v=$((v << 20)) ;; G) v=$((v << 30)) ;; *) v=$1 ;; esac
  awk -v b="$v" 'BEGIN { printf "%.1f", b / 1e6 }'
}
rows=()
# row CASE TRANSPORT RECEIVERS DATAGRAM WHERE LOSS SEND_LINE TIME_FILE REPAIRS OK
row() {
  local cpu goodput secs cpu_mb bytes_mb
  cpu=$(awk '{ printf "%.2f", $1 + $2 }' "$8" 2>/dev/null)
  goodput=$(field goodput_MBps "$7")
  secs=$(field seconds "$7")
  bytes_mb=$(awk -v b="$(field bytes "$7")" 'BEGIN { printf "%.0f", b / 1e6 }')
  cpu_mb=$(awk -v c="$cpu" -v b="$bytes_mb" 'BEGIN { if (b > 0) printf "%.1f", c * 1e3 / b; else print "-" }')
  rows+=("| $1 | $2 | $3 | $4 | $5 | $6 | $bytes_mb | ${secs:--} | ${goodput:--} | ${cpu:--} | $cpu_mb | $9 | ${10} |")
  echo "  $1: ${goodput:-?} MB/s, sender CPU ${cpu:-?} s, ok=${10}" >&2
}

# run_in NS CMD...: run in a namespace ("" = here)
run_in() {
  local ns=$1
  shift
  if [ -n "$ns" ]; then ip netns exec "$ns" "$@"; else "$@"; fi
}

# fdp CASE N DGRAM GROUP PORT BYTES WHERE LOSS [NS_PREFIX]
fdp_case() {
  local name=$1 n=$2 dg=$3 group=$4 port=$5 vol=$6 where=$7 loss=$8 nsp=${9:-}
  local opts="--group $group --port $port --datagram-size $dg" expect="" k ok=1
  pids=()
  for k in $(seq 1 "$n"); do
    local ns="" ifa=127.0.0.1
    [ -n "$nsp" ] && ns="$nsp-s$k" && ifa=10.77.0.$((k + 1))
    run_in "$ns" timeout 90 "$fdp" recv $opts --interface $ifa --name r$k \
      >"$logs/$name-r$k" 2>&1 &
    pids+=($!)
    expect+="${expect:+,}r$k"
  done
  local ns="" ifa=127.0.0.1
  [ -n "$nsp" ] && ns="$nsp-m" && ifa=10.77.0.1
  run_in "$ns" timeout 90 $TIME -f "%U %S" -o "$logs/$name-time" "$fdp" send $opts \
    --interface $ifa --expect "$expect" --bytes "$vol" --max-size 4M >"$logs/$name-s" 2>&1 || ok=0
  for k in "${pids[@]}"; do wait "$k" || ok=0; done
  pids=()
  local line hash
  line=$(grep '^send ' "$logs/$name-s")
  hash=$(field hash "$line")
  for k in $(seq 1 "$n"); do
    grep -q "match=1 hash=$hash" "$logs/$name-r$k" || ok=0
  done
  [ -n "$hash" ] || ok=0
  row "$name" FDP "$n" "$dg" "$where" "$loss" "$line" "$logs/$name-time" \
    "$(field retransmits "$line") rtx / $(field nacks "$line") NACK" "$([ $ok = 1 ] && echo yes || echo NO)"
}

tcp_case() {
  local name=$1 n=$2 port=$3 vol=$4 k ok=1
  pids=()
  for k in $(seq 1 "$n"); do
    timeout 90 "$tcp" recv --port "$port" --name t$k >"$logs/$name-r$k" 2>&1 &
    pids+=($!)
  done
  timeout 90 $TIME -f "%U %S" -o "$logs/$name-time" "$tcp" send --port "$port" --receivers "$n" \
    --bytes "$vol" --max-size 4M >"$logs/$name-s" 2>&1 || ok=0
  for k in "${pids[@]}"; do wait "$k" || ok=0; done
  pids=()
  local line
  line=$(grep '^tcp_send ' "$logs/$name-s")
  [ "$(field match "$line")" = 1 ] || ok=0
  row "$name" TCP "$n" "stream" loopback 0 "$line" "$logs/$name-time" "-" \
    "$([ $ok = 1 ] && echo yes || echo NO)"
}

# norm CASE N GROUP PORT BYTES WHERE LOSS [NS_PREFIX]
norm_case() {
  local name=$1 n=$2 group=$3 port=$4 vol=$5 where=$6 loss=$7 nsp=${8:-} k ok=1
  local opts="--group $group --port $port --receivers $n"
  pids=()
  for k in $(seq 1 "$n"); do
    local ns="" ifn=lo
    [ -n "$nsp" ] && ns="$nsp-s$k" && ifn=eth0
    run_in "$ns" timeout 90 "$norm" recv $opts --interface $ifn --node-id $((k + 1)) \
      >"$logs/$name-r$k" 2>&1 &
    pids+=($!)
  done
  sleep 0.5  # NORM has no join: receivers listen before the sender starts
  local ns="" ifn=lo
  [ -n "$nsp" ] && ns="$nsp-m" && ifn=eth0
  run_in "$ns" timeout 90 $TIME -f "%U %S" -o "$logs/$name-time" "$norm" send $opts \
    --interface $ifn --bytes "$vol" --max-size 4M >"$logs/$name-s" 2>&1 || ok=0
  for k in "${pids[@]}"; do wait "$k" || ok=0; done
  pids=()
  local line hash
  line=$(grep '^norm_send ' "$logs/$name-s")
  hash=$(field hash "$line")
  for k in $(seq 1 "$n"); do grep -q "match=1 hash=$hash" "$logs/$name-r$k" || ok=0; done
  row "$name" "NORM (CC)" "$n" 1352+hdr "$where" "$loss" "$line" "$logs/$name-time" "(FEC 64+16)" \
    "$([ $ok = 1 ] && echo yes || echo NO)"
}

make_hosts() { bench_make_hosts "$@"; }
drop_hosts() { bench_drop_hosts "$@"; }
set_loss() { # PREFIX N RATE
  local k
  for k in $(seq 1 "$2"); do
    ip netns exec "$1-s$k" nft delete table inet gcbloss 2>/dev/null
    ip netns exec "$1-s$k" nft -f - <<EOF
table inet gcbloss {
  chain in {
    type filter hook input priority 0; policy accept;
    meta l4proto udp numgen random mod 100 < $3 drop
  }
}
EOF
  done
}

# lat_case TRANSPORT PREFIX: 4 receivers in namespaces, 64 KiB messages at 200/s for 4 s
lat_lines=()
lat_case() {
  local t=$1 P=$2 k ok=1 p50=0 p99=0 v
  pids=()
  for k in 1 2 3 4; do
    if [ "$t" = FDP ]; then
      ip netns exec "$P-s$k" timeout 60 "$lat" recv --group 239.255.77.60 --port 44960 \
        --interface 10.77.0.$((k + 1)) --name r$k >"$logs/lat-$t-r$k" 2>&1 &
    else
      ip netns exec "$P-s$k" timeout 60 "$norm" recv --latency 1 --group 239.255.77.61 \
        --port 44961 --receivers 4 --interface eth0 --node-id $((k + 1)) >"$logs/lat-$t-r$k" 2>&1 &
    fi
    pids+=($!)
  done
  sleep 0.5
  if [ "$t" = FDP ]; then
    ip netns exec "$P-m" timeout 60 "$lat" send --group 239.255.77.60 --port 44960 \
      --interface 10.77.0.1 --expect r1,r2,r3,r4 --msg-size 64K --msg-rate 200 --duration 4 \
      >"$logs/lat-$t-s" 2>&1 || ok=0
  else
    ip netns exec "$P-m" timeout 60 "$norm" send --latency 1 --group 239.255.77.61 --port 44961 \
      --receivers 4 --interface eth0 --rate-mbps 200 --msg-size 64K --msg-rate 200 --duration 4 \
      >"$logs/lat-$t-s" 2>&1 || ok=0
  fi
  for k in "${pids[@]}"; do wait "$k" || ok=0; done
  pids=()
  # worst receiver's percentiles
  for k in 1 2 3 4; do
    local l
    l=$(grep '_lat_recv' "$logs/lat-$t-r$k")
    [ "$(field complete "$l")" = 1 ] || ok=0
    v=$(field p50_us "$l"); [ "${v:-0}" -gt "$p50" ] && p50=$v
    v=$(field p99_us "$l"); [ "${v:-0}" -gt "$p99" ] && p99=$v
  done
  lat_lines+=("| $t | 4 (namespaces) | 5 % | 64 KiB at 200/s, 4 s | $(awk -v x="$p50" 'BEGIN{printf "%.2f", x/1000}') | $(awk -v x="$p99" 'BEGIN{printf "%.2f", x/1000}') | $([ $ok = 1 ] && echo yes || echo NO) |")
  echo "  latency $t: p50 ${p50} us, p99 ${p99} us (worst receiver), ok=$ok" >&2
}

start=$(date +%s)
echo "loopback, $bytes per case:" >&2
fdp_case fdp-1-1400 1 1400 239.255.77.50 44950 "$bytes" loopback 0
fdp_case fdp-4-1400 4 1400 239.255.77.51 44951 "$bytes" loopback 0
fdp_case fdp-1-60000 1 60000 239.255.77.52 44952 "$bytes" loopback 0
fdp_case fdp-4-60000 4 60000 239.255.77.53 44953 "$bytes" loopback 0
tcp_case tcp-1 1 44954 "$bytes"
tcp_case tcp-4 4 44955 "$bytes"
if [ $have_norm = 1 ]; then
  norm_case norm-1 1 239.255.77.56 44956 "$bytes" loopback 0
  norm_case norm-4 4 239.255.77.57 44957 "$bytes" loopback 0
fi
if [ $have_ns = 1 ]; then
  echo "namespaces, $ns_bytes per case:" >&2
  if make_hosts "${p}a" 16; then
    fdp_case fdp-16-ns 16 1400 239.255.77.58 44958 "$ns_bytes" "16 namespaces" 0 "${p}a"
  fi
  drop_hosts "${p}a"
  if make_hosts "${p}b" 4; then
    fdp_case fdp-4-ns 4 1400 239.255.77.59 44959 "$ns_bytes" "4 namespaces" 0 "${p}b"
    [ $have_norm = 1 ] && norm_case norm-4-ns 4 239.255.77.62 44962 "$ns_bytes" "4 namespaces" 0 "${p}b"
    set_loss "${p}b" 4 5
    fdp_case fdp-4-ns-loss5 4 1400 239.255.77.59 44959 "$ns_bytes" "4 namespaces" "5 %" "${p}b"
    [ $have_norm = 1 ] && norm_case norm-4-ns-loss5 4 239.255.77.62 44962 "$ns_bytes" "4 namespaces" "5 %" "${p}b"
    lat_case FDP "${p}b"
    [ $have_norm = 1 ] && lat_case NORM "${p}b"
  fi
  drop_hosts "${p}b"
else
  echo "namespace cases skipped: need root and nft" >&2
fi

echo
echo "Goodput = payload bytes delivered to each receiver / sender's time from start to all"
echo "acknowledged; CPU = sender process user+sys (getrusage via GNU time), whole process."
echo
echo "| case | transport | receivers | datagram B | where | loss | MB | s | goodput MB/s | sender CPU s | CPU ms/MB | repairs | verified |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
printf '%s\n' "${rows[@]}"
if [ ${#lat_lines[@]} -gt 0 ]; then
  echo
  echo "| latency | receivers | loss | load | p50 ms | p99 ms | complete |"
  echo "|---|---|---|---|---|---|---|"
  printf '%s\n' "${lat_lines[@]}"
  echo
  echo "(percentiles of the worst of the 4 receivers; send-to-delivery on one CLOCK_MONOTONIC)"
fi
echo
echo "total $(($(date +%s) - start)) s"
