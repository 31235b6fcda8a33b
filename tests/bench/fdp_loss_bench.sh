#!/usr/bin/env bash
# FDP at 5 % loss against lossless on real sockets, in the same run: 4 namespace receivers on
# a bridge (tests/bench/bench_netns.sh), nft `numgen random mod 100 < LOSS drop` on every
# receiver's input for the lossy case; the two cases alternate round by round (which goes
# first alternates too), so both see the same machine load. Never a pass/fail test.
#
#   tests/bench/fdp_loss_bench.sh GLCAVE_FDP [--runs 5] [--bytes 32M] [--loss 5]
#       [--prefix lossh-] [--port 47500] [--group 239.255.75.10] [--verify crc32c]
#       [--recv-opts "--in-flight 1M"] [--send-opts ""] [--bin2 GLCAVE_FDP2]
#       [--wrap-r1 "perf record -o F"] [--wrap-sender "CMD ..."]
#
# --bin2: a second binary run in the same rounds (cases "lossless@2", "loss@2"). --wrap-r1,
# --wrap-sender: a command (e.g. a profiler) that receiver r1's / the sender's command runs under
# ("{case}" in it is replaced by the case's name).
# Per run it prints goodput and where the time went at loss: the sender's retransmissions,
# repeat repairs, NACKs received and window stalls; the receivers' NACKed seqs, repeated
# requests (and how many early), duplicates, repair timeout; and the datagrams the kernel
# dropped at the receivers' sockets (UdpRcvbufErrors in each namespace, from /proc/net/snmp);
# the CPU time of the sender and of the 4 receivers together (perf task-clock or GNU time);
# the slowest receiver's time from its first message to its last (r_s; "s" is the sender's,
# from its first message to all acknowledged).
# At the end: the load average, medians per case and the median over rounds of
# loss / lossless goodput. Needs root and nft.
set -u
[ $# -ge 1 ] || { sed -n 2,21p "$0" >&2; exit 2; }
bin=$1
shift
runs=5 bytes=32M loss=5 prefix=lossh- port=47500 group=239.255.75.10 verify=crc32c
recv_opts="" send_opts="" bin2="" wrap1=() wrap_s=()
while [ $# -gt 0 ]; do
  case $1 in
    --runs) runs=$2; shift 2 ;;
    --bytes) bytes=$2; shift 2 ;;
    --loss) loss=$2; shift 2 ;;
    --prefix) prefix=$2; shift 2 ;;
    --port) port=$2; shift 2 ;;
    --group) group=$2; shift 2 ;;
    --verify) verify=$2; shift 2 ;;
    --recv-opts) recv_opts=$2; shift 2 ;;
    --send-opts) send_opts=$2; shift 2 ;;
    --bin2) bin2=$2; shift 2 ;;
    --wrap-r1) read -ra wrap1 <<<"$2"; shift 2 ;;
    --wrap-sender) read -ra wrap_s <<<"$2"; shift 2 ;;
    *) echo "fdp_loss_bench: unknown option '$1'" >&2; exit 2 ;;
  esac
done
for b in "$bin" ${bin2:+"$bin2"}; do
  [ -x "$b" ] || { echo "fdp_loss_bench: $b is not an executable" >&2; exit 2; }
done
{ [ "$(id -u)" -eq 0 ] && command -v nft >/dev/null; } || {
  echo "fdp_loss_bench: needs root and nft" >&2
  exit 2
}
# CPU time of each process (all threads): perf stat's task-clock, else GNU time.
if perf stat -x, -e task-clock -o /dev/null true 2>/dev/null; then
  TIMER=(perf stat -x, -e task-clock -o)
elif [ -x /usr/bin/time ]; then
  TIMER=(/usr/bin/time -f "%U %S" -o)
else
  echo "fdp_loss_bench: needs perf or GNU time (/usr/bin/time)" >&2; exit 2
