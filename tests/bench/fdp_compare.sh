#!/usr/bin/env bash
# Side-by-side FDP benchmark of two glcave-fdp binaries (e.g. a baseline commit's build and
# the working tree's), alternating old and new case by case so both see the same machine
# load, with TCP (tests/bench/tcp_bench) as the reference. Never a pass/fail test.
#
#   tests/bench/fdp_compare.sh OLD_GLCAVE_FDP NEW_GLCAVE_FDP TCP_BENCH [--runs 3]
#       [--bytes 128M] [--ns-bytes 32M] [--cases "fdp-1-1400 fdp-4-1400 ..."] [--prefix hfdp]
#       [--port 47250] [--group 239.255.62.50] [--verify "blake2b crc32c none"]
#
# OLD_GLCAVE_FDP "-" runs NEW only. --verify: the bench's end-to-end check (common/
# bulk_stream.h), the same on both transports; with several, every case runs under each,
# their order rotated from round to round, and cases are named CASE@CHECK.
#
# Cases: fdp-1-1400 fdp-4-1400 fdp-1-60000 fdp-4-60000 (loopback), tcp-1 tcp-4 (loopback,
# run once per round), fdp-4-ns fdp-4-ns-loss5 (4 namespace hosts on a bridge, 5 % random
# loss on every receiver's input; root and nft needed, else skipped). In the namespaces the
# master's eth0 segments GSO messages (gso_max_segs 1) so that loss hits single datagrams.
# Prints one line per run and a table of medians: goodput (payload bytes per receiver / the
# sender's time to all acknowledged), sender CPU ms/MB (the whole sender process: perf
# task-clock, or GNU time's user + sys), receiver CPU ms/MB (the mean over the receivers),
# and the new/old ratios. Every run checks every receiver's end-to-end check.
set -u
[ $# -ge 3 ] || { sed -n 2,23p "$0" >&2; exit 2; }
old=$1 new=$2 tcp=$3
shift 3
runs=3 bytes=128M ns_bytes=32M prefix=hfdp port=47250 group_base=239.255.62
cases="fdp-1-1400 fdp-4-1400 fdp-1-60000 fdp-4-60000 tcp-1 tcp-4 fdp-4-ns fdp-4-ns-loss5"
checks=blake2b verify=blake2b
while [ $# -gt 0 ]; do
  case $1 in
    --runs) runs=$2; shift 2 ;;
    --bytes) bytes=$2; shift 2 ;;
    --ns-bytes) ns_bytes=$2; shift 2 ;;
    --cases) cases=$2; shift 2 ;;
    --prefix) prefix=$2; shift 2 ;;
    --port) port=$2; shift 2 ;;
    --group) group_base=${2%.*}; shift 2 ;;
    --verify) checks=$2; shift 2 ;;
    *) echo "fdp_compare: unknown option '$1'" >&2; exit 2 ;;
  esac
done
for v in $checks; do
  case $v in blake2b | crc32c | none) ;; *) echo "fdp_compare: --verify '$v': expected blake2b, crc32c or none" >&2; exit 2 ;; esac
done
n_checks=$(wc -w <<<"$checks")
whiches="old new"
[ "$old" = - ] && whiches=new
for b in "$old" "$new" "$tcp"; do
  [ "$b" = - ] && [ "$b" = "$old" ] && continue
  [ -x "$b" ] || { echo "fdp_compare: $b is not an executable" >&2; exit 2; }
done
# CPU time of a process and its threads: perf stat's task-clock (ns resolution) where perf
# runs, else GNU time (user + sys, 10 ms resolution).
if perf stat -x, -e task-clock -o /dev/null true 2>/dev/null; then
  TIMER=(perf stat -x, -e task-clock -o)
elif [ -x /usr/bin/time ]; then
  TIMER=(/usr/bin/time -f "%U %S" -o)
else
  echo "fdp_compare: needs perf or GNU time (/usr/bin/time)" >&2; exit 2
