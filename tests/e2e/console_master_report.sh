#!/usr/bin/env bash
# The master's own status report (docs/console.md "The master's row"): a real streaming master
# (tests/apps/cave_lines under the shim) with GLCAVE_STATUS_TO set to a cluster console's
# status address and two walls. The console's master row takes the master's figures
# (`figures` reported, its pid, its FDP sender's counters: 2 live receivers, bytes and
# datagrams on the wire rising, the repairs and NACKs columns equal to its retransmits and
# NACKs received, a receiver it declared dead counted when a wall stops for 1.5 s), and once the master is stopped, the NACKs it says it received are no more
# than the walls say they sent; with no report left fresh the row is no longer `reported`.
# Usage: console_master_report.sh GLCAVE GLCAVE_SLAVE SHIM_SO CAVE_LINES CONFIG_TEMPLATE
set -euo pipefail
glcave=$1
slave=$2
shim=$3
app=$4
template=$5
here=$(dirname "$0")
source "$here/lib.sh"
start_xvfb
group=$(run_group 64)
port=$(run_port 46700)  # the stream; +1 its journal, +2 the console's status, +3 its page
sport=$((port + 2))
hport=$((port + 3))
"$here/cave_config.py" "$template" --group "$group" --port "$port" --head 0.5,1.6,0.4 \
  --world 0,0,0,1 --resolution 160x160 >"$work/base.json"
/usr/bin/python3 - "$work/base.json" "$group" "$sport" >"$work/cave.json" <<'PY'
import json, sys
c = json.load(open(sys.argv[1]))
c["console"] = {"status": "%s:%s" % (sys.argv[2], sys.argv[3]), "liveness_ms": 1000}
print(json.dumps(c))
PY

"$glcave" console --config "$work/cave.json" --listen "127.0.0.1:$hport" 2>"$work/console.log" &
pids+=($!)
for _ in $(seq 100); do grep -qs "http://" "$work/console.log" && break; sleep 0.1; done
grep -qs "http://" "$work/console.log" || fail "the console did not start: $(cat "$work/console.log")"
# state > FILE: the console's node table
state() { curl -s --max-time 5 "http://127.0.0.1:$hport/api/state" >"$work/state.json"; }
# check PYTHON-EXPRESSION: true when it holds of m (the master's row) and walls (the others)
check() {
  state
  /usr/bin/python3 - "$work/state.json" "$1" <<'PY'
import json, sys
nodes = json.load(open(sys.argv[1]))["state"]["nodes"]
m = next((n for n in nodes if n["node"] == "master"), {})
walls = [n for n in nodes if n["node"] != "master"]
sys.exit(0 if eval(sys.argv[2]) else 1)
PY
}
wait_for() { # wait_for WHAT SECONDS EXPRESSION
  for _ in $(seq $(($2 * 10))); do check "$3" && return 0; sleep 0.1; done
  fail "timed out waiting for $1: $(nodes)"
}
nodes() { /usr/bin/python3 -c "import json; print(json.load(open('$work/state.json'))['state']['nodes'])"; }
field() { # field PYTHON-EXPRESSION of m
  state
  /usr/bin/python3 -c "import json,sys; m=[n for n in json.load(open('$work/state.json'))['state']['nodes'] if n['node']=='master'][0]; print($1)"
}

for w in front left; do
  "$slave" --config "$work/cave.json" --wall "$w" --name "$w" --barrier master,front,left \
    --timeout-ms 30000 --status-to "$group:$sport" >"$work/$w.txt" 2>>"$work/$w.log" &
  pids+=($!)
  eval "pid_$w=\$!"
done
GLCAVE_STREAM=1 GLCAVE_GROUP="$group" GLCAVE_PORT="$port" GLCAVE_INTERFACE=127.0.0.1 \
  GLCAVE_EXPECT=front,left GLCAVE_WAIT_MS=10000 GLCAVE_BARRIER=1 GLCAVE_HEAD=0.5,1.6,0.4 \
  GLCAVE_STATUS_TO="$group:$sport" LD_PRELOAD="$shim" timeout 60 "$app" 1000000 \
  >"$work/master.out" 2>"$work/master.log" &
master=$!
pids+=($master)

wait_for "the master's own report in its row" 20 \
  "m.get('figures') == 'reported' and m['sender']['receivers'] == 2 and m['frames'] > 5"
app_pid=$(pgrep -P "$master" | head -1)  # the program under `timeout`
check "m['pid'] == ${app_pid:-0} and m['source'] == 'stream'" ||
  fail "the row's pid is not the master's ${app_pid:-?}: $(nodes)"
check "m['repairs'] == m['sender']['retransmits'] and m['nacks_sent'] == m['sender']['nacks_received']" ||
  fail "the repairs/NACKs columns are not the master's figures: $(nodes)"
b1=$(field "m['sender']['bytes_sent']")
d1=$(field "m['sender']['datagrams_sent']")
[ "$b1" -gt 0 ] && [ "$d1" -gt 0 ] || fail "no bytes on the wire reported: $b1 bytes, $d1 datagrams"
wait_for "the master's bytes on the wire to rise" 5 "m['sender']['bytes_sent'] > $b1 and m['bytes_per_s'] > 0"
echo "ok: the master's row from its report: $(field "m['sender']")"

# A receiver declared dead, which nothing on the group says: left stops for 1.5 s (SIGSTOP),
# the master drops it from its barrier and its stream (not heard for 400 ms), streams on to
# front, and takes it back when it goes on.
dead=$(field "m['sender']['members_dead']")
kill -STOP "$pid_left"
sleep 1.5
kill -CONT "$pid_left"
wait_for "the master to count left dead and have it back" 15 \
  "m['sender']['members_dead'] > $dead and m['sender']['receivers'] == 2 and m.get('figures') == 'reported'"
echo "ok: left stopped and went on: $(field "m['sender']")"

kill "$master"
wait "$master" 2>/dev/null || true
last=$(field "m['sender']['nacks_received']")
sleep 0.5  # the walls' last reports
sent=$(state && /usr/bin/python3 -c "import json; print(sum(n.get('nacks_sent', 0) for n in json.load(open('$work/state.json'))['state']['nodes'] if n['node'] != 'master'))")
[ "$last" -le "$sent" ] || fail "the master says it received $last NACKs, the walls sent $sent"
wait_for "the stale report to leave the row" 5 "m.get('figures') != 'reported'"
echo "ok: the master received $last NACKs, the walls sent $sent; the row is $(field "m['figures'], m['state']") once its reports stopped"
echo "console_master_report: the master's row shows the master's own sender figures"
