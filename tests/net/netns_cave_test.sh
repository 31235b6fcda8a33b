#!/usr/bin/env bash
# The CAVE across five hosts: a GL program (tests/apps/cave_lines: animated by frame number,
# so two runs draw the same frames) under the shim on a master namespace streams to four
# wall slaves, each on its own namespace host, swap-locked, once without loss and once with
# 5 % random loss on every slave's input; every wall's frames with loss must equal its frames
# without (max channel difference 0): FDP repairs everything and the replay is exact.
# Usage: netns_cave_test.sh GLCAVE_NETDRIVER_SO GLCAVE_SLAVE GLCAVE_COMPARE CONFIG APP
# Needs root, ip netns, nft and Xvfb; exits 77 with one line why where they are missing.
set -u
shim=$1
slave=$2
compare=$3
config=$4
app=$5
frames=60

skip() { echo "netns_cave_test: SKIPPED: $*"; exit 77; }
fail() { echo "netns_cave_test: FAIL: $*" >&2; exit 1; }
[ "$(id -u)" -eq 0 ] || skip "needs root to create network namespaces"
command -v ip >/dev/null 2>&1 || skip "'ip' (iproute2) not found"
command -v nft >/dev/null 2>&1 || skip "'nft' (nftables) not found"
command -v Xvfb >/dev/null 2>&1 || skip "Xvfb not found"

p="gcc$$"
hosts="m front left right floor"
walls="front left right floor"
logs=$(mktemp -d /tmp/gcv-cave.XXXXXX)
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

start_ns_xvfb  # an X server for the master's window

group=239.255.78.10
port=44780
run() {  # tag, loss %
  local tag=$1 rate=$2 w
  set_loss "$rate" $walls
  pids=()
  for w in $walls; do
    ip netns exec "$p-$w" timeout 120 "$slave" --name "$w" --config "$config" --wall "$w" \
      --group $group --port $port --interface "$(addr_of "$w")" --timeout-ms 30000 \
      --barrier master,front,left,right,floor --dump "$logs/$tag/$w" \
      >"$logs/$tag-$w.out" 2>"$logs/$tag-$w.err" &
    pids+=($!)
  done
  ip netns exec "$p-m" env DISPLAY=":$n" LD_PRELOAD="$shim" GLCAVE_STREAM=1 \
    GLCAVE_GROUP=$group GLCAVE_PORT=$port GLCAVE_INTERFACE="$(addr_of m)" \
    GLCAVE_EXPECT=front,left,right,floor GLCAVE_WAIT_MS=20000 GLCAVE_BARRIER=1 \
    GLCAVE_HEAD=0.2,1.7,0.3 GLCAVE_MAX_FRAMES=$frames timeout 120 "$app" $frames \
    >"$logs/$tag-master.out" 2>"$logs/$tag-master.err" || { cat "$logs/$tag-master.err"; fail "$tag: $app failed"; }
  for pid in "${pids[@]}"; do wait "$pid" || { cat "$logs/$tag"-*.err >&2; fail "$tag: a slave failed"; }; done
  pids=()
  echo "$tag ($rate % loss): $(grep -h 'streamed' "$logs/$tag-master.err" | sed 's/^glcave: //')"
  for w in $walls; do
    line=$(grep '^slave ' "$logs/$tag-$w.out")
    echo "  $w: $(tr ' ' '\n' <<<"$line" | grep -E '^(frames|repairs_asked|decode_errors)=' | paste -sd' ')"
  done
}
run clean 0
run lossy 5
for w in $walls; do
  "$compare" "$logs/clean/$w" "$logs/lossy/$w" >"$logs/cmp-$w.txt" 2>&1 ||
    { cat "$logs/cmp-$w.txt"; fail "wall $w: frames with 5 % loss differ from those without"; }
  echo "  $w: $(tail -1 "$logs/cmp-$w.txt")"
done
echo "netns_cave_test: PASS: 4 wall hosts x $frames frames, identical with and without 5 % loss"
