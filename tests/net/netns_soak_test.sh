#!/usr/bin/env bash
# The soak test (issue 9): glmark2 (several scenes, objects made and deleted as they change)
# under the shim on a master namespace host streams to 4 wall slaves on 4 more namespace
# hosts, swap-locked, with 5 % random loss on every slave's input, for SECONDS seconds.
# Every DUMP_EVERY-th frame is dumped on the master and on every slave: each slave's must
# equal the master's (RGBA max channel difference 0: no divergent frame). No process may
# fail or report a decode error. The scenes run in cycles (4 scenes, each cycle SECONDS /
# CYCLES long, CYCLES = max(2, SECONDS / 20)); the RSS of the master and of each slave is
# sampled every 2 s. Memory must be flat after the warm-up, whatever each scene needs: the
# median sample of the last cycle within 10 % (+ 8 MiB) of the first cycle's, and no sample
# above the first cycle's peak by more than a receiver's credit window (32 MiB) + 8 MiB. A
# wall's RSS has peaks of up to some 25 MB that come and go (seen in the 30-minute runs of
# docs/reliability.md; the FDP receiver's held datagrams and queued messages, printed as
# held_max and queued_max_bytes, were under 1.2 MB there), so growth is judged on the
# medians, and the peaks by that bound. Printed.
# CTest runs a bounded SECONDS; the 30-minute run is in docs/reliability.md with its command.
# Usage: netns_soak_test.sh GLCAVE_NETDRIVER_SO GLCAVE_SLAVE GLCAVE_COMPARE [SECONDS (40)] [DUMP_EVERY (25)]
# Needs root, ip netns, nft, Xvfb and glmark2; exits 77 with one line why where they are missing.
set -u
shim=$1
slave=$2
compare=$3
seconds=${4:-40}
every=${5:-25}

skip() { echo "netns_soak_test: SKIPPED: $*"; exit 77; }
fail() { echo "netns_soak_test: FAIL: $*" >&2; exit 1; }
[ "$(id -u)" -eq 0 ] || skip "needs root to create network namespaces"
command -v ip >/dev/null 2>&1 || skip "'ip' (iproute2) not found"
command -v nft >/dev/null 2>&1 || skip "'nft' (nftables) not found"
command -v Xvfb >/dev/null 2>&1 || skip "Xvfb not found"
command -v glmark2 >/dev/null 2>&1 || skip "glmark2 not found"

p="${NETNS_PREFIX:-gcs}$$"  # NETNS_PREFIX, NETNS_GROUP, NETNS_PORT, NETNS_DISPLAY: manual runs beside others
hosts="m w1 w2 w3 w4"
walls="w1 w2 w3 w4"
logs=$(mktemp -d /tmp/gcv-soak.XXXXXX)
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

group=${NETNS_GROUP:-239.255.79.10}
port=${NETNS_PORT:-44790}
set_loss 5 $walls
for w in $walls; do
  mkdir -p "$logs/$w"
  ip netns exec "$p-$w" timeout $((seconds * 2 + 180)) "$slave" --name "$w" --group $group \
    --port $port --interface "$(addr_of "$w")" --timeout-ms 30000 \
    --barrier master,w1,w2,w3,w4 --dump "$logs/$w" --dump-every "$every" \
    >"$logs/$w.out" 2>"$logs/$w.err" &
  pids+=($!)
done
cycles=$((seconds / 20))
[ "$cycles" -ge 2 ] || cycles=2
scene=$(awk -v s="$seconds" -v c="$cycles" 'BEGIN { printf "%.2f", s / c / 4 }')
args=()
for _ in $(seq "$cycles"); do
  for s in texture shading:shading=phong buffer ideas; do
    args+=(-b "$s:duration=$scene")
  done
done
mkdir -p "$logs/master"
ip netns exec "$p-m" env DISPLAY=":$n" LD_PRELOAD="$shim" GLCAVE_STREAM=1 \
  GLCAVE_GROUP=$group GLCAVE_PORT=$port GLCAVE_INTERFACE="$(addr_of m)" \
  GLCAVE_EXPECT=w1,w2,w3,w4 GLCAVE_WAIT_MS=20000 GLCAVE_BARRIER=1 \
  GLCAVE_DUMP_MASTER="$logs/master" GLCAVE_DUMP_EVERY="$every" \
  timeout $((seconds * 2 + 120)) glmark2 -s 160x120 "${args[@]}" \
  >"$logs/master.out" 2>"$logs/master.err" &
