#!/usr/bin/env bash
# Link-bound FDP against TCP (never a pass/fail test): a master and 4 receivers in network
# namespaces on a bridge (tests/bench/bench_netns.sh), every veth rate-limited with tc tbf
# in both directions (each host's eth0 and its bridge port), as hosts on a switch with links
# of RATE. TCP to 1 receiver is then bounded by the link, not by the 2 cores, which is what
# the target "FDP to 4 receivers >= 90 % of TCP to 1 receiver" is about. Cases per rate,
# alternating within each round: tcp-1, fdp-1, fdp-4, tcp-4 (same bulk payload and hash as
# fdp_compare.sh: glcave-fdp send/recv and tcp_bench send/recv, 1400-byte datagrams).
# Root, tc and ip netns needed (else it says so and exits 0).
#
#   tests/bench/fdp_link_bench.sh GLCAVE_FDP TCP_BENCH [--rates "200mbit 400mbit"] [--runs 3]
#       [--bytes 48M] [--prefix hfdpl] [--port 47160] [--group 239.255.71.60]
#       [--verify blake2b|crc32c|none] [--variant-recv-args "--coalesce-us 200"]
#
# --verify: the end-to-end check of both transports (common/bulk_stream.h; blake2b default).
# --variant-recv-args: adds a case fdpx-4, fdp-4 with these extra options for every
# glcave-fdp recv, in the same rounds (ratios fdpx-4 / fdp-4 and / tcp-1 printed).
#
# Prints one line per run and, per rate, the medians and the per-round ratio fdp-4 / tcp-1.
# Goodput = payload bytes per receiver / the sender's time to all acknowledged; CPU = user +
# sys of the whole process (GNU time) per MB, receivers' the mean over the receivers.
set -u
[ $# -ge 2 ] || { sed -n 2,21p "$0" >&2; exit 2; }
fdp=$1 tcp=$2
shift 2
verify=blake2b variant_args=""
rates="200mbit 400mbit" runs=3 bytes=48M prefix=hfdpl port=47160 group=239.255.71.60
while [ $# -gt 0 ]; do
  case $1 in
    --rates) rates=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --bytes) bytes=$2; shift 2 ;;
    --prefix) prefix=$2; shift 2 ;;
    --port) port=$2; shift 2 ;;
    --group) group=$2; shift 2 ;;
    --verify) verify=$2; shift 2 ;;
    --variant-recv-args) variant_args=$2; shift 2 ;;
    *) echo "fdp_link_bench: unknown option '$1'" >&2; exit 2 ;;
  esac
done
for b in "$fdp" "$tcp"; do
  [ -x "$b" ] || { echo "fdp_link_bench: $b is not an executable" >&2; exit 2; }
done
TIME=/usr/bin/time
[ -x $TIME ] || { echo "fdp_link_bench: needs GNU time (/usr/bin/time)" >&2; exit 2; }
if [ "$(id -u)" -ne 0 ] || ! command -v tc >/dev/null; then
  echo "fdp_link_bench: skipped: needs root and tc (network namespaces, tbf)" >&2
  exit 0
fi

P="$prefix$$"
source "$(dirname "$0")/bench_netns.sh"
bench_workdir fdp-link

bench_make_hosts "$P" 4 || { echo "fdp_link_bench: skipped: cannot make namespaces" >&2; exit 0; }

# set_rate RATE: tbf on both ends of every host's veth. The queue (limit) holds more than
# the FDP sender's socket buffer, so its data socket blocks before the qdisc drops; TCP
# keeps its queue small by itself (TCP small queues).
set_rate() {
  local h
  for h in m s1 s2 s3 s4; do
    ip netns exec "$P-$h" tc qdisc replace dev eth0 root tbf rate "$1" burst 64kb limit 2mb
    ip netns exec "$P-br" tc qdisc replace dev "v$h" root tbf rate "$1" burst 64kb limit 2mb
  done
}

# one_fdp N PORT GROUP [RECV_ARGS] -> "goodput sender_cpu ok rtx receiver_cpu"
one_fdp() {
  local n=$1 prt=$2 grp=$3 extra=${4:-} k ok=1 expect=""
  local opts="--group $grp --port $prt --datagram-size 1400 --verify $verify"
  pids=()
  for k in $(seq 1 "$n"); do
    ip netns exec "$P-s$k" timeout 120 $TIME -f "%U %S" -o "$logs/rtime$k" "$fdp" recv $opts $extra \
      --interface 10.77.0.$((k + 1)) --name r$k >"$logs/r$k" 2>&1 &
    pids+=($!)
    expect+="${expect:+,}r$k"
  done
  ip netns exec "$P-m" timeout 120 $TIME -f "%U %S" -o "$logs/time" "$fdp" send $opts \
    --interface 10.77.0.1 --expect "$expect" --bytes "$bytes" --max-size 4M >"$logs/s" 2>&1 || ok=0
  for k in "${pids[@]}"; do wait "$k" || ok=0; done
  pids=()
  local line hash rc
  line=$(grep '^send ' "$logs/s")
  hash=$(field hash "$line")
  [ -n "$hash" ] || ok=0
  for k in $(seq 1 "$n"); do grep -q "match=1 hash=$hash" "$logs/r$k" || ok=0; done
  rc=$(cat "$logs"/rtime* 2>/dev/null | awk -v n="$n" -v b="$(field bytes "$line")" \
    '{ c += $1 + $2 } END { printf "%.2f", (b > 0 ? c / n * 1e9 / b : 0) }')
  rm -f "$logs"/rtime*
  awk -v g="$(field goodput_MBps "$line")" -v b="$(field bytes "$line")" -v ok=$ok \
    -v r="$(field retransmits "$line")" -v rc="$rc" '{ c = $1 + $2 }
    END { printf "%s %.2f %d %s %s\n", (g == "" ? 0 : g), (b > 0 ? c * 1e9 / b : 0), ok, (r == "" ? "-" : r), rc }' \
    "$logs/time"
}