fi
cpu_of() { # FILE... -> the sum of their CPU seconds
  awk -F'[, ]' '/task-clock/ { c += $1 / 1000; next } /^[0-9.]+ [0-9.]+$/ { c += $1 + $2 }
    END { printf "%.6f", c }' "$@" 2>/dev/null
}
have_ns=1
{ [ "$(id -u)" -eq 0 ] && command -v nft >/dev/null; } || have_ns=0

P="$prefix$$"
source "$(dirname "$0")/bench_netns.sh"
bench_workdir fdp-compare
run_in() {
  local ns=$1
  shift
  if [ -n "$ns" ]; then ip netns exec "$ns" "$@"; else "$@"; fi
}

make_hosts() { bench_make_hosts "$P" 4; }
set_loss() { # RATE
  local k
  for k in 1 2 3 4; do
    ip netns exec "$P-s$k" nft delete table inet fdpcmp 2>/dev/null
    [ "$1" = 0 ] && continue
    ip netns exec "$P-s$k" nft -f - <<EOF
table inet fdpcmp {
  chain in {
    type filter hook input priority 0; policy accept;
    meta l4proto udp numgen random mod 100 < $1 drop
  }
}
EOF
  done
}

# one_fdp BIN N DGRAM VOLUME NS(0|1) PORT GROUP -> prints "goodput cpu_ms_per_MB ok rtx"
one_fdp() {
  local bin=$1 n=$2 dg=$3 vol=$4 ns=$5 prt=$6 grp=$7 k ok=1 expect=""
  local opts="--group $grp --port $prt --datagram-size $dg --verify $verify"
  pids=()
  for k in $(seq 1 "$n"); do
    local where="" ifa=127.0.0.1
    [ "$ns" = 1 ] && where="$P-s$k" && ifa=10.77.0.$((k + 1))
    run_in "$where" timeout 90 "${TIMER[@]}" "$logs/rtime$k" "$bin" recv $opts \
      --interface $ifa --name r$k >"$logs/r$k" 2>&1 &
    pids+=($!)
    expect+="${expect:+,}r$k"
  done
  local where="" ifa=127.0.0.1
  [ "$ns" = 1 ] && where="$P-m" && ifa=10.77.0.1
  run_in "$where" timeout 90 "${TIMER[@]}" "$logs/time" "$bin" send $opts --interface $ifa \
    --expect "$expect" --bytes "$vol" --max-size 4M >"$logs/s" 2>&1 || ok=0
  for k in "${pids[@]}"; do wait "$k" || ok=0; done
  pids=()
  local line hash
  line=$(grep '^send ' "$logs/s")
  hash=$(field hash "$line")
  [ -n "$hash" ] || ok=0
  for k in $(seq 1 "$n"); do grep -q "match=1 hash=$hash" "$logs/r$k" || ok=0; done
  # receiver CPU: the mean over the receivers, per MB delivered
  local rc
  rc=$(awk -v c="$(cpu_of "$logs"/rtime*)" -v n="$n" -v b="$(field bytes "$line")" \
    'BEGIN { printf "%.2f", (b > 0 ? c / n * 1e9 / b : 0) }')
  rm -f "$logs"/rtime*
  awk -v g="$(field goodput_MBps "$line")" -v b="$(field bytes "$line")" -v ok=$ok \
    -v r="$(field retransmits "$line")" -v rc="$rc" -v c="$(cpu_of "$logs/time")" '
    BEGIN { printf "%s %.2f %d %s %s\n", (g == "" ? 0 : g), (b > 0 ? c * 1e9 / b : 0), ok, (r == "" ? "-" : r), rc }'
}