master=$!
sleep 0.5
glmark=$(pgrep -P "$master" | head -1)
# RSS samples (KiB) every 2 s: time, master, then each wall.
start=$(date +%s)
rss() { ps -o rss= -p "$1" 2>/dev/null | tr -d ' ' || echo 0; }
while kill -0 "$master" 2>/dev/null; do
  line="$(($(date +%s) - start)) $(rss "${glmark:-$master}")"
  for pid in "${pids[@]}"; do
    # the slave's own pid is the child of `timeout`
    child=$(pgrep -P "$pid" | head -1)
    line="$line $(rss "${child:-$pid}")"
  done
  echo "$line" >>"$logs/rss.log"
  sleep 2
done
wait "$master" || { tail -5 "$logs/master.err"; fail "glmark2 under the shim failed"; }
for pid in "${pids[@]}"; do wait "$pid" || { cat "$logs"/w*.err >&2; fail "a slave failed"; }; done
pids=()
echo "master: $(grep -h 'streamed' "$logs/master.err" | sed 's/^glcave: //')"
for w in $walls; do
  line=$(grep '^slave ' "$logs/$w.out")
  [ "$(echo "$line" | tr ' ' '\n' | sed -n 's/^failed=//p')" = 0 ] || fail "$w: frames failed"
  [ "$(echo "$line" | tr ' ' '\n' | sed -n 's/^decode_errors=//p')" = 0 ] || fail "$w: decode errors"
  # The frame the program never swapped (its last, at exit) has no master dump.
  for f in "$logs/$w"/frame_*.png; do [ -e "$logs/master/$(basename "$f")" ] || rm "$f"; done
  "$compare" "$logs/master" "$logs/$w" --max-diff 0 >"$logs/cmp-$w.txt" 2>&1 ||
    { grep -v ' ok$' "$logs/cmp-$w.txt" | head -5; fail "wall $w: frames differ from the master's"; }
  echo "  $w: $(echo "$line" | tr ' ' '\n' | grep -E '^(frames|repairs_asked|held_max|queued_max_bytes|decode_errors)=' | paste -sd' '); $(tail -1 "$logs/cmp-$w.txt")"
done
echo "RSS (KiB): seconds master w1 w2 w3 w4"
awk 'NR % 5 == 1' "$logs/rss.log"
tail -1 "$logs/rss.log"
# Peak and median RSS per cycle (the cycle of a sample: its time over the run's length per
# cycle).
last=$(tail -1 "$logs/rss.log" | cut -d' ' -f1)
awk -v c="$cycles" -v total="$last" '
  function median(k, i,   n, j, a, t, m) {
    n = cnt[k]
    for (j = 1; j <= n; ++j) a[j] = v[k, i, j]
    for (j = 2; j <= n; ++j) { t = a[j]; m = j - 1; while (m > 0 && a[m] > t) { a[m + 1] = a[m]; --m } a[m + 1] = t }
    return n ? a[int((n + 1) / 2)] : 0
  }
  {
    k = int($1 * c / (total + 1)); ++cnt[k]
    for (i = 2; i <= NF; ++i) { v[k, i, cnt[k]] = $i; if ($i > p[k, i]) p[k, i] = $i; if ($i > top[i]) top[i] = $i }
    nf = NF
  }
  END {
    for (k = 0; k < c; ++k) {
      line = "RSS of cycle " k + 1 " (peak/median):"
      for (i = 2; i <= nf; ++i) line = line " " p[k, i] "/" median(k, i)
      print line
    }
    for (i = 2; i <= nf; ++i) {
      first = median(0, i); end = median(c - 1, i)
      if (end > first * 1.10 + 8192) {
        printf "netns_soak_test: FAIL: process %d: median RSS %d KiB in the last cycle, %d in the first\n", i - 1, end, first
        exit 1
      }
      if (top[i] > p[0, i] + 32768 + 8192) {
        printf "netns_soak_test: FAIL: process %d: RSS reached %d KiB, the first cycle peaked at %d\n", i - 1, top[i], p[0, i]
        exit 1
      }
    }
  }' "$logs/rss.log" || exit 1
echo "netns_soak_test: PASS: $seconds s of glmark2 to 4 walls at 5 % loss: every dumped frame equal, RSS flat after the warm-up"
