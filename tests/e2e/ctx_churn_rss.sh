#!/usr/bin/env bash
# The streaming master's memory is bounded per GL context made and destroyed (issue 9):
# tests/apps/ctx_churn makes and destroys CONTEXTS GLX contexts (3 frames each, textures of
# 16 KiB to 1 MiB) under the shim, streaming with the state journal to one slave, and prints
# its own RSS after each context. Checks: the slave replayed every frame (failed=0); the highest
# RSS after contexts 220..320 is within LIMIT KiB of the highest after contexts 60..160, i.e.
# under 13 KiB per context over those 160 (the rise this issue was about was 13 to 29 KiB per
# glmark2 context). The first some 60 contexts are a warm-up (Mesa's too). After it the RSS at
# a context's end sits at one level and now and then drops by 1 to 3 MiB for tens of contexts
# (a trim handing back more) and comes back: each window's highest value is that level, which a
# leak moves up, and the drops do not move it.
# docs/reliability.md, "A context made and destroyed".
# Usage: ctx_churn_rss.sh SHIM_SO GLCAVE_SLAVE CTX_CHURN [CONTEXTS (320)] [LIMIT_KIB (2048)]
# Network: loopback, port 47400 + 7 * (20 + PID % 200) and the next one (the journal), group
# 239.255.74.(20 + PID % 200) (lib.sh's run_port, run_group).
set -euo pipefail
shim=$1
slave=$2
app=$3
contexts=${4:-320}
limit=${5:-2048}
here=$(dirname "$0")
source "$here/lib.sh"
[ "$contexts" -ge 320 ] || fail "CONTEXTS must be at least 320, not $contexts"
start_xvfb
group=$(run_group 74)
port=$(run_port 47400)
"$slave" --name s1 --group "$group" --port "$port" --interface 127.0.0.1 --timeout-ms 20000 \
  >"$work/slave.out" 2>"$work/slave.err" &
sp=$!
pids+=("$sp")
GLCAVE_STREAM=1 GLCAVE_GROUP="$group" GLCAVE_PORT="$port" GLCAVE_INTERFACE=127.0.0.1 \
  GLCAVE_EXPECT=s1 GLCAVE_WAIT_MS=5000 LD_PRELOAD="$shim" timeout 120 "$app" "$contexts" 3 \
  >"$work/master.out" 2>"$work/master.err" ||
  { tail -5 "$work/master.err" >&2; fail "ctx_churn under the shim failed"; }
wait "$sp" || true
pids=()
grep -q 'not streamed' "$work/master.err" && fail "the shim did not stream every call"
line=$(grep '^slave ' "$work/slave.out" || true)
[ -n "$line" ] || { tail -5 "$work/slave.err" >&2; fail "the slave printed no summary"; }
[ "$(field "$line" failed)" -eq 0 ] || fail "the slave failed to replay frames: $line"
frames=$(field "$line" frames)
[ "$frames" -ge $((contexts * 3)) ] || fail "the slave replayed $frames of $((contexts * 3)) frames"
n=$(grep -c '^ctx ' "$work/master.out")
[ "$n" -eq "$contexts" ] || fail "ctx_churn reported $n of $contexts contexts"
# highest RSS after contexts FROM..TO
highest() { awk -v a="$1" -v b="$2" '$1 == "ctx" && $2 >= a && $2 <= b && $4 > m { m = $4 }
  END { print m + 0 }' "$work/master.out"; }
early=$(highest 60 160)
late=$(highest 220 320)
rise=$((late - early))
printf 'master RSS, highest after contexts 60..160: %d KiB, after 220..320: %d KiB (%+d KiB, %.1f KiB per context); slave: %d frames, failed=0\n' \
  "$early" "$late" "$rise" "$(echo "$rise / 160" | bc -l)" "$frames"
[ "$rise" -le "$limit" ] || fail "the master's RSS rose by $rise KiB over 160 contexts (limit $limit)"
echo "ctx_churn: the streaming master's RSS is bounded per context made and destroyed"