one_tcp() { # N PORT -> "goodput cpu_ms_per_MB ok - receiver_cpu_ms_per_MB"
  local n=$1 prt=$2 k ok=1
  pids=()
  for k in $(seq 1 "$n"); do
    timeout 90 "${TIMER[@]}" "$logs/rtime$k" "$tcp" recv --port "$prt" --name t$k \
      --verify "$verify" >"$logs/t$k" 2>&1 &
    pids+=($!)
  done
  timeout 90 "${TIMER[@]}" "$logs/time" "$tcp" send --port "$prt" --receivers "$n" \
    --bytes "$bytes" --max-size 4M --verify "$verify" >"$logs/ts" 2>&1 || ok=0
  for k in "${pids[@]}"; do wait "$k" || ok=0; done
  pids=()
  local line
  line=$(grep '^tcp_send ' "$logs/ts")
  [ "$(field match "$line")" = 1 ] || ok=0
  local rc
  rc=$(awk -v c="$(cpu_of "$logs"/rtime*)" -v n="$n" -v b="$(field bytes "$line")" \
    'BEGIN { printf "%.2f", (b > 0 ? c / n * 1e9 / b : 0) }')
  rm -f "$logs"/rtime*
  awk -v g="$(field goodput_MBps "$line")" -v b="$(field bytes "$line")" -v ok=$ok -v rc="$rc" -v c="$(cpu_of "$logs/time")" '
    BEGIN { printf "%s %.2f %d - %s\n", (g == "" ? 0 : g), (b > 0 ? c * 1e9 / b : 0), ok, rc }'
}

declare -A res  # res[case,which] = "g1 g2 ...|c1 c2 ...|ok"
add() { # CASE WHICH "goodput cpu ok rtx receiver_cpu"
  local g c ok r rc
  read -r g c ok r rc <<<"$3"
  res[$1,$2,g]+="$g "
  res[$1,$2,c]+="$c "
  res[$1,$2,r]+="$r "
  res[$1,$2,rc]+="$rc "
  res[$1,$2,round$round]=$g
  [ "$ok" = 1 ] || res[$1,$2,bad]=1
  printf '  %-24s %-4s goodput %7s MB/s  sender cpu %6s ms/MB  receiver cpu %5s ms/MB  rtx %s  ok %s\n' \
    "$1" "$2" "$g" "$c" "$rc" "$r" "$ok" >&2
}
# per_round A_CASE A_WHICH B_CASE B_WHICH: the median over rounds of goodput(A) / goodput(B)
per_round() {
  local k out=""
  for k in $(seq 1 "$runs"); do
    local a=${res[$1,$2,round$k]:-} b=${res[$3,$4,round$k]:-}
    [ -n "$a" ] && [ -n "$b" ] && out+="$(awk -v a="$a" -v b="$b" 'BEGIN { printf "%.3f", (b > 0 ? a / b : 0) }') "
  done
  median <<<"$out"
}
median() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{ v[NR] = $1 } END {
  if (NR == 0) { print "-"; exit } if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

ns_ready=0
if [[ " $cases " == *"-ns"* ]]; then
  if [ $have_ns = 1 ] && make_hosts; then ns_ready=1; else echo "fdp_compare: namespace cases skipped (root and nft needed)" >&2; fi
fi
start=$(date +%s)
round=0
for r in $(seq 1 "$runs"); do
  round=$r
  echo "run $r of $runs" >&2
  c=0
  # rotate the checks' order from round to round
  set -- $checks
  shift $(((r - 1) % n_checks))
  order_checks="$* $(sed "s/ *$*\$//" <<<"$checks")"
  for verify in $order_checks; do
  suffix=""
  [ "$n_checks" -gt 1 ] && suffix="@$verify"
  for cs0 in $cases; do
    cs=$cs0$suffix
    c=$((c + 1))
    prt=$((port + c))
    grp="$group_base.$((50 + c % 200))"
    case $cs0 in
      tcp-*) add "$cs" tcp "$(one_tcp "${cs0#tcp-}" "$prt")"; continue ;;
    esac
    local_ns=0 loss=0 n=0 dg=0 vol=$bytes
    case $cs0 in
      fdp-4-ns) local_ns=1 n=4 dg=1400 vol=$ns_bytes ;;
      fdp-4-ns-loss5) local_ns=1 n=4 dg=1400 vol=$ns_bytes loss=5 ;;
      fdp-*-*) n=$(cut -d- -f2 <<<"$cs0") dg=$(cut -d- -f3 <<<"$cs0") ;;
      *) echo "fdp_compare: unknown case '$cs'" >&2; exit 2 ;;
    esac
    if [ $local_ns = 1 ]; then
      [ $ns_ready = 1 ] || continue
      set_loss $loss
    fi
    # Alternate which binary goes first, so neither always runs on a warmer machine.
    if [ $((r % 2)) = 1 ]; then order="old new"; else order="new old"; fi
    [ "$old" = - ] && order=new
    for w in $order; do
      bin=$old
      [ $w = new ] && bin=$new
      add "$cs" $w "$(one_fdp "$bin" "$n" "$dg" "$vol" $local_ns "$prt" "$grp")"
    done
  done
  done