# one_tcp N PORT -> "goodput sender_cpu ok - receiver_cpu"
one_tcp() {
  local n=$1 prt=$2 k ok=1
  pids=()
  # The sender listens first; receivers retry their connect until it does.
  ip netns exec "$P-m" timeout 120 $TIME -f "%U %S" -o "$logs/time" "$tcp" send --host 10.77.0.1 \
    --port "$prt" --receivers "$n" --bytes "$bytes" --max-size 4M --verify "$verify" >"$logs/ts" 2>&1 &
  local spid=$!
  sleep 0.3
  for k in $(seq 1 "$n"); do
    ip netns exec "$P-s$k" timeout 120 $TIME -f "%U %S" -o "$logs/rtime$k" "$tcp" recv \
      --host 10.77.0.1 --port "$prt" --name t$k --verify "$verify" >"$logs/t$k" 2>&1 &
    pids+=($!)
  done
  wait "$spid" || ok=0
  for k in "${pids[@]}"; do wait "$k" || ok=0; done
  pids=()
  local line rc
  line=$(grep '^tcp_send ' "$logs/ts")
  [ "$(field match "$line")" = 1 ] || ok=0
  rc=$(cat "$logs"/rtime* 2>/dev/null | awk -v n="$n" -v b="$(field bytes "$line")" \
    '{ c += $1 + $2 } END { printf "%.2f", (b > 0 ? c / n * 1e9 / b : 0) }')
  rm -f "$logs"/rtime*
  awk -v g="$(field goodput_MBps "$line")" -v b="$(field bytes "$line")" -v ok=$ok -v rc="$rc" \
    '{ c = $1 + $2 } END { printf "%s %.2f %d - %s\n", (g == "" ? 0 : g), (b > 0 ? c * 1e9 / b : 0), ok, rc }' \
    "$logs/time"
}

median() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{ v[NR] = $1 } END {
  if (NR == 0) { print "-"; exit } if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

declare -A res
start=$(date +%s)
cases="tcp-1 fdp-1 fdp-4 tcp-4"
[ -n "$variant_args" ] && cases="tcp-1 fdp-1 fdp-4 fdpx-4 tcp-4"
for rate in $rates; do
  set_rate "$rate"
  for r in $(seq 1 "$runs"); do
    echo "rate $rate, run $r of $runs" >&2
    # Rotate the order each round, so no case always runs first.
    set -- $cases
    order=""
    for k in $(seq 1 $(((r - 1) % 4))); do set -- "$@" "$1"; shift; done
    order="$*"
    c=0
    for cs in $order; do
      c=$((c + 1))
      prt=$((port + c))
      grp="${group%.*}.$((${group##*.} + c))"
      n=${cs#*-}
      case $cs in
        tcp-*) out=$(one_tcp "$n" "$prt") ;;
        fdp-*) out=$(one_fdp "$n" "$prt" "$grp") ;;
        fdpx-*) out=$(one_fdp "$n" "$prt" "$grp" "$variant_args") ;;
      esac
      read -r g sc ok rtx rcpu <<<"$out"
      res[$rate,$cs,g]+="$g "
      res[$rate,$cs,c]+="$sc "
      res[$rate,$cs,rc]+="$rcpu "
      res[$rate,$cs,rtx]+="${rtx//-/} "
      res[$rate,$cs,round$r]=$g
      [ "$ok" = 1 ] || res[$rate,$cs,bad]=1
      printf '  %-8s %-6s goodput %7s MB/s  sender cpu %6s ms/MB  receiver cpu %5s ms/MB  rtx %s  ok %s\n' \
        "$rate" "$cs" "$g" "$sc" "$rcpu" "$rtx" "$ok" >&2
    done
  done
done

echo
echo "Link-bound, 4 receivers + master in namespaces, every veth tbf-limited to RATE both ways; $bytes per run, medians of $runs runs:"
echo
echo "| rate | case | goodput MB/s | sender CPU ms/MB | receiver CPU ms/MB | rtx | verified |"
echo "|---|---|---|---|---|---|---|"
for rate in $rates; do
  for cs in $cases; do
    [ -n "${res[$rate,$cs,g]:-}" ] || continue
    rtx=$(median <<<"${res[$rate,$cs,rtx]}")
    [[ $cs == tcp-* ]] && rtx="-"
    echo "| $rate | $cs | $(median <<<"${res[$rate,$cs,g]}") | $(median <<<"${res[$rate,$cs,c]}") | $(median <<<"${res[$rate,$cs,rc]}") | $rtx | $([ -z "${res[$rate,$cs,bad]:-}" ] && echo yes || echo NO) |"
  done
done
echo
ratios="fdp-4/tcp-1"
[ -n "$variant_args" ] && ratios+=" fdpx-4/tcp-1 fdpx-4/fdp-4" && echo "fdpx-4: recv $variant_args"
for rate in $rates; do
  for q in $ratios; do
    line="  $rate: $q per round:"
    all=""
    for r in $(seq 1 "$runs"); do
      a=${res[$rate,${q%/*},round$r]:-} b=${res[$rate,${q#*/},round$r]:-}
      [ -n "$a" ] && [ -n "$b" ] || continue
      x=$(awk -v a="$a" -v b="$b" 'BEGIN { printf "%.3f", (b > 0 ? a / b : 0) }')
      line+=" $x"
      all+="$x "
    done
    echo "$line; median $(median <<<"$all")"
  done
done
echo
echo "total $(($(date +%s) - start)) s"