fi
cpu_ms() { # FILE... -> the sum of their CPU milliseconds
  awk -F'[, ]' '/task-clock/ { c += $1; next } /^[0-9.]+ [0-9.]+$/ { c += ($1 + $2) * 1000 }
    END { printf "%.0f", c }' "$@" 2>/dev/null
}
P="$prefix$$"
source "$(dirname "$0")/bench_netns.sh"
bench_workdir fdp-loss
bench_make_hosts "$P" 4 || { echo "fdp_loss_bench: cannot make namespaces" >&2; exit 1; }

set_loss() { # RATE
  local k
  for k in 1 2 3 4; do
    ip netns exec "$P-s$k" nft delete table inet fdploss 2>/dev/null
    [ "$1" = 0 ] && continue
    ip netns exec "$P-s$k" nft -f - <<EOF
table inet fdploss {
  chain in {
    type filter hook input priority 0; policy accept;
    meta l4proto udp numgen random mod 100 < $1 drop
  }
}
EOF
  done
}
rcvbuf_errors() { # NS -> UdpRcvbufErrors of that namespace
  ip netns exec "$1" awk '/^Udp:/ { if (!h) { for (i = 1; i <= NF; i++) n[i] = $i; h = 1 }
    else for (i = 1; i <= NF; i++) if (n[i] == "RcvbufErrors") print $i }' /proc/net/snmp
}
sum_field() { # NAME FILES... -> the sum of NAME=VALUE over the files' recv lines
  local f=$1
  shift
  cat "$@" | sed -n "s/^recv .* $f=\([0-9.]*\).*/\1/p" | awk '{ s += $1 } END { print s + 0 }'
}

# one BIN PORT -> "goodput seconds rtx repeat nacks stalls r_nacked r_renacked r_early r_dup
#   r_tmo_max drops sender_cpu_ms receivers_cpu_ms slowest_receiver_s ok"
one() {
  local b=$1 k ok=1 expect="" prt=$2
  local opts="--group $group --port $prt --datagram-size 1400 --verify $verify"
  local d0=() d1=0
  for k in 1 2 3 4; do d0[k]=$(rcvbuf_errors "$P-s$k"); done
  pids=()
  for k in 1 2 3 4; do
    # shellcheck disable=SC2086
    local w=()
    [ "$k" = 1 ] && w=("${wrap1[@]//\{case\}/$cur}")
    ip netns exec "$P-s$k" timeout 90 "${TIMER[@]}" "$logs/cpu.r$k" "${w[@]}" "$b" recv $opts $recv_opts --interface 10.77.0.$((k + 1)) \
      --name r$k >"$logs/r$k" 2>&1 &
    pids+=($!)
    expect+="${expect:+,}r$k"
  done
  # shellcheck disable=SC2086
  ip netns exec "$P-m" timeout 90 "${TIMER[@]}" "$logs/cpu.s" "${wrap_s[@]//\{case\}/$cur}" "$b" send $opts $send_opts --interface 10.77.0.1 \
    --expect "$expect" --bytes "$bytes" --max-size 4M >"$logs/s" 2>&1 || ok=0
  for k in "${pids[@]}"; do wait "$k" || ok=0; done
  pids=()
  for k in 1 2 3 4; do d1=$((d1 + $(rcvbuf_errors "$P-s$k") - d0[k])); done
  local line hash
  line=$(grep '^send ' "$logs/s")
  hash=$(field hash "$line")
  [ -n "$hash" ] || ok=0
  for k in 1 2 3 4; do grep -q "match=1 hash=$hash" "$logs/r$k" || ok=0; done
  grep -h 'declared dead\|can no longer' "$logs"/r? "$logs/s" >&2
  local tmo rs
  # the slowest receiver's time from its first message to its last
  rs=$(cat "$logs"/r? | sed -n 's/^recv .* seconds=\([0-9.]*\).*/\1/p' | sort -g | tail -1)
  tmo=$(cat "$logs"/r? | sed -n 's/^recv .* repair_timeout_ms=\([0-9.]*\).*/\1/p' | sort -g | tail -1)
  echo "$(field goodput_MBps "$line") $(field seconds "$line") $(field retransmits "$line")" \
    "$(field repeat_repairs "$line") $(field nacks "$line") $(field window_stalls "$line")" \
    "$(sum_field nacked_seqs "$logs"/r?) $(sum_field renacked_seqs "$logs"/r?)" \
    "$(sum_field renacked_early "$logs"/r?) $(sum_field duplicates "$logs"/r?) ${tmo:-0} $d1" \
    "$(cpu_ms "$logs/cpu.s") $(cpu_ms "$logs"/cpu.r?) ${rs:-0} $ok"
}