done
all_cases=""
for v in $checks; do
  for cs0 in $cases; do
    all_cases+=" $cs0"
    [ "$n_checks" -gt 1 ] && all_cases+="@$v"
  done
done

echo
echo "Medians of $runs runs ($bytes per loopback case, $ns_bytes per namespace case; old = $old, new = $new):"
echo
echo "| case | old goodput MB/s | new goodput MB/s | new/old | old sender CPU ms/MB | new sender CPU ms/MB | new/old | old receiver CPU ms/MB | new receiver CPU ms/MB | old rtx | new rtx | verified |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
for cs in $all_cases; do
  if [[ $cs == tcp-* ]]; then
    [ -n "${res[$cs,tcp,g]:-}" ] || continue
    g=$(median <<<"${res[$cs,tcp,g]}") c=$(median <<<"${res[$cs,tcp,c]}") q=$(median <<<"${res[$cs,tcp,rc]}")
    echo "| $cs (reference) | | $g | | | $c | | | $q | | | $([ -z "${res[$cs,tcp,bad]:-}" ] && echo yes || echo NO) |"
    continue
  fi
  [ -n "${res[$cs,new,g]:-}" ] || continue
  go=$(median <<<"${res[$cs,old,g]:-}") gn=$(median <<<"${res[$cs,new,g]}")
  co=$(median <<<"${res[$cs,old,c]:-}") cn=$(median <<<"${res[$cs,new,c]}")
  ro=$(median <<<"${res[$cs,old,r]:-}") rn=$(median <<<"${res[$cs,new,r]//-/}")
  qo=$(median <<<"${res[$cs,old,rc]:-}") qn=$(median <<<"${res[$cs,new,rc]}")
  ok=yes
  [ -n "${res[$cs,old,bad]:-}${res[$cs,new,bad]:-}" ] && ok=NO
  ratio() { awk -v a="$1" -v b="$2" 'BEGIN { if (b > 0) printf "%.2f", a / b; else printf "-" }'; }
  echo "| $cs | $go | $gn | $(ratio "$gn" "$go") | $co | $cn | $(ratio "$cn" "$co") | $qo | $qn | $ro | $rn | $ok |"
done
echo
echo "Medians over the rounds of ratios taken within one round (same machine load):"
for w in $whiches; do
  for v in $checks; do
    sx=""
    [ "$n_checks" -gt 1 ] && sx="@$v"
    line="  $w${sx:+ $v}:"
    for cs in fdp-4-1400 fdp-4-60000 fdp-1-1400 fdp-1-60000; do
      [ -n "${res[$cs$sx,$w,round1]:-}" ] && [ -n "${res[tcp-1$sx,tcp,round1]:-}" ] &&
        line+=" $cs/tcp-1 $(per_round "$cs$sx" $w "tcp-1$sx" tcp);"
    done
    [ -n "${res[fdp-4-1400$sx,$w,round1]:-}" ] && [ -n "${res[tcp-4$sx,tcp,round1]:-}" ] &&
      line+=" fdp-4-1400/tcp-4 $(per_round "fdp-4-1400$sx" $w "tcp-4$sx" tcp);"
    [ -n "${res[fdp-4-ns-loss5$sx,$w,round1]:-}" ] && [ -n "${res[fdp-4-ns$sx,$w,round1]:-}" ] &&
      line+=" fdp-4-ns-loss5/fdp-4-ns $(per_round "fdp-4-ns-loss5$sx" $w "fdp-4-ns$sx" $w);"
    echo "$line"
  done
done
echo
echo "total $(($(date +%s) - start)) s"