declare -A g c  # g[case,round] = goodput, c[case,round] = CPU ms of all 5 processes
cases="lossless loss"
[ -n "$bin2" ] && cases="lossless loss lossless@2 loss@2"
load0=$(cut -d' ' -f1-3 /proc/loadavg)
printf '%-11s %5s %8s %7s %6s %6s %6s %6s %8s %8s %6s %6s %7s %5s %6s %6s %6s %3s\n' case round MB/s s rtx \
  repeat nacks stalls r_nacked r_renack early dups tmo_ms drops s_cpu r_cpu r_s ok
for r in $(seq 1 "$runs"); do
  order=$cases
  [ $((r % 2)) = 0 ] && order=$(tr ' ' '\n' <<<"$cases" | tac | tr '\n' ' ')
  for cs in $order; do
    b=$bin
    [ "${cs#*@}" = 2 ] && b=$bin2
    case ${cs%@*} in lossless) set_loss 0 ;; loss) set_loss "$loss" ;; esac
    cur=$cs
    out=$(one "$b" $((port + r % 50)))
    read -r gp s rtx rep nk st rn rr re du tmo dr sc rc rs ok <<<"$out"
    g[$cs,$r]=$gp
    c[$cs,$r]=$((sc + rc))
    printf '%-11s %5s %8s %7s %6s %6s %6s %6s %8s %8s %6s %6s %7s %5s %6s %6s %6s %3s\n' "$cs" "$r" "$gp" "$s" \
      "$rtx" "$rep" "$nk" "$st" "$rn" "$rr" "$re" "$du" "$tmo" "$dr" "$sc" "$rc" "$rs" "$ok"
  done
done
load1=$(cut -d' ' -f1-3 /proc/loadavg)
median() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{ v[NR] = $1 } END {
  if (NR == 0) { print "-"; exit } if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
echo
echo "load average before: $load0; after: $load1 ($(nproc) CPUs)"
for sfx in "" "@2"; do
  [ -z "$sfx" ] || [ -n "$bin2" ] || continue
  all_l="" all_x="" ratios="" cpu_l="" cpu_x=""
  for r in $(seq 1 "$runs"); do
    a=${g[loss$sfx,$r]:-} b=${g[lossless$sfx,$r]:-}
    all_l+="$b " all_x+="$a " cpu_l+="${c[lossless$sfx,$r]:-} " cpu_x+="${c[loss$sfx,$r]:-} "
    [ -n "$a" ] && [ -n "$b" ] &&
      ratios+="$(awk -v a="$a" -v b="$b" 'BEGIN { printf "%.3f", (b > 0 ? a / b : 0) }') "
  done
  echo "binary${sfx:- 1}: lossless median $(median <<<"$all_l") MB/s, $loss % loss median" \
    "$(median <<<"$all_x") MB/s; loss/lossless per round: $ratios-> median $(median <<<"$ratios")"
  cl=$(median <<<"$cpu_l") cx=$(median <<<"$cpu_x")
  echo "  CPU of all 5 processes per run, median: lossless $cl ms, loss $cx ms;" \
    "lossless/loss $(awk -v a="$cl" -v b="$cx" 'BEGIN { printf "%.3f", (b > 0 ? a / b : 0) }')" \
    "(the goodput ratio a CPU-bound machine allows)"
done
